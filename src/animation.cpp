#include "animation.h"

#include "errors.h"
#include "rigid.h"

#include <Eigen/Geometry>

#include <chrono>
#include <sstream>

namespace shellmorph {

double length_scale(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : mesh.positions) box.extend(p);
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

namespace {

std::vector<Vec3> blend(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double t) {
  std::vector<Vec3> x(a.size());
  for (size_t v = 0; v < x.size(); ++v) x[v] = (1 - t) * a[v] + t * b[v];
  return x;
}

//! Vertices the solver does not move: pins, and vertices on no triangle
//! (they carry no energy); both follow the keyframes linearly.
std::vector<bool> fixed_vertices(const ShellTopology& topology, const std::vector<int>& pins) {
  std::vector<bool> fixed(topology.vertex_count, false);
  for (int v : pins) fixed.at(v) = true;
  for (int v = 0; v < topology.vertex_count; ++v)
    if (!topology.referenced[v]) fixed[v] = true;
  return fixed;
}

//! The first guess for a frame: the previous frame, optionally extrapolated,
//! with the fixed vertices at their positions for this frame.
std::vector<Vec3> warm_start(const std::vector<std::vector<Vec3>>& frames, bool extrapolate,
                             const std::vector<bool>& fixed, const std::vector<Vec3>& fixed_at) {
  std::vector<Vec3> x = frames.back();
  const bool can_extrapolate = extrapolate && frames.size() >= 2;
  for (size_t v = 0; v < x.size(); ++v) {
    if (fixed[v])
      x[v] = fixed_at[v];
    else if (can_extrapolate)
      x[v] = 2 * frames.back()[v] - frames[frames.size() - 2][v];
  }
  return x;
}

std::string describe(const FrameReport& report) {
  std::ostringstream out;
  out << "frame " << report.frame << " (t = " << report.t << "): " << report.solve.reason
      << " after " << report.solve.iterations << " iterations (energy " << report.solve.final_energy
      << ")";
  return out.str();
}

}  // namespace

Interpolation interpolate(const TriangleMesh& source, const TriangleMesh& target,
                          const std::vector<int>& pins, const InterpolationOptions& options,
                          const FrameCallback& on_frame) {
  if (options.frames < 2) throw UsageError("--frames must be at least 2");
  const ShellModel model(source, {&target}, options.stiffness);
  const std::vector<bool> fixed = fixed_vertices(model.topology(), pins);
  const RigidPlacement placement(source.positions, target.positions, model.topology().referenced,
                                 pins);
  FrameSolver solver(model, fixed, length_scale(source), options.solver);

  Interpolation result;
  result.open_components = model.topology().open_component_count;
  result.frames.push_back(source.positions);
  const int last = options.frames - 1;
  for (int k = 1; k < last; ++k) {
    FrameReport report;
    report.frame = k;
    report.t = static_cast<double>(k) / last;
    std::vector<Vec3> x = warm_start(result.frames, options.extrapolate, fixed,
                                     blend(source.positions, target.positions, report.t));
    placement.place(report.t, x);
    const auto start = std::chrono::steady_clock::now();
    report.solve = solver.solve(model.targets({report.t}), x);
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!std::isfinite(report.solve.final_energy)) throw SolverError(describe(report));
    placement.place(report.t, x);
    result.frames.push_back(std::move(x));
    result.reports.push_back(report);
    if (on_frame) on_frame(report);
  }
  result.frames.push_back(target.positions);
  return result;
}

}  // namespace shellmorph
