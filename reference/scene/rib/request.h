// One RIB request with its arguments, and typed access to them: positional arguments and the
// "name" value parameter list, each failing with a file:line:column error that says what was
// expected.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace reyes::rib {

// One argument: a number, a string, or an array of either. `[]` is an empty number array that
// also passes for an empty string array.
struct Value {
  enum Kind { kNumber, kString };
  Kind kind = kNumber;
  bool is_array = false;
  std::vector<double> numbers;
  std::vector<std::string> strings;
  int line = 0, column = 0;

  size_t size() const { return kind == kNumber ? numbers.size() : strings.size(); }
  bool is_numeric() const { return kind == kNumber; }
  std::string describe() const;  // `number 3`, `string "a"`, `array of 3 numbers`...
};

struct Request {
  std::string name;
  std::string file;
  int line = 0, column = 0;
  std::vector<Value> args;
};

[[noreturn]] void fail_at(const Request& r, int line, int column, const std::string& what);
[[noreturn]] void fail_at(const Request& r, const Value& v, const std::string& what);
[[noreturn]] void fail_at(const Request& r, const std::string& what);  // at the request word

// A parameter of a parameter list. `name` is the last word of the declaration ("uniform float
// Kd" -> "Kd").
struct Param {
  std::string name, declaration;
  int line = 0, column = 0;  // of the name string
  Value value;
};

// Typed reads of a parameter's value: `count` numbers (scalar or array), or one string.
std::vector<double> param_numbers(const Request& r, const Param& p, size_t count);
double param_number(const Request& r, const Param& p);
std::string param_string(const Request& r, const Param& p);

class ArgReader {
 public:
  explicit ArgReader(const Request& r) : r_(r) {}

  bool at_end() const { return i_ >= r_.args.size(); }
  const Value* peek() const { return at_end() ? nullptr : &r_.args[i_]; }
  // A number: a bare number or an array of one.
  double number(const char* what);
  int integer(const char* what);  // a number with an integral value
  std::string string(const char* what);
  // An array of strings (`[]` passes as an empty one).
  std::vector<std::string> strings(const char* what);
  // `n` numbers: n bare numbers, or one array of n.
  std::vector<double> numbers(size_t n, const char* what);
  // Either a string or a number (light handles), as a string.
  std::string handle(const char* what);
  // The rest: "name" value pairs.
  std::vector<Param> params();
  // Fails if arguments remain.
  void finish();

 private:
  const Request& r_;
  size_t i_ = 0;
};

}  // namespace reyes::rib
