// Quality and speed on real keyframe pairs (DESIGN.md §6) for a grid of
// stiffnesses: per-frame worst relative RMS edge-length error, RMS dihedral
// error and relative volume error, next to linear blending's, plus
// iterations and seconds per frame.
//
//   bench_real_pairs SOURCE TARGET PINS [frames]

#include "animation.h"
#include "keyframes.h"
#include "quality.h"

#include <chrono>
#include <cstdio>
#include <string>

using namespace shellmorph;

namespace {

//! Worst frame of each figure.
FrameQuality worst(const ShellModel& model, const std::vector<std::vector<Vec3>>& frames) {
  FrameQuality w;
  const int last = static_cast<int>(frames.size()) - 1;
  for (int k = 1; k < last; ++k) {
    const FrameQuality q = measure_quality(model, model.targets({double(k) / last}), frames[k]);
    w.edge_length_error = std::max(w.edge_length_error, q.edge_length_error);
    w.dihedral_error = std::max(w.dihedral_error, q.dihedral_error);
    w.volume_error = std::max(w.volume_error, q.volume_error);
  }
  return w;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: bench_real_pairs SOURCE TARGET PINS [frames]\n");
    return 1;
  }
  const MeshFile source = load_keyframe(argv[1]);
  const MeshFile target = load_keyframe(argv[2], &source);
  const std::vector<int> pins = load_pins({argv[3]}, source);
  const int frames = argc > 4 ? std::stoi(argv[4]) : 11;

  std::vector<std::vector<Vec3>> linear;
  for (int k = 0; k < frames; ++k) {
    const double t = double(k) / (frames - 1);
    std::vector<Vec3> x(source.mesh.positions.size());
    for (size_t v = 0; v < x.size(); ++v)
      x[v] = (1 - t) * source.mesh.positions[v] + t * target.mesh.positions[v];
    linear.push_back(std::move(x));
  }
  std::printf("%d vertices, %zu pins, %d frames\n", source.mesh.vertex_count(), pins.size(),
              frames);
  std::printf("%-8s %-8s %-8s %10s %10s %10s %7s %8s\n", "lambda", "mu", "nu", "edge_%", "dihedral",
              "volume_%", "iters", "s/frame");
  const Stiffness defaults;
  {
    const ShellModel model(source.mesh, {&target.mesh}, defaults);
    const FrameQuality q = worst(model, linear);
    std::printf("%-26s %10.4f %10.5f %10.4f\n", "linear blend", 100 * q.edge_length_error,
                q.dihedral_error, 100 * q.volume_error);
  }
  for (double mu : {1.0, 0.1, 0.01, 0.001}) {
    for (double nu : {0.0, 100.0, 1000.0, 10000.0}) {
      InterpolationOptions options;
      options.frames = frames;
      options.stiffness = {1.0, mu, nu};
      const auto start = std::chrono::steady_clock::now();
      const Interpolation result = interpolate(source.mesh, target.mesh, pins, options);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      int iterations = 0;
      for (const FrameReport& r : result.reports) iterations += r.solve.iterations;
      const ShellModel model(source.mesh, {&target.mesh}, options.stiffness);
      const FrameQuality q = worst(model, result.frames);
      std::printf("%-8g %-8g %-8g %10.4f %10.5f %10.4f %7.1f %8.3f\n", 1.0, mu, nu,
                  100 * q.edge_length_error, q.dihedral_error, 100 * q.volume_error,
                  double(iterations) / result.reports.size(), seconds / result.reports.size());
    }
  }
}
