#include "tokenizer.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "reyes/scene/rib_parser.h"

namespace reyes::rib {

std::string location_prefix(const std::string& file, int line, int column) {
  if (line <= 0) return file + ": ";
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
}

void throw_rib_error(const std::string& file, int line, int column, const std::string& what) {
  throw RibError(location_prefix(file, line, column) + "error: " + what, file, line, column);
}

std::string describe(const Token& t) {
  switch (t.type) {
    case TokenType::kWord:
      return "request '" + t.text + "'";
    case TokenType::kString:
      return "string \"" + t.text + "\"";
    case TokenType::kNumber:
      return "number " + t.text;
    case TokenType::kArrayBegin:
      return "'['";
    case TokenType::kArrayEnd:
      return "']'";
    case TokenType::kEnd:
      break;
  }
  return "end of file";
}

Tokenizer::Tokenizer(std::string text, std::string file)
    : text_(std::move(text)), file_(std::move(file)) {}

const Token& Tokenizer::peek() {
  if (!has_peek_) {
    peek_ = scan();
    has_peek_ = true;
  }
  return peek_;
}

Token Tokenizer::next() {
  peek();
  has_peek_ = false;
  return std::move(peek_);
}

void Tokenizer::advance() {
  if (pos_ >= text_.size()) return;
  if (text_[pos_] == '\n') {
    ++line_;
    column_ = 1;
  } else {
    ++column_;
  }
  ++pos_;
}

static bool is_space(unsigned char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

static bool is_delimiter(unsigned char c) {
  return c == '\0' || is_space(c) || c == '[' || c == ']' || c == '"' || c == '#';
}

void Tokenizer::skip_space_and_comments() {
  while (pos_ < text_.size()) {
    unsigned char c = static_cast<unsigned char>(text_[pos_]);
    if (is_space(c)) {
      advance();
    } else if (c == '#') {
      // '#' comments and '##' structure hints both run to the end of the line.
      while (pos_ < text_.size() && text_[pos_] != '\n') advance();
    } else {
      return;
    }
  }
}

Token Tokenizer::scan() {
  skip_space_and_comments();
  Token t;
  t.line = line_;
  t.column = column_;
  if (pos_ >= text_.size()) return t;  // kEnd
  unsigned char c = static_cast<unsigned char>(text_[pos_]);
  if (c == '"') return scan_string();
  if (c == '[') {
    advance();
    t.type = TokenType::kArrayBegin;
    t.text = "[";
    return t;
  }
  if (c == ']') {
    advance();
    t.type = TokenType::kArrayEnd;
    t.text = "]";
    return t;
  }
  if (c < 0x20 || c >= 0x7f) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", unsigned(c));
    throw_rib_error(file_, line_, column_,
                    std::string("unexpected byte ") + hex +
                        " outside a string: binary RIB and non-printable characters are not "
                        "supported (expected ASCII RIB)");
  }
  return scan_bare();
}

Token Tokenizer::scan_string() {
  Token t;
  t.type = TokenType::kString;
  t.line = line_;
  t.column = column_;
  advance();  // opening quote
  for (;;) {
    if (pos_ >= text_.size())
      throw_rib_error(file_, t.line, t.column,
                      "unterminated string: expected a closing '\"' before end of file");
    char c = text_[pos_];
    if (c == '"') {
      advance();
      return t;
    }
    if (c != '\\') {
      t.text += c;
      advance();
      continue;
    }
    advance();                           // the backslash
    if (pos_ >= text_.size()) continue;  // reported as unterminated above
    char e = text_[pos_];
    switch (e) {
      case 'n':
        t.text += '\n';
        break;
      case 't':
        t.text += '\t';
        break;
      case 'r':
        t.text += '\r';
        break;
      case 'b':
        t.text += '\b';
        break;
      case 'f':
        t.text += '\f';
        break;
      case '\n':
        break;  // line continuation
      case '0':
      case '1':
      case '2':
      case '3':
      case '4':
      case '5':
      case '6':
      case '7': {
        int value = 0, digits = 0;
        while (digits < 3 && pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '7') {
          value = value * 8 + (text_[pos_] - '0');
          advance();
          ++digits;
        }
        t.text += static_cast<char>(value);
        continue;
      }
      default:
        t.text += e;
        break;  // \" \\ and any other escaped character stand for themselves
    }
    advance();
  }
}

// A strict RIB number: [+-] (digits [. digits] | . digits) [(e|E) [+-] digits].
static bool is_number_spelling(const std::string& s) {
  size_t i = 0, n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  size_t mantissa_digits = 0;
  while (i < n && s[i] >= '0' && s[i] <= '9') ++i, ++mantissa_digits;
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && s[i] >= '0' && s[i] <= '9') ++i, ++mantissa_digits;
  }
  if (mantissa_digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    size_t exponent_digits = 0;
    while (i < n && s[i] >= '0' && s[i] <= '9') ++i, ++exponent_digits;
    if (exponent_digits == 0) return false;
  }
  return i == n;
}

static bool non_finite_spelling(const std::string& s, double& value) {
  std::string body = s;
  double sign = 1;
  if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
    if (body[0] == '-') sign = -1;
    body.erase(0, 1);
  }
  for (char& c : body) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (body == "nan" || body == "qnan" || body == "snan") {
    value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (body == "inf" || body == "infinity") {
    value = sign * std::numeric_limits<double>::infinity();
    return true;
  }
  return false;
}

Token Tokenizer::scan_bare() {
  Token t;
  t.line = line_;
  t.column = column_;
  while (!is_delimiter(static_cast<unsigned char>(at(pos_)))) {
    unsigned char c = static_cast<unsigned char>(text_[pos_]);
    if (c < 0x20 || c >= 0x7f) break;  // reported by the next scan()
    t.text += text_[pos_];
    advance();
  }
  if (is_number_spelling(t.text)) {
    t.type = TokenType::kNumber;
    // An overflow (1e999) gives +-Inf, which the parser reports with the request's name.
    t.number = std::strtod(t.text.c_str(), nullptr);
    return t;
  }
  if (non_finite_spelling(t.text, t.number)) {
    t.type = TokenType::kNumber;
    return t;
  }
  unsigned char first = static_cast<unsigned char>(t.text[0]);
  if (std::isalpha(first) || first == '_') {
    t.type = TokenType::kWord;
    return t;
  }
  throw_rib_error(file_, t.line, t.column,
                  "malformed token '" + t.text + "': expected a number, a string or a request");
}

}  // namespace reyes::rib
