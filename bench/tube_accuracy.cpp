// Accuracy of the interpolation on the bent-tube samples, where the exact
// in-between is known: the tube bent by t * phi. Prints, for a grid of
// stiffnesses, the RMS vertex distance of the middle frame to the exact
// in-between (in % of the tube's length), next to the linear blend's.
//
//   bench_tube_accuracy SAMPLES_DIR [frames]

#include "animation.h"
#include "keyframes.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

using namespace shellmorph;

namespace {

double rms_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double sum = 0;
  for (size_t v = 0; v < a.size(); ++v) sum += (a[v] - b[v]).squaredNorm();
  return std::sqrt(sum / a.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_tube_accuracy SAMPLES_DIR [frames]\n");
    return 1;
  }
  const std::string dir = argv[1];
  const int frames = argc > 2 ? std::stoi(argv[2]) : 9;
  const double tube_length = 4.0;
  const MeshFile straight = load_keyframe(dir + "/tube.obj");
  const std::vector<int> pins = load_pins({dir + "/tube_pins.txt"}, straight);
  std::printf("%-6s %-8s %-8s %-8s %-7s %10s %10s %8s %8s\n", "bend", "lambda", "mu", "nu",
              "frames", "error_%", "linear_%", "iters", "s/frame");
  for (const auto& [angle, half] : {std::pair{"90", "45"}, std::pair{"180", "90"}}) {
    const MeshFile bent = load_keyframe(dir + "/tube_bent" + angle + ".obj", &straight);
    const MeshFile exact = load_keyframe(dir + "/tube_bent" + half + ".obj", &straight);
    for (double mu : {1.0, 0.1, 0.01, 0.001, 0.0001}) {
      for (double nu : {0.0, 100.0, 1000.0}) {
        InterpolationOptions options;
        options.frames = frames;
        options.stiffness = {1.0, mu, nu};
        const auto start = std::chrono::steady_clock::now();
        const Interpolation result = interpolate(straight.mesh, bent.mesh, pins, options);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        int iterations = 0;
        for (const FrameReport& r : result.reports) iterations += r.solve.iterations;
        std::vector<Vec3> linear(straight.mesh.positions.size());
        for (size_t v = 0; v < linear.size(); ++v)
          linear[v] = 0.5 * (straight.mesh.positions[v] + bent.mesh.positions[v]);
        const auto& middle = result.frames[frames / 2];
        std::printf("%-6s %-8g %-8g %-8g %-7d %10.4f %10.4f %8.1f %8.4f\n", angle, 1.0, mu, nu,
                    frames, 100 * rms_distance(middle, exact.mesh.positions) / tube_length,
                    100 * rms_distance(linear, exact.mesh.positions) / tube_length,
                    double(iterations) / result.reports.size(), seconds / result.reports.size());
      }
    }
  }
}
