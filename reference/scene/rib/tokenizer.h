// RIB tokenizer: turns ASCII RIB text into request words, strings, numbers and array brackets,
// each with its line and column. Binary RIB is rejected with a clear error.
#pragma once

#include <string>

namespace reyes::rib {

enum class TokenType { kWord, kString, kNumber, kArrayBegin, kArrayEnd, kEnd };

struct Token {
  TokenType type = TokenType::kEnd;
  std::string text;   // the word, the string's contents (escapes resolved) or the number's spelling
  double number = 0;  // kNumber only; may be NaN or +-Inf (spelled nan/inf, or an overflow)
  int line = 0, column = 0;
};

// "file:line:column: error: what" as a RibError.
[[noreturn]] void throw_rib_error(const std::string& file, int line, int column,
                                  const std::string& what);
// "file:line:column: " (or "file: " when line is 0).
std::string location_prefix(const std::string& file, int line, int column);
// How a token reads in a message: `number 1.5`, `string "abc"`, `'['`, `end of file`.
std::string describe(const Token& t);

class Tokenizer {
 public:
  Tokenizer(std::string text, std::string file);

  const Token& peek();  // the next token, not consumed
  Token next();         // consumes it
  const std::string& file() const { return file_; }

 private:
  Token scan();
  void skip_space_and_comments();
  Token scan_string();
  Token scan_bare();
  char at(size_t i) const { return i < text_.size() ? text_[i] : '\0'; }
  void advance();  // one byte, tracking line and column

  std::string text_, file_;
  size_t pos_ = 0;
  int line_ = 1, column_ = 1;
  bool has_peek_ = false;
  Token peek_;
};

}  // namespace reyes::rib
