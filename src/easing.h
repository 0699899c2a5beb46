// Timing curves: map a frame's place in the animation, u = k/(N-1), to the
// interpolation time t, so motion can start and stop softly without more
// keyframes. The curves are CSS's cubic Béziers from (0,0) to (1,1).
#pragma once

#include <string>

namespace shellmorph {

class Easing {
 public:
  //! The identity: t = u.
  Easing() = default;
  //! The cubic Bézier with control points (x1, y1), (x2, y2).
  //! \throw UsageError unless x1 and x2 lie in [0, 1] and all are finite
  Easing(double x1, double y1, double x2, double y2);

  //! "linear", "in", "out", "in-out", or "x1,y1,x2,y2".
  //! \throw UsageError naming `option` for anything else
  static Easing parse(const std::string& text, const std::string& option = "--ease");

  //! t at u in [0, 1]; exactly 0 at 0 and 1 at 1.
  double operator()(double u) const;

 private:
  bool linear_ = true;
  double x1_ = 0, y1_ = 0, x2_ = 1, y2_ = 1;
};

}  // namespace shellmorph
