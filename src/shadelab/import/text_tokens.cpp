#include <shadelab/import/text_tokens.h>

#include <shadelab/core/error.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

namespace shadelab::import {

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

std::string shown(std::string_view token) {
  // Long or binary garbage is cut and escaped, so that messages stay readable.
  std::string out;
  for (char c : token.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
  return token.size() > 40 ? out + "..." : out;
}

}  // namespace

bool equalsIgnoringCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const char x = a[i] >= 'A' && a[i] <= 'Z' ? char(a[i] - 'A' + 'a') : a[i];
    const char y = b[i] >= 'A' && b[i] <= 'Z' ? char(b[i] - 'A' + 'a') : b[i];
    if (x != y) return false;
  }
  return true;
}

TextTokens::TextTokens(std::string_view text, std::string file, char comment, int firstLine)
    : m_text(text), m_file(std::move(file)), m_comment(comment), m_line(firstLine), m_tokenLine(firstLine) {
  if (m_text.substr(0, 3) == "\xEF\xBB\xBF") m_pos = 3;  // a UTF-8 byte order mark
}

void TextTokens::skipSpaceAndComments() {
  while (m_pos < m_text.size()) {
    const char c = m_text[m_pos];
    if (c == '\n') {
      ++m_line;
      ++m_pos;
    } else if (isSpace(c)) {
      ++m_pos;
    } else if (m_comment != '\0' && c == m_comment) {
      while (m_pos < m_text.size() && m_text[m_pos] != '\n') ++m_pos;
    } else {
      return;
    }
  }
}

std::string_view TextTokens::next() {
  skipSpaceAndComments();
  if (m_pos >= m_text.size()) return {};  // the end: messages keep the last token's line
  m_tokenLine = m_line;
  const std::size_t start = m_pos;
  while (m_pos < m_text.size() && !isSpace(m_text[m_pos]) && !(m_comment != '\0' && m_text[m_pos] == m_comment))
    ++m_pos;
  return m_text.substr(start, m_pos - start);
}

std::string_view TextTokens::peek() {
  const std::size_t pos = m_pos;
  const int line = m_line, tokenLine = m_tokenLine;
  const std::string_view t = next();
  m_pos = pos;
  m_line = line;
  m_tokenLine = tokenLine;
  return t;
}

bool TextTokens::atEnd() {
  skipSpaceAndComments();
  return m_pos >= m_text.size();
}

bool TextTokens::nextIsOnANewLine() {
  skipSpaceAndComments();
  return m_line != m_tokenLine;
}

void TextTokens::skipLine() {
  if (m_line != m_tokenLine) return;  // already past it
  while (m_pos < m_text.size() && m_text[m_pos] != '\n') ++m_pos;
}

std::string_view TextTokens::restOfLine() {
  if (m_line != m_tokenLine) return {};
  while (m_pos < m_text.size() && m_text[m_pos] != '\n' && isSpace(m_text[m_pos])) ++m_pos;
  const std::size_t start = m_pos;
  while (m_pos < m_text.size() && m_text[m_pos] != '\n') ++m_pos;
  std::string_view s = m_text.substr(start, m_pos - start);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

std::size_t TextTokens::offsetAfterLine() {
  std::size_t p = m_pos;
  while (p < m_text.size() && m_text[p] != '\n') ++p;
  return p < m_text.size() ? p + 1 : p;
}

std::string TextTokens::at() const { return m_file + ":" + std::to_string(m_tokenLine); }

void TextTokens::fail(const std::string& message) const { throw Error(at() + ": " + message); }

std::string_view TextTokens::expect(const char* what) {
  const std::string_view t = next();
  if (t.empty()) fail(std::string("expected ") + what + ", got the end of the file");
  return t;
}

void TextTokens::expectWord(std::string_view word, bool anyCase) {
  const std::string_view t = next();
  if (t.empty()) fail("expected '" + std::string(word) + "', got the end of the file");
  if (anyCase ? !equalsIgnoringCase(t, word) : t != word)
    fail("expected '" + std::string(word) + "', got '" + shown(t) + "'");
}

double TextTokens::number(const char* what) {
  std::string_view t = expect(what);
  const std::string_view token = t;
  if (t.front() == '+') t.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec == std::errc::result_out_of_range) fail(std::string(what) + " '" + shown(token) + "' is out of range");
  if (ec != std::errc() || ptr != t.data() + t.size())
    fail(std::string("expected ") + what + " (a number), got '" + shown(token) + "'");
  if (!std::isfinite(v)) fail(std::string(what) + " is '" + shown(token) + "'; expected a finite number");
  return v;
}

float TextTokens::floatNumber(const char* what) {
  const double v = number(what);
  if (std::abs(v) > double(std::numeric_limits<float>::max()))
    fail(std::string(what) + " " + std::to_string(v) + " is outside the float range");
  return float(v);
}

std::int64_t TextTokens::integer(const char* what, std::int64_t min, std::int64_t max) {
  std::string_view t = expect(what);
  const std::string_view token = t;
  if (t.front() == '+') t.remove_prefix(1);
  std::int64_t v = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec == std::errc::result_out_of_range || (ec == std::errc() && ptr == t.data() + t.size() && (v < min || v > max)))
    fail(std::string(what) + " " + shown(token) + " is out of range (expected " + std::to_string(min) + " to " +
         std::to_string(max) + ")");
  if (ec != std::errc() || ptr != t.data() + t.size())
    fail(std::string("expected ") + what + " (an integer), got '" + shown(token) + "'");
  return v;
}

std::uint64_t TextTokens::count(const char* what, std::uint64_t max) {
  return std::uint64_t(integer(what, 0, std::int64_t(std::min<std::uint64_t>(max, std::uint64_t(1) << 62))));
}

}  // namespace shadelab::import
