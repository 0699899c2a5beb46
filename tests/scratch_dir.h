// Test helper: a fresh directory for the files one test writes.
#pragma once

#include <string>
#include <vector>

namespace shellmorph {

//! A fresh directory under the test temp dir ("PREFIX-XXXXXX"), removed with
//! its files when the object goes.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix = "shellmorph_test");
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

  //! Names of the files in the directory, sorted.
  std::vector<std::string> files() const;

 private:
  std::string path_;
};

}  // namespace shellmorph
