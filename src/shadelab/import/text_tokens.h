// Whitespace-separated tokens of a text model file (PLY's header and ASCII body, OFF, ASCII
// STL) with their line numbers, number parsing that checks type and range, and messages
// "<file>:<line>: ...". Internal to the import layer.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace shadelab::import {

class TextTokens {
 public:
  // `comment`: a character that starts a comment running to the end of the line ('\0': none);
  // `firstLine`: the line number of the text's first line (a part of a line of a larger file).
  TextTokens(std::string_view text, std::string file, char comment = '\0', int firstLine = 1);

  // The next token (skipping whitespace and comments), consumed; empty at the end of the text.
  std::string_view next();
  // The next token without consuming it.
  std::string_view peek();
  bool atEnd();
  // Whether the next token is on a later line than the last one returned.
  bool nextIsOnANewLine();
  // Consumes the rest of the current line (after the last token returned).
  void skipLine();
  // The rest of the current line, trimmed, consumed.
  std::string_view restOfLine();
  // The offset just past the current line's end (after its '\n'), for binary data that
  // follows a text header.
  std::size_t offsetAfterLine();

  // The next token, or Error "<file>:<line>: expected <what>, got the end of the file".
  std::string_view expect(const char* what);
  // The next token, which must equal `word` (case-insensitively when `anyCase`).
  void expectWord(std::string_view word, bool anyCase = false);
  // A finite number in float range / a non-negative integer at most `max`; `what` names it.
  float floatNumber(const char* what);
  double number(const char* what);
  std::uint64_t count(const char* what, std::uint64_t max);
  std::int64_t integer(const char* what, std::int64_t min, std::int64_t max);

  int line() const { return m_tokenLine; }
  const std::string& file() const { return m_file; }
  // "<file>:<line>"
  std::string at() const;
  [[noreturn]] void fail(const std::string& message) const;

 private:
  void skipSpaceAndComments();

  std::string_view m_text;
  std::string m_file;
  char m_comment;
  std::size_t m_pos = 0;
  int m_line = 1;       // of m_pos
  int m_tokenLine = 1;  // of the last token returned
};

// Equal ignoring ASCII case.
bool equalsIgnoringCase(std::string_view a, std::string_view b);

}  // namespace shadelab::import
