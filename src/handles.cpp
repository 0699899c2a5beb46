#include "handles.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <map>

#include "errors.h"
#include "text_file.h"

namespace shellmorph {
namespace {

bool is_separator(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f' || c == ',';
}

//! The fields of one line, without its comment.
std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t i = 0;
  const std::size_t end = std::min(line.find('#'), line.size());
  while (i < end) {
    if (is_separator(line[i])) {
      ++i;
      continue;
    }
    const std::size_t begin = i;
    while (i < end && !is_separator(line[i])) ++i;
    fields.push_back(line.substr(begin, i - begin));
  }
  return fields;
}

class HandleParser {
 public:
  HandleParser(const std::string& name, int vertex_count)
      : name_(name), vertex_count_(vertex_count) {}

  void add_line(const std::string& text, int line) {
    const std::vector<std::string> fields = fields_of(text);
    if (fields.empty()) return;
    if (fields.size() != 4) {
      fail(line, "expected INDEX X Y Z (got " + std::to_string(fields.size()) + " field" +
                     (fields.size() == 1 ? "" : "s") + ")");
    }
    Handle handle{vertex(fields[0], line), Vec3::Zero()};
    for (int d = 0; d < 3; ++d) handle.position[d] = coordinate(fields[d + 1], line);
    const auto [at, inserted] = first_line_.emplace(handle.vertex, line);
    if (!inserted) {
      fail(line, "vertex " + std::to_string(handle.vertex) + " is given twice (first on line " +
                     std::to_string(at->second) + ")");
    }
    handles_.push_back(handle);
  }

  std::vector<Handle> handles() const {
    if (handles_.empty()) {
      throw InputError(name_ + ": no handles (expected at least one line INDEX X Y Z)");
    }
    std::vector<Handle> sorted = handles_;
    std::sort(sorted.begin(), sorted.end(),
              [](const Handle& a, const Handle& b) { return a.vertex < b.vertex; });
    return sorted;
  }

 private:
  int vertex(const std::string& token, int line) const {
    const bool digits =
        std::all_of(token.begin(), token.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!digits) {
      fail(line, "'" + printable(token) + "' is not a vertex index (expected an integer from 0)");
    }
    long long value = 0;
    for (const char c : token) value = std::min<long long>(LLONG_MAX / 16, value * 10 + (c - '0'));
    if (value >= vertex_count_) {
      fail(line, "vertex " + printable(token) + " out of range (mesh has " +
                     std::to_string(vertex_count_) + " vertices)");
    }
    return static_cast<int>(value);
  }

  double coordinate(const std::string& token, int line) const {
    char* end = nullptr;
    const double value = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || !std::isfinite(value)) {
      fail(line, "'" + printable(token) + "' is not a coordinate (expected a finite number)");
    }
    return value;
  }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(name_ + ":" + std::to_string(line) + ": " + what);
  }

  const std::string& name_;
  int vertex_count_;
  std::vector<Handle> handles_;
  std::map<int, int> first_line_;  //!< vertex -> line it was given on
};

}  // namespace

std::vector<Handle> parse_handle_list(const std::string& text, const std::string& name,
                                      int vertex_count) {
  HandleParser parser(name, vertex_count);
  int line = 1;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    parser.add_line(text.substr(begin, end - begin), line++);
    begin = end + 1;
  }
  return parser.handles();
}

std::vector<Handle> read_handle_list(const std::string& path, int vertex_count) {
  return parse_handle_list(read_text_file(path), path, vertex_count);
}

}  // namespace shellmorph
