#pragma once
// Fast whitespace-token scanning of a whole text file held in memory, with the line number of
// the current position at hand, for the format readers (OFF, MSH, VTK, VTU, MEDIT). Tokens are
// string_views into the buffer: no allocation per token.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/errors.h"
#include "io/limits.h"

namespace hexcycle::io {

class TextScanner {
 public:
  // Reads the whole file. Throws InputError if it cannot be read. O(file size).
  explicit TextScanner(std::string path);
  // Scans text already in memory (tests); `path` names it in errors.
  TextScanner(std::string path, std::string text);

  const std::string& path() const { return path_; }
  // Line (1-based) of the current position, for messages.
  std::size_t line() const;
  // Characters starting a comment that runs to the end of the line (0: no comments).
  void set_comment(char c) { comment_ = c; }

  // True when only blanks and comments remain. O(skipped).
  bool at_end();
  // Next token, across line ends. Throws InputError "unexpected end of file (expected <what>)".
  std::string_view token(std::string_view what);
  // The next token without consuming it ("" at the end of the file).
  std::string_view peek();
  // Next token on the current line. Throws InputError "line ends early (expected <what>)".
  std::string_view token_in_line(std::string_view what);
  // True if only blanks (and a comment) remain on the current line.
  bool line_done();
  // Requires the rest of the line to be blank, then moves to the start of the next line.
  // Throws InputError "unexpected '<tok>' at the end of the line (<context>)".
  void end_line(std::string_view context);
  // The rest of the current line without surrounding blanks; moves to the next line.
  std::string_view rest_of_line();
  // Moves to the start of the next line without looking at the rest of this one.
  void skip_line();
  // Byte offset of the current position (for readers that search, like the VTU one).
  std::size_t offset() const { return pos_; }
  // Moves forward to byte offset `to` (>= offset()), counting lines. O(to - offset()).
  void advance_to(std::size_t to);
  std::string_view text() const { return data_; }

  // token()/token_in_line() parsed as a number; "expected <what>, found '<tok>'" otherwise.
  // Reals accept nan/inf (callers reject them with their own message).
  double real(std::string_view what);
  double real_in_line(std::string_view what);
  long long integer(std::string_view what);
  long long integer_in_line(std::string_view what);
  // An integer in [lo, hi]; "<what> <v> is out of range [lo, hi]" otherwise.
  long long integer_in(std::string_view what, long long lo, long long hi, bool in_line = false);

  // InputError at the current line.
  [[noreturn]] void fail(const std::string& what) const;
  // InputError at a given line.
  [[noreturn]] void fail_at(std::size_t line, const std::string& what) const;

 private:
  void skip_blanks();              // spaces, tabs, '\r' (not '\n')
  void skip_space_and_comments();  // everything blank, including line ends and comments
  std::string_view scan_token();
  std::string path_;
  std::string data_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  char comment_ = 0;
};

// Strict number parsing of a whole token ("+1", "1e3", "nan" accepted for reals). O(length).
bool parse_real(std::string_view tok, double& out);
bool parse_integer(std::string_view tok, long long& out);
// A token as it appears in messages: truncated to 40 characters, non-printable bytes as '?'.
std::string quote_token(std::string_view tok);

}  // namespace hexcycle::io
