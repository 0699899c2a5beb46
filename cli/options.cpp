#include "options.h"

#include "errors.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace shellmorph::cli {

bool OptionReader::at_option() const {
  const std::string& a = args_[next_];
  return a.size() > 1 && a[0] == '-';
}

bool OptionReader::value(const std::string& name, std::string& out, const std::string& alias) {
  const std::string& a = args_[next_];
  for (const std::string& spelling : {name, alias}) {
    if (spelling.empty()) continue;
    if (a == spelling) {
      if (next_ + 1 >= args_.size()) throw UsageError(spelling + ": missing value");
      out = args_[next_ + 1];
      next_ += 2;
      return true;
    }
    if (a.rfind(spelling + "=", 0) == 0) {
      out = a.substr(spelling.size() + 1);
      next_ += 1;
      return true;
    }
  }
  return false;
}

bool OptionReader::flag(const std::string& name, const std::string& alias) {
  const std::string& a = args_[next_];
  if (a != name && (alias.empty() || a != alias)) return false;
  ++next_;
  return true;
}

void OptionReader::reject(const std::string& command) const {
  throw UsageError("unknown option '" + args_[next_] + "' (see 'shellmorph " + command +
                   " --help')");
}

double parse_number(const std::string& option, const std::string& text, double low, double high) {
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value))
    throw UsageError(option + ": '" + text + "' is not a number");
  if (value < low || value > high) {
    std::ostringstream message;
    message << option << ": " << text << " is out of range (expected " << format_number(low)
            << " to " << format_number(high) << ")";
    throw UsageError(message.str());
  }
  return value;
}

std::vector<double> parse_number_list(const std::string& option, const std::string& text,
                                      double low, double high) {
  std::vector<double> numbers;
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t end = std::min(text.find(',', begin), text.size());
    numbers.push_back(parse_number(option, text.substr(begin, end - begin), low, high));
    begin = end + 1;
  }
  return numbers;
}

int parse_integer(const std::string& option, const std::string& text, int low, int high) {
  long long value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec == std::errc::invalid_argument || ptr != end)
    throw UsageError(option + ": '" + text + "' is not a whole number");
  if (ec == std::errc::result_out_of_range || value < low || value > high)
    throw UsageError(option + ": " + text + " is out of range (expected " + std::to_string(low) +
                     " to " + std::to_string(high) + ")");
  return static_cast<int>(value);
}

std::string format_number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  const auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, ec == std::errc() ? ptr : buffer);
}

}  // namespace shellmorph::cli
