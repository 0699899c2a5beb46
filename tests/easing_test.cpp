#include "easing.h"
#include "errors.h"

#include <gtest/gtest.h>

namespace shellmorph {
namespace {

TEST(Easing, LinearIsTheIdentity) {
  const Easing linear = Easing::parse("linear");
  for (double u : {0.0, 0.1, 0.5, 0.93, 1.0}) EXPECT_EQ(linear(u), u);
}

TEST(Easing, CurvesKeepTheEndsAndOrder) {
  for (const char* name : {"in", "out", "in-out", "0.25,0.1,0.25,1"}) {
    const Easing e = Easing::parse(name);
    EXPECT_EQ(e(0.0), 0.0) << name;
    EXPECT_EQ(e(1.0), 1.0) << name;
    double previous = 0;
    for (int k = 1; k <= 20; ++k) {
      const double t = e(k / 20.0);
      EXPECT_GT(t, previous) << name << " at " << k;
      previous = t;
    }
  }
}

TEST(Easing, InStartsSlowOutEndsSlowInOutIsSymmetric) {
  const Easing in = Easing::parse("in"), out = Easing::parse("out"), both = Easing::parse("in-out");
  EXPECT_LT(in(0.25), 0.25);
  EXPECT_GT(out(0.25), 0.25);
  EXPECT_NEAR(both(0.5), 0.5, 1e-12);
  EXPECT_NEAR(both(0.2) + both(0.8), 1.0, 1e-12);
  // CSS ease-in-out at 25 % of the time: the Bezier solved independently.
  EXPECT_NEAR(both(0.25), 0.1291, 1e-3);
}

TEST(Easing, RejectsWhatIsNoTimingCurve) {
  EXPECT_THROW(Easing::parse("fast"), UsageError);
  EXPECT_THROW(Easing::parse("0.1,0.2,0.3"), UsageError);
  EXPECT_THROW(Easing::parse("1.5,0,0.5,1"), UsageError);  // x outside [0, 1]
  EXPECT_THROW(Easing::parse("0.1,nan,0.5,1"), UsageError);
  try {
    Easing::parse("-0.1,0,1,1");
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--ease: '-0.1,0,1,1': x1 and x2"), std::string::npos);
  }
}

}  // namespace
}  // namespace shellmorph
