// shellmorph deform REST --example EX [--example EX2 ...] --handles FILE -o OUT

#include "commands.h"
#include "deformation.h"
#include "errors.h"
#include "fold_warning.h"
#include "frame_export.h"
#include "gltf_writer.h"
#include "keyframes.h"
#include "mesh_check.h"
#include "parallel.h"

#include <algorithm>
#include <cstdio>

namespace shellmorph::cli {
namespace {

const char* const kHelp =
    "usage: shellmorph deform REST --example EX [--example EX2 ...] --handles FILE\n"
    "                         -o OUT [options]\n"
    "\n"
    "Example-driven deformation: drags the handle vertices of REST to new positions\n"
    "and lets the rest of the surface follow 'like the examples', poses of REST\n"
    "with the same vertices and faces. The example weights alpha are solved with\n"
    "the positions (the shape's edge lengths, dihedral angles and volume are\n"
    "matched to REST + sum alpha_i (EX_i - REST)), unless --alpha fixes them.\n"
    "Writes the deformed mesh and prints a JSON report on stdout:\n"
    "  {\"alpha\":[...],\"energy\":{\"stretch\":...,\"bend\":...,\"volume\":...,\n"
    "   \"total\":...},\"iterations\":...,\"converged\":...}\n"
    "\n"
    "options:\n"
    "  --example FILE     an example pose of REST (OBJ, OFF, PLY, STL, glTF or GLB);\n"
    "                     at least one; may be repeated\n"
    "  --handles FILE     one handle a line, 'INDEX X Y Z': the 0-based vertex\n"
    "                     INDEX (as in REST's file) is held at (X, Y, Z); # comments\n"
    "  --pins FILE        vertices held at their REST positions (pin list: indices,\n"
    "                     a-b ranges, # comments); may be repeated\n"
    "  -o, --output OUT   the deformed mesh: .obj, .ply, .off, .gltf or .glb; with\n"
    "                     --steps, an animation: .gltf or .glb\n"
    "  --alpha A1,A2,...  fix the example weights (one per example) instead of\n"
    "                     solving for them\n"
    "  --steps K          move the handles from REST to their positions in K warm-\n"
    "                     started steps and write every step as a morph-target\n"
    "                     animation, as a user dragging would see it (default 1)\n"
    "  --fps F            with --steps: frames per second (default 24)\n"
    "%s"
    "  --max-iterations K solver iterations per solve (default 200); a step that\n"
    "                     needs more is solved in substeps\n"
    "  --solver S         shellmorph (default); ceres-cgnr or ceres-cholesky solve\n"
    "                     with stock Ceres instead, for comparison (slower)\n"
    "  --threads N        threads evaluating the energy and checking the steps for\n"
    "                     self-intersections (and two of them the factorization\n"
    "                     and the triangular solves); 0 = one per CPU this process\n"
    "                     may run on (default); the output is the same for every N\n"
    "  -q, --quiet        print no notes or warnings (the report still goes to\n"
    "                     stdout)\n"
    "  -h, --help         this text\n"
    "\n"
    "Nothing is written unless the solve succeeded; an existing OUT is replaced only\n"
    "by a complete new file.\n"
    "exit codes: 0 success, 1 usage, 2 bad input, 3 solver failure, 4 cannot write\n";

struct DeformSettings {
  std::string rest, handles, output;
  std::vector<std::string> examples, pin_files;
  DeformOptions deformation;
  double fps = 24;
  bool quiet = false;
};

DeformSettings parse(const std::vector<std::string>& args, bool& help) {
  DeformSettings s;
  OptionReader reader(args);
  std::vector<std::string> positionals;
  std::string text;
  bool volume_given = false;
  while (!reader.done()) {
    if (!reader.at_option()) {
      positionals.push_back(reader.positional());
    } else if (reader.flag("--help", "-h")) {
      help = true;
      return s;
    } else if (reader.value("--output", text, "-o")) {
      s.output = text;
    } else if (reader.value("--example", text)) {
      s.examples.push_back(text);
    } else if (reader.value("--handles", text)) {
      if (!s.handles.empty()) throw UsageError("--handles: given twice (expected one file)");
      s.handles = text;
    } else if (reader.value("--pins", text)) {
      s.pin_files.push_back(text);
    } else if (reader.value("--alpha", text)) {
      s.deformation.alpha = parse_number_list("--alpha", text, -1e3, 1e3);
    } else if (reader.value("--steps", text)) {
      s.deformation.steps = parse_integer("--steps", text, 1, kMaxMorphTargets);
    } else if (reader.value("--fps", text)) {
      s.fps = parse_number("--fps", text, 1e-3, 1e4);
    } else if (reader.flag("--quiet", "-q")) {
      s.quiet = true;
    } else if (!read_solver_option(reader, s.deformation.solver) &&
               !read_stiffness(reader, s.deformation.stiffness, volume_given)) {
      reader.reject("deform");
    }
  }
  if (positionals.size() != 1)
    throw UsageError("deform takes one REST mesh (got " + std::to_string(positionals.size()) +
                     " files; examples go after --example; see 'shellmorph deform --help')");
  s.rest = positionals[0];
  if (s.examples.empty())
    throw UsageError("deform: missing --example FILE (expected at least one example pose)");
  if (s.handles.empty())
    throw UsageError("deform: missing --handles FILE (expected the vertices to drag)");
  if (s.output.empty()) throw UsageError("deform: missing -o OUT");
  if (s.output == "-")
    throw UsageError("-o -: deform writes its report to standard output (expected a file)");
  const std::string format = mesh_format_of(s.output);
  if (s.deformation.steps > 1 && format != "gltf" && format != "glb")
    throw UsageError("--steps " + std::to_string(s.deformation.steps) + " writes an animation: " +
                     s.output + " must be .gltf or .glb (or leave out --steps)");
  if (!s.deformation.alpha.empty() && s.deformation.alpha.size() != s.examples.size())
    throw UsageError("--alpha: " + std::to_string(s.deformation.alpha.size()) + " weights for " +
                     std::to_string(s.examples.size()) +
                     " --example files (expected one per example)");
  return s;
}

std::string number_list(const std::vector<double>& values) {
  std::string text = "[";
  for (size_t i = 0; i < values.size(); ++i) text += (i ? "," : "") + format_number(values[i]);
  return text + "]";
}

// "warning: the deformed surface self-intersects ...", or with --steps the
// steps that do; frames[0], the rest shape, is not checked.
void report_crossings(const TriangleMesh& rest, const std::vector<std::vector<Vec3>>& frames,
                      int threads) {
  const std::vector<std::vector<Vec3>> steps(frames.begin() + 1, frames.end());
  std::vector<int> crossing = self_intersecting_frames(rest, steps, threads);
  if (crossing.empty()) return;
  if (steps.size() == 1) {
    std::fprintf(stderr,
                 "warning: the deformed surface self-intersects (it passes through itself)\n");
    return;
  }
  for (int& step : crossing) ++step;
  std::fprintf(stderr, "%s\n", crossing_warning("step", crossing).c_str());
}

}  // namespace

int run_deform(const std::vector<std::string>& args) {
  bool help = false;
  const DeformSettings s = parse(args, help);
  if (help) {
    std::printf(kHelp, stiffness_help(21).c_str());
    return 0;
  }
  std::vector<std::string> inputs = {s.rest, s.handles};
  inputs.insert(inputs.end(), s.examples.begin(), s.examples.end());
  inputs.insert(inputs.end(), s.pin_files.begin(), s.pin_files.end());
  check_output_path(s.output, inputs);

  const MeshFile rest = load_keyframe(s.rest);
  std::vector<MeshFile> examples;
  examples.reserve(s.examples.size());
  for (const std::string& path : s.examples) examples.push_back(load_keyframe(path, &rest));
  const std::vector<Handle> handles = load_handles(s.handles, rest);
  const std::vector<int> pins = load_pins(s.pin_files, rest);
  for (const Handle& h : handles)
    if (std::binary_search(pins.begin(), pins.end(), h.vertex))
      throw UsageError(s.handles + ": vertex " + std::to_string(h.vertex) +
                       " (welded) is also pinned by --pins (expected a handle or a pin)");
  if (!s.quiet) {
    const bool volume_requested = s.deformation.stiffness.volume > 0;
    for (const MeshFile& example : examples)
      for (const std::string& note : keyframe_notes(rest, example, volume_requested,
                                                    threads_for(s.deformation.solver.threads)))
        std::fprintf(stderr, "%s\n", note.c_str());
  }

  std::vector<const TriangleMesh*> meshes;
  for (const MeshFile& example : examples) meshes.push_back(&example.mesh);
  const Deformation d = deform(rest.mesh, meshes, handles, pins, s.deformation);
  if (!s.quiet) {
    int split = 0;
    for (const DeformStep& step : d.steps) split += step.solves > 1;
    if (split > 0)
      std::fprintf(stderr,
                   "note: %d of %d steps solved in substeps: the handles moved too far to "
                   "solve at once; more --steps avoid this\n",
                   split, static_cast<int>(d.steps.size()));
    if (!d.converged)
      std::fprintf(stderr,
                   "warning: the solve did not converge (%s); more --max-iterations or "
                   "--steps may help\n",
                   d.steps.back().solve.reason.c_str());
    report_crossings(rest.mesh, d.frames, threads_for(s.deformation.solver.threads));
    const std::string dents =
        deformation_dent_warning(rest.mesh, meshes, d.frames, s.deformation.stiffness);
    if (!dents.empty()) std::fprintf(stderr, "%s\n", dents.c_str());
  }

  if (s.deformation.steps > 1) {
    GltfAnimationOptions output;
    output.fps = s.fps;
    write_gltf_animation(s.output, rest, d.frames, output);
  } else {
    write_mesh_file(s.output, rest, d.frames.back(), "deform of " + rest.path);
  }
  std::printf(
      "{\"alpha\":%s,\"energy\":{\"stretch\":%s,\"bend\":%s,\"volume\":%s,\"total\":%s},"
      "\"iterations\":%d,\"converged\":%s}\n",
      number_list(d.alpha).c_str(), format_number(d.energy.stretch).c_str(),
      format_number(d.energy.bend).c_str(), format_number(d.energy.volume).c_str(),
      format_number(d.energy.total()).c_str(), d.iterations, d.converged ? "true" : "false");
  return 0;
}

}  // namespace shellmorph::cli
