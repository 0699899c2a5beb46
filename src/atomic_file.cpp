#include "atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <streambuf>
#include <vector>

#include "errors.h"
#include "signal_cleanup.h"

namespace shellmorph {
namespace {

[[noreturn]] void throw_cannot_write(const std::string& path, int error_number) {
  throw OutputError(path + ": cannot write (" + std::strerror(error_number) + ")");
}

//! An output stream buffer on a file descriptor that remembers the errno of
//! the first failed write(2), so the caller can report why.
class FdStreamBuf : public std::streambuf {
 public:
  explicit FdStreamBuf(int fd) : fd_(fd), buffer_(1 << 16) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  FdStreamBuf(const FdStreamBuf&) = delete;
  FdStreamBuf& operator=(const FdStreamBuf&) = delete;

  //! errno of the first failed write, 0 if none failed.
  int error() const { return error_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }

  int sync() override { return drain() ? 0 : -1; }

 private:
  //! Writes the buffered bytes; false (and error_ set) on failure.
  bool drain() {
    const char* next = pbase();
    while (next < pptr()) {
      const ssize_t written = ::write(fd_, next, static_cast<size_t>(pptr() - next));
      if (written < 0) {
        if (errno == EINTR) continue;
        if (error_ == 0) error_ = errno;
        return false;
      }
      next += written;
    }
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return true;
  }

  int fd_;
  std::vector<char> buffer_;
  int error_ = 0;
};

//! The process umask, read without changing it (umask(2) can only be read by
//! setting it, which would race with other threads creating files).
mode_t current_umask() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "Umask:") {
      unsigned value = 0;
      if (status >> std::oct >> value) return static_cast<mode_t>(value);
      break;
    }
    status.ignore(1 << 20, '\n');
  }
  const mode_t mask = ::umask(022);
  ::umask(mask);
  return mask;
}

//! Permission bits for the new file: those of the file it replaces, or what
//! open(2) with 0666 would give.
mode_t permissions_for(const std::string& path) {
  struct stat existing {};
  if (::stat(path.c_str(), &existing) == 0 && S_ISREG(existing.st_mode)) {
    return existing.st_mode & 07777;
  }
  return 0666 & ~current_umask();
}

//! Owns the temporary file until it has been renamed into place: closes the
//! descriptor and removes the file on every early exit, and on a signal that
//! ends the process meanwhile (RemovedOnSignal).
class TemporaryFile {
 public:
  explicit TemporaryFile(const std::string& path) {
    std::vector<char> name(path.begin(), path.end());
    const char suffix[] = ".tmp-XXXXXX";
    name.insert(name.end(), suffix, suffix + sizeof(suffix));  // with the NUL
    fd_ = ::mkstemp(name.data());
    if (fd_ < 0) throw_cannot_write(path, errno);
    name_ = name.data();
    on_signal_ = std::make_unique<RemovedOnSignal>(name_);
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!committed_) ::unlink(name_.c_str());
  }

  int fd() const { return fd_; }
  const std::string& name() const { return name_; }

  //! Closes the descriptor; returns errno on failure, 0 on success.
  int close() {
    const int result = ::close(fd_);
    fd_ = -1;
    return result == 0 ? 0 : errno;
  }
  //! From now on the file is `path`'s and must not be removed.
  void commit() {
    committed_ = true;
    on_signal_->release();
  }

 private:
  int fd_ = -1;
  std::string name_;
  bool committed_ = false;
  std::unique_ptr<RemovedOnSignal> on_signal_;
};

//! Makes the rename itself durable. Best effort: the new file is already
//! complete and in place, so a failure here damages nothing.
void sync_directory_of(const std::string& path) {
  const std::string::size_type slash = path.rfind('/');
  const std::string directory =
      slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write_contents) {
  const mode_t mode = permissions_for(path);
  TemporaryFile temporary(path);
  if (::fchmod(temporary.fd(), mode) != 0) throw_cannot_write(path, errno);

  FdStreamBuf buffer(temporary.fd());
  std::ostream stream(&buffer);
  write_contents(stream);
  stream.flush();
  if (buffer.error() != 0) throw_cannot_write(path, buffer.error());
  if (!stream) {
    throw OutputError(path + ": cannot write (the output stream failed)");
  }

  if (::fsync(temporary.fd()) != 0) throw_cannot_write(path, errno);
  if (const int error = temporary.close()) throw_cannot_write(path, error);
  if (std::rename(temporary.name().c_str(), path.c_str()) != 0) {
    throw_cannot_write(path, errno);
  }
  temporary.commit();
  sync_directory_of(path);
}

}  // namespace shellmorph
