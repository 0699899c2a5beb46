// RuntimeSetting and HeldSetting: a library setting found by name, held at a
// value and put back; nothing at all when the library is not there.
#include "runtime_setting.h"

#include <gtest/gtest.h>

namespace shellmorph {
namespace {

TEST(RuntimeSetting, IsNotFoundWithoutTheLibrary) {
  const RuntimeSetting missing = RuntimeSetting::find("no_such_get_function", "no_such_set");
  EXPECT_FALSE(missing.found());
  EXPECT_EQ(missing.get, nullptr);
  // One of the two is not enough.
  const RuntimeSetting half = RuntimeSetting::find("openblas_get_num_threads", "no_such_set");
  EXPECT_FALSE(half.found());
  EXPECT_EQ(half.get, nullptr);
  HeldSetting held(missing, 1);  // does nothing, and does not crash
  held.restore();
}

TEST(HeldSetting, HoldsTheValueAndPutsBackWhatWasThere) {
  const RuntimeSetting threads =
      RuntimeSetting::find("openblas_get_num_threads", "openblas_set_num_threads");
  ASSERT_TRUE(threads.found()) << "the BLAS in the process is not OpenBLAS";
  const int before = threads.get();
  threads.set(2);
  {
    HeldSetting held(threads, 1);
    EXPECT_EQ(threads.get(), 1);
    held.restore();
    EXPECT_EQ(threads.get(), 2);
    threads.set(3);  // restored once: the destructor leaves this alone
  }
  EXPECT_EQ(threads.get(), 3);
  {
    const HeldSetting held(threads, 1);
    EXPECT_EQ(threads.get(), 1);
  }
  EXPECT_EQ(threads.get(), 3);
  threads.set(before);
}

}  // namespace
}  // namespace shellmorph
