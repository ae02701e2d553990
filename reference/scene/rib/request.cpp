#include "request.h"

#include <cmath>
#include <cstdio>

#include "tokenizer.h"

namespace reyes::rib {

static std::string format_number(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

std::string Value::describe() const {
  if (is_array) {
    size_t n = size();
    if (n == 0) return "an empty array";
    return "an array of " + std::to_string(n) + (kind == kNumber ? " number" : " string") +
           (n == 1 ? "" : "s");
  }
  if (kind == kNumber) return "number " + format_number(numbers.empty() ? 0 : numbers[0]);
  return "string \"" + (strings.empty() ? std::string() : strings[0]) + "\"";
}

void fail_at(const Request& r, int line, int column, const std::string& what) {
  throw_rib_error(r.file, line, column, r.name + ": " + what);
}
void fail_at(const Request& r, const Value& v, const std::string& what) {
  fail_at(r, v.line, v.column, what);
}
void fail_at(const Request& r, const std::string& what) {
  fail_at(r, r.line, r.column, what);
}

std::vector<double> param_numbers(const Request& r, const Param& p, size_t count) {
  const Value& v = p.value;
  if (!v.is_numeric())
    fail_at(r, v,
            "parameter \"" + p.name + "\" expects " + std::to_string(count) + " number" +
                (count == 1 ? "" : "s") + ", got " + v.describe());
  if (v.numbers.size() != count)
    fail_at(r, v,
            "parameter \"" + p.name + "\" expects " + std::to_string(count) + " number" +
                (count == 1 ? "" : "s") + ", got " + std::to_string(v.numbers.size()));
  return v.numbers;
}

double param_number(const Request& r, const Param& p) {
  return param_numbers(r, p, 1)[0];
}

std::string param_string(const Request& r, const Param& p) {
  const Value& v = p.value;
  if (v.kind != Value::kString || v.strings.size() != 1)
    fail_at(r, v, "parameter \"" + p.name + "\" expects one string, got " + v.describe());
  return v.strings[0];
}

double ArgReader::number(const char* what) {
  if (at_end()) fail_at(r_, std::string("missing argument: expected a number (") + what + ")");
  const Value& v = r_.args[i_];
  if (!v.is_numeric() || v.numbers.size() != 1)
    fail_at(r_, v, std::string("expected a number (") + what + "), got " + v.describe());
  ++i_;
  return v.numbers[0];
}

int ArgReader::integer(const char* what) {
  const Value* v = peek();
  double x = number(what);
  if (x != std::floor(x) || std::fabs(x) > 2147483647.0)
    fail_at(r_, *v, std::string("expected an integer (") + what + "), got " + format_number(x));
  return static_cast<int>(x);
}

std::string ArgReader::string(const char* what) {
  if (at_end()) fail_at(r_, std::string("missing argument: expected a string (") + what + ")");
  const Value& v = r_.args[i_];
  if (v.kind != Value::kString || v.strings.size() != 1)
    fail_at(r_, v, std::string("expected a string (") + what + "), got " + v.describe());
  ++i_;
  return v.strings[0];
}

std::vector<std::string> ArgReader::strings(const char* what) {
  if (at_end())
    fail_at(r_, std::string("missing argument: expected an array of strings (") + what + ")");
  const Value& v = r_.args[i_];
  const bool empty = v.is_array && v.is_numeric() && v.numbers.empty();
  if (!v.is_array || (v.kind != Value::kString && !empty))
    fail_at(r_, v, std::string("expected an array of strings (") + what + "), got " + v.describe());
  ++i_;
  return v.strings;
}

std::string ArgReader::handle(const char* what) {
  if (at_end()) fail_at(r_, std::string("missing argument: expected ") + what);
  const Value& v = r_.args[i_];
  if (v.size() != 1) fail_at(r_, v, std::string("expected ") + what + ", got " + v.describe());
  ++i_;
  return v.kind == Value::kString ? v.strings[0] : format_number(v.numbers[0]);
}

std::vector<double> ArgReader::numbers(size_t n, const char* what) {
  std::string expected = std::to_string(n) + " numbers (" + what + ")";
  if (at_end()) fail_at(r_, "missing arguments: expected " + expected);
  const Value& first = r_.args[i_];
  if (first.is_array) {
    if (!first.is_numeric())
      fail_at(r_, first, "expected " + expected + ", got " + first.describe());
    if (first.numbers.size() != n)
      fail_at(r_, first,
              "expected " + expected + ", got an array of " + std::to_string(first.numbers.size()));
    ++i_;
    return first.numbers;
  }
  std::vector<double> out;
  while (out.size() < n) {
    if (at_end())
      fail_at(r_,
              "missing arguments: expected " + expected + ", got " + std::to_string(out.size()));
    const Value& v = r_.args[i_];
    if (v.is_array || !v.is_numeric())
      fail_at(r_, v, "expected " + expected + ", got " + v.describe());
    out.push_back(v.numbers[0]);
    ++i_;
  }
  return out;
}

std::vector<Param> ArgReader::params() {
  std::vector<Param> out;
  while (!at_end()) {
    const Value& name = r_.args[i_];
    if (name.kind != Value::kString || name.is_array || name.strings.size() != 1)
      fail_at(r_, name, "expected a parameter name (a string), got " + name.describe());
    Param p;
    p.declaration = name.strings[0];
    p.line = name.line;
    p.column = name.column;
    // Inline declarations ("uniform float Kd", "color Cs"): the name is the last word.
    size_t end = p.declaration.find_last_not_of(" \t");
    if (end == std::string::npos) fail_at(r_, name, "empty parameter name");
    size_t begin = p.declaration.find_last_of(" \t", end);
    p.name = p.declaration.substr(begin == std::string::npos ? 0 : begin + 1,
                                  end - (begin == std::string::npos ? 0 : begin + 1) + 1);
    ++i_;
    if (at_end()) fail_at(r_, name, "parameter \"" + p.name + "\" has no value");
    p.value = r_.args[i_++];
    out.push_back(std::move(p));
  }
  return out;
}

void ArgReader::finish() {
  if (!at_end()) fail_at(r_, r_.args[i_], "unexpected extra argument: " + r_.args[i_].describe());
}

}  // namespace reyes::rib
