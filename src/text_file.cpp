#include "text_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "errors.h"

namespace shellmorph {

std::string read_text_file(const std::string& path) {
  std::FILE* stream = std::fopen(path.c_str(), "rb");
  if (stream == nullptr) {
    throw InputError(path + ": cannot open (" + std::strerror(errno) + ")");
  }
  std::string text;
  char buffer[65536];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof(buffer), stream)) > 0) text.append(buffer, got);
  const bool failed = std::ferror(stream) != 0;
  const int code = errno;
  std::fclose(stream);
  if (failed) {
    throw InputError(path + ": cannot read (" + std::strerror(code) + ")");
  }
  return text;
}

std::string printable(const std::string& token) {
  const std::size_t kShown = 40;
  std::string result;
  for (std::size_t i = 0; i < token.size() && i < kShown; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f && c != '\'' && c != '\\') {
      result += static_cast<char>(c);
    } else {
      char escaped[8];
      std::snprintf(escaped, sizeof(escaped), "\\x%02x", c);
      result += escaped;
    }
  }
  if (token.size() > kShown) result += "...";
  return result;
}

}  // namespace shellmorph
