#include <shadelab/scene/messages.h>

#include <shadelab/core/work_count.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>

namespace shadelab::scene {

// Wagner & Fischer 1974, "The String-to-String Correction Problem": one row of the dynamic
// programming table at a time.
std::size_t editDistance(std::string_view a, std::string_view b) {
  auto lower = [](char c) { return char(std::tolower(static_cast<unsigned char>(c))); };
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t substitute = diagonal + (lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1);
      row[j] = std::min({above + 1, row[j - 1] + 1, substitute});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::size_t editDistanceWithin(std::string_view a, std::string_view b, std::size_t limit) {
  auto lower = [](char c) { return char(std::tolower(static_cast<unsigned char>(c))); };
  const std::size_t n = a.size(), m = b.size();
  const std::size_t over = limit + 1;
  if ((n > m ? n - m : m - n) > limit) return over;
  // Row i holds the table's cells (i, j) for |i - j| <= limit; cells outside the band are
  // at least limit + 1 and stored as that.
  std::vector<std::size_t> row(m + 1);
  for (std::size_t j = 0; j <= m; ++j) row[j] = std::min(j, over);
  std::uint64_t cells = 0;
  for (std::size_t i = 1; i <= n; ++i) {
    const std::size_t lo = i > limit ? i - limit : 1;
    const std::size_t hi = std::min(m, i + limit);
    std::size_t diagonal = row[lo - 1];                // (i - 1, lo - 1)
    row[lo - 1] = lo == 1 ? std::min(i, over) : over;  // (i, lo - 1)
    std::size_t best = row[lo - 1];
    for (std::size_t j = lo; j <= hi; ++j) {
      const std::size_t above = row[j];  // (i - 1, j); outside the previous band: `over`
      const std::size_t substitute = diagonal + (lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1);
      row[j] = std::min({above + 1, row[j - 1] + 1, substitute, over});
      diagonal = above;
      best = std::min(best, row[j]);
    }
    cells += hi - lo + 1;
    if (best >= over) {
      work::add(cells);
      return over;
    }
  }
  work::add(cells);
  return std::min(row[m], over);
}

std::string closestName(std::string_view word, const std::vector<std::string_view>& candidates) {
  constexpr std::size_t kMaxDistance = 2;
  if (word.size() > kMaxSuggestedWord) return {};
  std::string_view best;
  std::size_t bestDistance = kMaxDistance + 1;
  work::add(candidates.size());
  for (std::string_view c : candidates) {
    const std::size_t d = editDistanceWithin(word, c, kMaxDistance);
    // A candidate no longer than the distance would match anything ("a" vs "xy").
    if (d < bestDistance && d < c.size()) {
      best = c;
      bestDistance = d;
    }
  }
  return std::string(best);
}

std::string excerpt(std::string_view text, std::size_t max) {
  if (text.size() <= max) return std::string(text);
  std::size_t cut = max > 3 ? max - 3 : 0;
  // Not inside a UTF-8 sequence: continuation bytes are 10xxxxxx.
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return std::string(text.substr(0, cut)) + "...";
}

std::string quotedList(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ", ";
    out += "'";
    out += names[i];
    out += "'";
  }
  return out;
}

std::string choiceError(std::string_view value, const std::vector<std::string_view>& names) {
  if (std::find(names.begin(), names.end(), value) != names.end()) return {};
  const std::string guess = closestName(value, names);
  return "expected one of " + quotedList(names) + ", got '" + excerpt(value) + "'" +
         (guess.empty() ? "" : "; did you mean '" + guess + "'?");
}

std::string memberPath(std::string_view parent, std::string_view key) {
  bool plain = !key.empty();
  for (char c : key) plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_');
  std::string out(parent);
  if (!plain || key.size() > kMaxQuoted) return out + "[\"" + excerpt(key) + "\"]";
  if (!out.empty()) out += ".";
  return out + std::string(key);
}

std::string formatNumber(float x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, result.ptr);
}

}  // namespace shadelab::scene
