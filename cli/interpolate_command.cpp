// shellmorph interpolate SOURCE TARGET -o OUT [options]

#include "animation.h"
#include "commands.h"
#include "errors.h"
#include "gltf_writer.h"
#include "keyframes.h"
#include "mesh_check.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

namespace shellmorph::cli {
namespace {

const char* const kHelp =
    "usage: shellmorph interpolate SOURCE TARGET -o OUT.{gltf,glb} [options]\n"
    "\n"
    "Solves the frames between SOURCE (t = 0) and TARGET (t = 1), two meshes with\n"
    "the same vertices and faces (OBJ, OFF, PLY, STL, glTF or GLB), and writes one\n"
    "glTF animation: the source as base mesh, one morph target per further frame,\n"
    "and an animation that shows frame k at time k/fps.\n"
    "\n"
    "options:\n"
    "  -o, --output OUT   the animation; .glb (binary) or .gltf (JSON, embedded data)\n"
    "  --pins FILE        vertices that follow the keyframes linearly: 0-based\n"
    "                     indices, a-b ranges, # comments; may be repeated\n"
    "  --frames N         frames including both keyframes, 2 to 257 (default 24)\n"
    "  --fps F            frames per second of the animation (default 24)\n"
    "%s"
    "  --max-iterations K solver iterations per frame (default 100)\n"
    "  --no-extrapolate   start each frame from the previous one, not from the\n"
    "                     motion of the previous two\n"
    "  -v, --verbose      one line per frame on stderr: iterations, energy, time\n"
    "  -h, --help         this text\n"
    "\n"
    "A frame that does not converge is reported on stderr as a warning. Nothing is\n"
    "written unless every frame was solved; an existing OUT is replaced only by a\n"
    "complete new file.\n"
    "exit codes: 0 success, 1 usage, 2 bad input, 3 solver failure, 4 cannot write\n";

//! Glitch-free limit of common viewers: 256 morph targets per mesh.
constexpr int kMaxFrames = kMaxMorphTargets + 1;

struct InterpolateSettings {
  std::string source, target, output;
  std::vector<std::string> pin_files;
  InterpolationOptions interpolation;
  double fps = 24;            //!< animation frames per second
  bool volume_given = false;  //!< the user chose nu (warn if it cannot apply)
  bool verbose = false;       //!< per-frame lines on stderr
};

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

InterpolateSettings parse(const std::vector<std::string>& args, bool& help) {
  InterpolateSettings s;
  OptionReader reader(args);
  std::vector<std::string> positionals;
  std::string text;
  while (!reader.done()) {
    if (!reader.at_option()) {
      positionals.push_back(reader.positional());
    } else if (reader.flag("--help", "-h")) {
      help = true;
      return s;
    } else if (reader.value("--output", text, "-o")) {
      s.output = text;
    } else if (reader.value("--pins", text)) {
      s.pin_files.push_back(text);
    } else if (reader.value("--frames", text)) {
      s.interpolation.frames = parse_integer("--frames", text, 2, kMaxFrames);
    } else if (reader.value("--fps", text)) {
      s.fps = parse_number("--fps", text, 1e-3, 1e4);
    } else if (reader.value("--max-iterations", text)) {
      s.interpolation.solver.max_iterations = parse_integer("--max-iterations", text, 1, 100000);
    } else if (reader.flag("--no-extrapolate")) {
      s.interpolation.extrapolate = false;
    } else if (reader.flag("--verbose", "-v")) {
      s.verbose = true;
    } else if (!read_stiffness(reader, s.interpolation.stiffness, s.volume_given)) {
      reader.reject("interpolate");
    }
  }
  if (positionals.size() != 2)
    throw UsageError("interpolate takes SOURCE and TARGET (got " +
                     std::to_string(positionals.size()) +
                     " files; see 'shellmorph interpolate --help')");
  s.source = positionals[0];
  s.target = positionals[1];
  if (s.output.empty()) throw UsageError("interpolate: missing -o OUT.glb or -o OUT.gltf");
  const std::string ext = lower_extension(s.output);
  if (ext != ".glb" && ext != ".gltf")
    throw UsageError(s.output + ": unsupported output format '" + ext +
                     "' (expected .glb or .gltf)");
  return s;
}

//! Refuses, before any work, outputs that would overwrite an input or that
//! cannot be created.
void check_output(const InterpolateSettings& s) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const std::string& input : {s.source, s.target})
    if (fs::equivalent(s.output, input, ec))
      throw UsageError(s.output + ": output is the input file " + input +
                       " (expected a new file name)");
  const fs::path dir = fs::path(s.output).parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec))
    throw OutputError(s.output + ": cannot write (directory " + dir.string() + " does not exist)");
}

void report_frame(const FrameReport& report, int frames, bool verbose, bool progress) {
  if (!report.solve.converged) {
    if (progress) std::fprintf(stderr, "\n");
    std::fprintf(stderr,
                 "warning: frame %d (t = %.4g) did not converge: %s after %d iterations "
                 "(energy %.6g)\n",
                 report.frame, report.t, report.solve.reason.c_str(), report.solve.iterations,
                 report.solve.final_energy);
  }
  if (verbose) {
    std::fprintf(
        stderr, "frame %d/%d t=%.4f iterations=%d factorizations=%d energy=%.6g -> %.6g %.3fs\n",
        report.frame, frames - 1, report.t, report.solve.iterations, report.solve.factorizations,
        report.solve.initial_energy, report.solve.final_energy, report.seconds);
  } else if (progress) {
    std::fprintf(stderr, "\rframe %d of %d", report.frame + 1, frames);
  }
}

}  // namespace

int run_interpolate(const std::vector<std::string>& args) {
  bool help = false;
  const InterpolateSettings s = parse(args, help);
  if (help) {
    std::printf(kHelp, kStiffnessHelp);
    return 0;
  }
  check_output(s);
  const MeshFile source = load_keyframe(s.source);
  const MeshFile target = load_keyframe(s.target, &source);
  const std::vector<int> pins = load_pins(s.pin_files, source);
  const bool volume_requested = s.volume_given && s.interpolation.stiffness.volume > 0;
  for (const std::string& note : keyframe_notes(source, target, volume_requested))
    std::fprintf(stderr, "%s\n", note.c_str());

  const bool progress = isatty(STDERR_FILENO) && !s.verbose;
  const int frames = s.interpolation.frames;
  const Interpolation animation =
      interpolate(source.mesh, target.mesh, pins, s.interpolation,
                  [&](const FrameReport& r) { report_frame(r, frames, s.verbose, progress); });
  if (progress) std::fprintf(stderr, "\r\033[K");
  const std::vector<int> crossing = self_intersecting_frames(source.mesh, animation.frames);
  if (!crossing.empty())
    std::fprintf(stderr, "warning: %s %s %s (the surface passes through itself)\n",
                 crossing.size() == 1 ? "frame" : "frames", format_frame_list(crossing).c_str(),
                 crossing.size() == 1 ? "self-intersects" : "self-intersect");

  GltfAnimationOptions output;
  output.fps = s.fps;
  write_gltf_animation(s.output, source, animation.frames, output);
  return 0;
}

}  // namespace shellmorph::cli
