#include "pins.h"

#include <algorithm>
#include <climits>
#include <string>
#include <utility>
#include <vector>

#include "errors.h"
#include "text_file.h"

namespace shellmorph {
namespace {

//! Stands for every number too large for an int; out of range for any mesh.
constexpr long long kTooLarge = static_cast<long long>(INT_MAX) + 1;

bool is_separator(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f' || c == ',';
}

bool is_digits(const std::string& text) {
  return !text.empty() &&
         std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
}

//! Digits to a number, saturating at kTooLarge instead of wrapping.
long long to_number(const std::string& digits) {
  long long value = 0;
  for (const char c : digits) {
    value = std::min(kTooLarge, value * 10 + (c - '0'));
  }
  return value;
}

//! Parses tokens one at a time and collects their inclusive ranges.
class PinParser {
 public:
  PinParser(const std::string& name, int vertex_count) : name_(name), vertex_count_(vertex_count) {}

  void add_token(const std::string& token, int line) {
    const std::size_t dash = token.find('-', 1);
    const std::string first = token.substr(0, dash);
    const std::string last = dash == std::string::npos ? first : token.substr(dash + 1);
    if (token[0] == '-' && is_digits(token.substr(1))) {
      fail(line, "'" + printable(token) + "' is negative (expected a vertex index from 0)");
    }
    if (!is_digits(first) || !is_digits(last)) {
      fail(line,
           "'" + printable(token) + "' is not a vertex index (expected an integer or a range a-b)");
    }
    const long long a = checked_vertex(first, line);
    const long long b = checked_vertex(last, line);
    if (a > b) {
      fail(line, "range " + printable(token) + " is reversed (expected a-b with a <= b)");
    }
    ranges_.emplace_back(static_cast<int>(a), static_cast<int>(b));
  }

  std::vector<int> vertices() const {
    if (ranges_.empty()) {
      throw InputError(name_ + ": no vertex indices (expected at least one)");
    }
    std::vector<std::pair<int, int>> sorted = ranges_;
    std::sort(sorted.begin(), sorted.end());
    std::vector<int> result;
    long long next = 0;  // first vertex not yet emitted; overlapping ranges skip it
    for (const auto& [a, b] : sorted) {
      for (long long v = std::max<long long>(a, next); v <= b; ++v) {
        result.push_back(static_cast<int>(v));
      }
      next = std::max<long long>(next, static_cast<long long>(b) + 1);
    }
    return result;
  }

 private:
  long long checked_vertex(const std::string& digits, int line) const {
    const long long vertex = to_number(digits);
    if (vertex >= vertex_count_) {
      fail(line, "vertex " + printable(digits) + " out of range (mesh has " +
                     std::to_string(vertex_count_) + " vertices)");
    }
    return vertex;
  }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(name_ + ":" + std::to_string(line) + ": " + what);
  }

  const std::string& name_;                  //!< the list's name, for messages
  int vertex_count_;                         //!< valid indices are below this
  std::vector<std::pair<int, int>> ranges_;  //!< inclusive, in file order
};

}  // namespace

std::vector<int> parse_pin_list(const std::string& text, const std::string& name,
                                int vertex_count) {
  PinParser parser(name, vertex_count);
  int line = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (is_separator(c)) {
      ++i;
    } else if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
    } else {
      const std::size_t begin = i;
      while (i < text.size() && !is_separator(text[i]) && text[i] != '#') ++i;
      parser.add_token(text.substr(begin, i - begin), line);
    }
  }
  return parser.vertices();
}

std::vector<int> read_pin_list(const std::string& path, int vertex_count) {
  return parse_pin_list(read_text_file(path), path, vertex_count);
}

}  // namespace shellmorph
