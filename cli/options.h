// A small command-line reader: options as `--name VALUE` or `--name=VALUE`,
// positionals in order, every malformed value a UsageError naming the option.
#pragma once

#include <string>
#include <vector>

namespace shellmorph::cli {

class OptionReader {
 public:
  explicit OptionReader(std::vector<std::string> args) : args_(std::move(args)) {}

  bool done() const { return next_ >= args_.size(); }
  //! The current argument starts with '-' (and is not a lone "-").
  bool at_option() const;
  //! If the current argument is option `name` (or one of its spellings),
  //! consumes it and its value.
  bool value(const std::string& name, std::string& out, const std::string& alias = "");
  //! If the current argument is flag `name`, consumes it.
  bool flag(const std::string& name, const std::string& alias = "");
  //! Consumes and returns the current argument as a positional.
  std::string positional() { return args_[next_++]; }
  //! Throws the UsageError for the current, unrecognized option.
  [[noreturn]] void reject(const std::string& command) const;

 private:
  std::vector<std::string> args_;
  size_t next_ = 0;
};

//! A finite number in [low, high], else UsageError "OPTION: ...".
double parse_number(const std::string& option, const std::string& text, double low, double high);
//! "A,B,...": one parse_number each (an empty item is an error).
std::vector<double> parse_number_list(const std::string& option, const std::string& text,
                                      double low, double high);
//! A whole number in [low, high], else UsageError "OPTION: ...".
int parse_integer(const std::string& option, const std::string& text, int low, int high);

//! Shortest text that reads back as the same double ("null" if not finite).
std::string format_number(double value);

}  // namespace shellmorph::cli
