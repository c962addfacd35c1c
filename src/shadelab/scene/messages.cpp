#include <shadelab/scene/messages.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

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

std::string closestName(std::string_view word, const std::vector<std::string_view>& candidates) {
  constexpr std::size_t kMaxDistance = 2;
  std::string_view best;
  std::size_t bestDistance = kMaxDistance + 1;
  for (std::string_view c : candidates) {
    const std::size_t d = editDistance(word, c);
    // A candidate no longer than the distance would match anything ("a" vs "xy").
    if (d < bestDistance && d < c.size()) {
      best = c;
      bestDistance = d;
    }
  }
  return std::string(best);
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
  return "expected one of " + quotedList(names) + ", got '" + std::string(value) + "'" +
         (guess.empty() ? "" : "; did you mean '" + guess + "'?");
}

std::string memberPath(std::string_view parent, std::string_view key) {
  bool plain = !key.empty();
  for (char c : key)
    plain = plain && (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_');
  std::string out(parent);
  if (!plain) return out + "[\"" + std::string(key) + "\"]";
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
