#include "io/text_scanner.h"

#include <charconv>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "io/input_file.h"

namespace hexcycle::io {

TextScanner::TextScanner(std::string path) : path_(std::move(path)) {
  check_input_file(path_);
  std::ifstream in(path_, std::ios::binary);
  if (!in) throw InputError(path_, 0, "cannot open file for reading");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path_, 0, "cannot read file");
  in.seekg(0, std::ios::beg);
  data_.resize(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(data_.data(), size)) throw InputError(path_, 0, "cannot read file");
}

TextScanner::TextScanner(std::string path, std::string text) : path_(std::move(path)), data_(std::move(text)) {}

std::size_t TextScanner::line() const {
  // At the end of a file that ends with a line break, report the last line, not the empty one after it.
  if (pos_ == data_.size() && pos_ > 0 && data_.back() == '\n' && line_ > 1) return line_ - 1;
  return line_;
}

void TextScanner::fail(const std::string& what) const { throw InputError(path_, line(), what); }
void TextScanner::fail_at(std::size_t line, const std::string& what) const { throw InputError(path_, line, what); }

void TextScanner::skip_blanks() {
  const std::size_t n = data_.size();
  while (pos_ < n) {
    const char c = data_[pos_];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
      ++pos_;
    } else if (comment_ != 0 && c == comment_) {
      while (pos_ < n && data_[pos_] != '\n') ++pos_;
    } else {
      break;
    }
  }
}

void TextScanner::skip_space_and_comments() {
  const std::size_t n = data_.size();
  while (pos_ < n) {
    skip_blanks();
    if (pos_ < n && data_[pos_] == '\n') {
      ++pos_;
      ++line_;
    } else {
      break;
    }
  }
}

std::string_view TextScanner::scan_token() {
  const std::size_t n = data_.size();
  const std::size_t b = pos_;
  while (pos_ < n) {
    const char c = data_[pos_];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') break;
    ++pos_;
  }
  return std::string_view(data_).substr(b, pos_ - b);
}

bool TextScanner::at_end() {
  skip_space_and_comments();
  return pos_ >= data_.size();
}

std::string_view TextScanner::token(std::string_view what) {
  skip_space_and_comments();
  if (pos_ >= data_.size()) fail("unexpected end of file (expected " + std::string(what) + ")");
  return scan_token();
}

std::string_view TextScanner::peek() {
  skip_space_and_comments();
  const std::size_t pos = pos_;
  const std::string_view tok = scan_token();
  pos_ = pos;
  return tok;
}

std::string_view TextScanner::token_in_line(std::string_view what) {
  skip_blanks();
  if (pos_ >= data_.size()) fail("unexpected end of file (expected " + std::string(what) + ")");
  if (data_[pos_] == '\n') fail("line ends early (expected " + std::string(what) + ")");
  return scan_token();
}

bool TextScanner::line_done() {
  skip_blanks();
  return pos_ >= data_.size() || data_[pos_] == '\n';
}

void TextScanner::end_line(std::string_view context) {
  skip_blanks();
  if (pos_ < data_.size() && data_[pos_] != '\n') {
    const std::string_view tok = scan_token();
    fail("unexpected '" + quote_token(tok) + "' at the end of the line (" + std::string(context) + ")");
  }
  if (pos_ < data_.size()) {
    ++pos_;
    ++line_;
  }
}

std::string_view TextScanner::rest_of_line() {
  skip_blanks();
  const std::size_t b = pos_;
  while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  std::size_t e = pos_;
  while (e > b && (data_[e - 1] == ' ' || data_[e - 1] == '\t' || data_[e - 1] == '\r')) --e;
  if (pos_ < data_.size()) {
    ++pos_;
    ++line_;
  }
  return std::string_view(data_).substr(b, e - b);
}

void TextScanner::skip_line() {
  while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
  if (pos_ < data_.size()) {
    ++pos_;
    ++line_;
  }
}

void TextScanner::advance_to(std::size_t to) {
  if (to > data_.size()) to = data_.size();
  for (; pos_ < to; ++pos_) {
    if (data_[pos_] == '\n') ++line_;
  }
}

static std::string expected_found(std::string_view what, std::string_view tok) {
  return "expected " + std::string(what) + ", found '" + quote_token(tok) + "'";
}

double TextScanner::real(std::string_view what) {
  const std::string_view tok = token(what);
  double v = 0;
  if (!parse_real(tok, v)) fail(expected_found(what, tok));
  return v;
}

double TextScanner::real_in_line(std::string_view what) {
  const std::string_view tok = token_in_line(what);
  double v = 0;
  if (!parse_real(tok, v)) fail(expected_found(what, tok));
  return v;
}

long long TextScanner::integer(std::string_view what) {
  const std::string_view tok = token(what);
  long long v = 0;
  if (!parse_integer(tok, v)) fail(expected_found(what, tok));
  return v;
}

long long TextScanner::integer_in_line(std::string_view what) {
  const std::string_view tok = token_in_line(what);
  long long v = 0;
  if (!parse_integer(tok, v)) fail(expected_found(what, tok));
  return v;
}

long long TextScanner::integer_in(std::string_view what, long long lo, long long hi, bool in_line) {
  const long long v = in_line ? integer_in_line(what) : integer(what);
  if (v < lo || v > hi) {
    fail(std::string(what) + " " + std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) +
         "]");
  }
  return v;
}

bool parse_real(std::string_view tok, double& out) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  auto [p, ec] = std::from_chars(b, e, out);
  if (ec == std::errc::result_out_of_range && p == e) {
    // Denormal underflow or overflow: strtod gives the rounded value (0 or inf).
    out = std::strtod(std::string(tok).c_str(), nullptr);
    return true;
  }
  return ec == std::errc() && p == e;
}

bool parse_integer(std::string_view tok, long long& out) {
  const char* b = tok.data();
  const char* e = b + tok.size();
  if (b != e && *b == '+') ++b;
  if (b == e) return false;
  auto [p, ec] = std::from_chars(b, e, out);
  return ec == std::errc() && p == e;
}

std::string quote_token(std::string_view tok) {
  std::string s;
  const std::size_t n = tok.size() < 40 ? tok.size() : 40;
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(tok[i]);
    s += (c >= 32 && c < 127) ? static_cast<char>(c) : '?';
  }
  if (tok.size() > n) s += "...";
  return s;
}

}  // namespace hexcycle::io
