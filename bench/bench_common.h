// What the benchmark programs share: a keyframe pair loaded with its pins,
// and a main() that parses the arguments and runs.
#pragma once

#include "animation.h"
#include "keyframes.h"
#include "shell.h"

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

//! A keyframe pair, its pins, the vertices they fix and its shell model at
//! the default stiffnesses (made in place: the model is made from the
//! meshes).
struct BenchPair {
  //! \param pins a pins file, or "" for none
  BenchPair(const std::string& source_path, const std::string& target_path,
            const std::string& pins_path)
      : source(shellmorph::load_keyframe(source_path)),
        target(shellmorph::load_keyframe(target_path, &source)),
        pins(pins_path.empty() ? std::vector<int>{} : shellmorph::load_pins({pins_path}, source)),
        fixed(fixed_vertices(source, pins)),
        model(source.mesh, {&target.mesh}, options.stiffness) {}
  BenchPair(const BenchPair&) = delete;
  BenchPair& operator=(const BenchPair&) = delete;

  const shellmorph::MeshFile source, target;
  const std::vector<int> pins;
  const std::vector<bool> fixed;
  const shellmorph::InterpolationOptions options;
  const shellmorph::ShellModel model;

 private:
  static std::vector<bool> fixed_vertices(const shellmorph::MeshFile& mesh,
                                          const std::vector<int>& pins) {
    std::vector<bool> fixed(mesh.mesh.positions.size(), false);
    for (int p : pins) fixed[p] = true;
    return fixed;
  }
};

//! The main() of a benchmark that parses its arguments into A and runs:
//! the usage on standard error and exit 1 for arguments it does not take,
//! the error and exit 2 for one that stops it (a file it cannot read).
template <typename A, typename Parse, typename Run>
int bench_main(const char* name, const char* usage, int argc, char** argv, const Parse& parse,
               const Run& run) {
  A a;
  try {
    if (!parse(argc, argv, a)) {
      std::fputs(usage, stderr);
      return 1;
    }
    return run(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 2;
  }
}
