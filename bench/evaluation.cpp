// Times the solver's evaluations on a keyframe pair: one energy (as a trial
// step or a first guess evaluates it), one linearization (residuals,
// Jacobians, gradient and the volume rows) and one product with J^T J from
// the Jacobians (as the conjugate gradients take it), of the target keyframe
// against the targets at t = 19/20 (residuals as small as in a frame's solve;
// the target, as the bent or twisted keyframe of bench/scale.sh's pairs,
// where the source's flat wedges would take std::atan2's fast path for a zero
// sine), on one thread and on two. Prints the median and the
// fastest of REPEATS runs of each, in milliseconds. Not a test.
//
//   bench_evaluation SOURCE TARGET [--pins FILE] [--repeats N] [--second-order]

#include "animation.h"
#include "bench_common.h"
#include "keyframes.h"
#include "linearization.h"
#include "shell.h"

#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

using namespace shellmorph;

namespace {

const char* kUsage =
    "usage: bench_evaluation SOURCE TARGET [--pins FILE] [--repeats N] [--second-order]\n";

struct Arguments {
  std::string source, target, pins;
  int repeats = 200;
  bool second_order = false;
};

bool parse(int argc, char** argv, Arguments& a) {
  std::vector<std::string> positionals;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--pins" && i + 1 < argc) {
      a.pins = argv[++i];
    } else if (arg == "--repeats" && i + 1 < argc) {
      char* end = nullptr;
      a.repeats = static_cast<int>(std::strtol(argv[++i], &end, 10));
      if (*end != '\0' || a.repeats < 1) return false;
    } else if (arg == "--second-order") {
      a.second_order = true;
    } else if (arg.rfind("--", 0) == 0) {
      return false;
    } else {
      positionals.push_back(arg);
    }
  }
  if (positionals.size() != 2) return false;
  a.source = positionals[0];
  a.target = positionals[1];
  return true;
}

//! Median and fastest of `repeats` timings of `work`, in milliseconds.
template <typename Work>
std::pair<double, double> time_ms(int repeats, const Work& work) {
  std::vector<double> ms(repeats);
  for (double& m : ms) {
    const auto start = std::chrono::steady_clock::now();
    work();
    m = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms.front()};
}

int run(const Arguments& a) {
  const BenchPair pair(a.source, a.target, a.pins);
  const MeshFile &source = pair.source, &target = pair.target;
  const std::vector<bool>& fixed = pair.fixed;
  const ShellModel& model = pair.model;
  const std::vector<Vec3>& x = target.mesh.positions;
  const ShellQuantities targets = model.targets({0.95});

  std::printf("# %s: %zu vertices, %zu triangles, median (fastest) of %d runs, ms%s\n",
              a.source.c_str(), x.size(), source.mesh.triangles.size(), a.repeats,
              a.second_order ? ", second-order terms on" : "");
  std::printf("%8s %18s %18s %18s\n", "threads", "energy", "linearization", "product");
  for (int threads : {1, 2}) {
    ShellLinearization linearization(model, fixed, threads);
    linearization.set_second_order(a.second_order);
    linearization.set_targets(targets);
    Eigen::VectorXd gradient;
    Eigen::MatrixXd volume_rows;
    double sink = 0;
    const auto energy = time_ms(a.repeats, [&] { sink += linearization.energy(x); });
    const auto linearize =
        time_ms(a.repeats, [&] { sink += linearization.linearize(x, gradient, volume_rows); });
    const Eigen::VectorXd p = Eigen::VectorXd::Ones(linearization.unknowns());
    Eigen::VectorXd product;
    const auto multiply = time_ms(a.repeats, [&] {
      linearization.multiply(p, product);
      sink += product.size() > 0 ? product[0] : 0.0;
    });
    std::printf("%8d %9.3f (%.3f) %9.3f (%.3f) %9.3f (%.3f)%s\n", threads, energy.first,
                energy.second, linearize.first, linearize.second, multiply.first, multiply.second,
                std::isfinite(sink) ? "" : " (not finite)");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return bench_main<Arguments>("bench_evaluation", kUsage, argc, argv, parse, run);
}
