#include "stdin_input.h"

#include "errors.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace shellmorph {

bool is_stdin_format(const std::string& format) {
  return format == "obj" || format == "off" || format == "ply" || format == "stl" ||
         format == "glb";
}

TemporaryFile::TemporaryFile(const std::string& extension) {
  const char* dir = std::getenv("TMPDIR");
  std::string name = std::string(dir && *dir ? dir : "/tmp") + "/shellmorph-XXXXXX." + extension;
  std::vector<char> buffer(name.begin(), name.end());
  buffer.push_back('\0');
  const int fd = ::mkstemps(buffer.data(), static_cast<int>(extension.size() + 1));
  if (fd < 0)
    throw OutputError(name + ": cannot create a temporary file (" + std::strerror(errno) + ")");
  ::close(fd);
  path_ = buffer.data();
  on_signal_ = std::make_unique<RemovedOnSignal>(path_);
}

TemporaryFile::~TemporaryFile() { std::remove(path_.c_str()); }

void spool_stdin(const TemporaryFile& file) {
  if (::isatty(STDIN_FILENO))
    throw InputError("-: standard input is a terminal (expected a mesh piped in)");
  std::FILE* out = std::fopen(file.path().c_str(), "wb");
  if (!out) throw OutputError(file.path() + ": cannot write (" + std::strerror(errno) + ")");
  char chunk[1 << 16];
  size_t total = 0;
  bool ok = true;
  while (true) {
    const ssize_t n = ::read(STDIN_FILENO, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0)
      throw InputError(std::string("-: cannot read standard input (") + std::strerror(errno) + ")");
    if (n == 0) break;
    ok = ok && std::fwrite(chunk, 1, static_cast<size_t>(n), out) == static_cast<size_t>(n);
    total += static_cast<size_t>(n);
  }
  ok = std::fclose(out) == 0 && ok;
  if (!ok) throw OutputError(file.path() + ": cannot write (disk full?)");
  if (total == 0) throw InputError("-: standard input is empty (expected a mesh)");
}

void copy_to_stdout(const std::string& path) {
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (!in) throw OutputError(path + ": cannot read back (" + std::strerror(errno) + ")");
  char chunk[1 << 16];
  bool ok = true;
  size_t n = 0;
  while (ok && (n = std::fread(chunk, 1, sizeof chunk, in)) > 0)
    ok = std::fwrite(chunk, 1, n, stdout) == n;
  std::fclose(in);
  ok = ok && std::fflush(stdout) == 0;
  if (!ok) throw OutputError(std::string("-: cannot write (") + std::strerror(errno) + ")");
}

std::string name_as_stdin(std::string message, const std::string& path) {
  for (size_t at = message.find(path); at != std::string::npos; at = message.find(path, at + 1))
    message.replace(at, path.size(), "-");
  return message;
}

}  // namespace shellmorph
