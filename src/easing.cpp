#include "easing.h"

#include "errors.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <vector>

namespace shellmorph {
namespace {

//! One coordinate of the Bézier (0, a, b, 1) at parameter s.
double bezier(double a, double b, double s) {
  const double r = 1 - s;
  return 3 * r * r * s * a + 3 * r * s * s * b + s * s * s;
}

//! Why the control points make no timing curve, or "" if they do.
std::string invalid_curve(double x1, double y1, double x2, double y2) {
  for (double v : {x1, y1, x2, y2})
    if (!std::isfinite(v)) return "control points must be finite numbers";
  if (x1 < 0 || x1 > 1 || x2 < 0 || x2 > 1)
    return "x1 and x2 must lie in [0, 1] (so that time runs forward)";
  return "";
}

}  // namespace

Easing::Easing(double x1, double y1, double x2, double y2)
    : linear_(false), x1_(x1), y1_(y1), x2_(x2), y2_(y2) {
  if (const std::string why = invalid_curve(x1, y1, x2, y2); !why.empty())
    throw UsageError("--ease: " + why);
}

Easing Easing::parse(const std::string& text, const std::string& option) {
  if (text == "linear") return Easing();
  if (text == "in") return Easing(0.42, 0, 1, 1);
  if (text == "out") return Easing(0, 0, 0.58, 1);
  if (text == "in-out") return Easing(0.42, 0, 0.58, 1);
  std::vector<double> values;
  std::istringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    double v = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size()) {
      values.clear();
      break;
    }
    values.push_back(v);
  }
  if (values.size() != 4)
    throw UsageError(option + ": '" + text +
                     "' is not a timing curve (expected linear, in, out, in-out or x1,y1,x2,y2)");
  if (const std::string why = invalid_curve(values[0], values[1], values[2], values[3]);
      !why.empty())
    throw UsageError(option + ": '" + text + "': " + why);
  return Easing(values[0], values[1], values[2], values[3]);
}

double Easing::operator()(double u) const {
  if (linear_ || u <= 0 || u >= 1) return u <= 0 ? 0.0 : u >= 1 ? 1.0 : u;
  // x(s) is monotone for x1, x2 in [0, 1]: bisect for x(s) = u, then y(s).
  double low = 0, high = 1;
  for (int i = 0; i < 60; ++i) {
    const double s = 0.5 * (low + high);
    (bezier(x1_, x2_, s) < u ? low : high) = s;
  }
  return bezier(y1_, y2_, 0.5 * (low + high));
}

}  // namespace shellmorph
