// A process-wide setting of a library that may or may not be in the process
// (OpenBLAS's thread count, the OpenMP runtime's nesting limit), read and
// written through its get and set functions, found by name at run time, and
// held at a value for a while.
#pragma once

#include <dlfcn.h>

namespace shellmorph {

struct RuntimeSetting {
  int (*get)() = nullptr;
  void (*set)(int) = nullptr;
  //! Both functions, or neither when either is missing.
  static RuntimeSetting find(const char* get_name, const char* set_name) {
    RuntimeSetting s;
    s.get = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, get_name));
    s.set = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, set_name));
    if (!s.get || !s.set) s = RuntimeSetting();
    return s;
  }
  bool found() const { return set != nullptr; }
};

//! Holds `setting` at `value` from construction to restore() or
//! destruction, then puts back what it was; nothing without the library.
//! Not for settings that other threads change meanwhile: they would undo
//! each other.
class HeldSetting {
 public:
  HeldSetting(const RuntimeSetting& setting, int value) : setting_(setting) {
    if (!setting_.found()) return;
    saved_ = setting_.get();
    changed_ = saved_ != value;
    if (changed_) setting_.set(value);
  }
  ~HeldSetting() { restore(); }
  HeldSetting(const HeldSetting&) = delete;
  HeldSetting& operator=(const HeldSetting&) = delete;
  void restore() {
    if (changed_) setting_.set(saved_);
    changed_ = false;
  }

 private:
  RuntimeSetting setting_;
  int saved_ = 0;
  bool changed_ = false;
};

//! OpenBLAS's thread count. shellmorph holds it at 1 while it factors and
//! solves (supernodal_factorization.cpp, sparse_cholesky.cpp): its own
//! threads do the sharing, and the count changes how OpenBLAS rounds.
inline const RuntimeSetting& openblas_threads() {
  static const RuntimeSetting found =
      RuntimeSetting::find("openblas_get_num_threads", "openblas_set_num_threads");
  return found;
}

}  // namespace shellmorph
