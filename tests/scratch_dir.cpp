#include "scratch_dir.h"

#include <dirent.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace shellmorph {

ScratchDir::ScratchDir(const std::string& prefix) {
  std::string name = ::testing::TempDir() + "/" + prefix + "-XXXXXX";
  if (::mkdtemp(name.data()) == nullptr) throw std::runtime_error("mkdtemp failed: " + name);
  path_ = name;
}

ScratchDir::~ScratchDir() {
  for (const std::string& file : files()) ::unlink((path_ + "/" + file).c_str());
  ::rmdir(path_.c_str());
}

std::vector<std::string> ScratchDir::files() const {
  std::vector<std::string> names;
  if (DIR* dir = ::opendir(path_.c_str())) {
    while (const dirent* entry = ::readdir(dir)) {
      const std::string name = entry->d_name;
      if (name != "." && name != "..") names.push_back(name);
    }
    ::closedir(dir);
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace shellmorph
