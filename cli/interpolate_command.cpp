// shellmorph interpolate SOURCE TARGET -o OUT [options]

#include "animation.h"
#include "commands.h"
#include "errors.h"
#include "fold_warning.h"
#include "frame_export.h"
#include "frame_log.h"
#include "gltf_writer.h"
#include "keyframes.h"
#include "mesh_check.h"
#include "mesh_io.h"
#include "parallel.h"
#include "progress.h"
#include "stdin_input.h"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace shellmorph::cli {
namespace {

const char* const kHelp =
    "usage: shellmorph interpolate SOURCE TARGET [KEYFRAME...] -o OUT.{gltf,glb}\n"
    "                              [options]\n"
    "\n"
    "Solves the frames between SOURCE (t = 0) and TARGET (t = 1), two meshes with\n"
    "the same vertices and faces (OBJ, OFF, PLY, STL, glTF or GLB), and writes one\n"
    "glTF animation: the source as base mesh, one morph target per further frame,\n"
    "and an animation that shows frame k at time k/fps. SOURCE or TARGET may be\n"
    "'-', standard input, in the format of --input-format.\n"
    "\n"
    "options:\n"
    "  -o, --output OUT   the animation; .glb (binary) or .gltf (JSON, embedded\n"
    "                     data); '-' writes GLB to standard output\n"
    "  --input-format F   the format of an input given as '-': obj, off, ply, stl,\n"
    "                     glb\n"
    "  --pins FILE        vertices that follow the keyframes linearly: 0-based\n"
    "                     indices, a-b ranges, # comments; may be repeated\n"
    "  --times T0,T1,...  keyframe times in seconds (one per keyframe); frames at\n"
    "                     k/fps in between, instead of --frames per segment\n"
    "  --rest FILE        the mesh whose edges and areas weight the energy, for\n"
    "                     every segment (default: each segment's first keyframe)\n"
    "  --rigid-pins FILE  a group of vertices (pin list format) that moves as one\n"
    "                     rigid body: the best-fit rotation between its keyframe\n"
    "                     positions, slerped; may be repeated, one group each\n"
    "  --frames N         frames including both keyframes, 2 to 257 in one file\n"
    "                     (default 24); more need --split-every or --frames-dir only\n"
    "  --split-every T    write OUT as OUT_part001.EXT, OUT_part002.EXT, ... of at\n"
    "                     most T morph targets each (1 to 256); part p starts at\n"
    "                     frame p*T\n"
    "  --frames-dir DIR   also (or, without -o, only) write every frame as its own\n"
    "                     mesh, DIR/frame_0000.obj ..., in the source file's vertex\n"
    "                     order\n"
    "  --frames-format F  obj (default: v, vt, vn, f) or ply (positions and faces)\n"
    "  --mesh NAME        glTF keyframes with several meshes: the mesh to use, by\n"
    "                     name or index (both keyframes)\n"
    "  --primitive N      glTF: the primitive of that mesh, if it has several\n"
    "  --fps F            frames per second of the animation (default 24)\n"
    "%s"
    "  --max-iterations K solver iterations per solve (default 30); a frame that\n"
    "                     needs more is solved in substeps from the previous one\n"
    "  --continuations C  times a solve still lowering the energy at K iterations\n"
    "                     goes on for K more before the frame is split (default 10)\n"
    "  --ease CURVE       timing: linear (default), in, out, in-out, or a CSS cubic\n"
    "                     Bezier x1,y1,x2,y2; maps frame k/(N-1) to the time t\n"
    "  --solver S         shellmorph (default); ceres-cgnr or ceres-cholesky solve\n"
    "                     each frame with stock Ceres instead, for comparison\n"
    "                     (slower)\n"
    "  --threads N        threads evaluating the energy and checking the frames for\n"
    "                     self-intersections (and two of them the factorization\n"
    "                     and the triangular solves); 0 = one per CPU this process\n"
    "                     may run on (default: taskset and cpusets count); the\n"
    "                     output is the same for every N\n"
    "  --no-extrapolate   start each frame from the previous one, not from the\n"
    "                     previous ones extrapolated (line, parabola, cubic, also\n"
    "                     through the end keyframe; the lowest energy wins), nor the\n"
    "                     first from the keyframes' as-rigid-as-possible blend\n"
    "  --log FILE         one JSON line per frame and one with totals ('-': stdout);\n"
    "                     see LOG FORMAT in shellmorph(1)\n"
    "  -q, --quiet        print nothing but errors (no progress, notes or warnings)\n"
    "  -v, --verbose      one line per frame on stderr: iterations, energy, time\n"
    "  -h, --help         this text\n"
    "\n"
    "A frame that does not converge is reported on stderr as a warning. Nothing is\n"
    "written unless every frame was solved; an existing OUT is replaced only by a\n"
    "complete new file.\n"
    "exit codes: 0 success, 1 usage, 2 bad input, 3 solver failure, 4 cannot write\n";

//! Glitch-free limit of common viewers: 256 morph targets per mesh.
constexpr int kMaxFrames = kMaxMorphTargets + 1;
//! Frames with --split-every or --frames-dir alone.
constexpr int kMaxSplitFrames = 100000;

struct InterpolateSettings {
  std::string source, target, output;
  std::vector<std::string> pin_files;
  std::vector<std::string> rigid_pin_files;  //!< one rigid group each
  std::vector<std::string> later_keyframes;  //!< keyframes after TARGET, in order
  std::string rest;                          //!< --rest: the mesh weighting the energy
  InterpolationOptions interpolation;
  double fps = 24;            //!< animation frames per second
  bool volume_given = false;  //!< the user chose nu (warn if it cannot apply)
  bool verbose = false;       //!< per-frame lines on stderr
  bool quiet = false;         //!< --quiet: errors only on stderr
  std::string log;            //!< --log: JSON lines file, "-" for stdout, or empty
  std::string input_format;   //!< --input-format: the format of an input "-"
  MeshSelection selection;    //!< --mesh, --primitive: which glTF mesh to read
  int split_every = 0;        //!< --split-every: targets per file; 0: one file
  std::string frames_dir;     //!< --frames-dir: one mesh file per frame, or empty
  FrameFormat frames_format = FrameFormat::kObj;  //!< --frames-format
};

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

//! --frames: at most kMaxFrames when all goes into one file (a morph target
//! per frame after the first), else kMaxSplitFrames.
int parse_frames(const std::string& text, const InterpolateSettings& s) {
  const bool one_file = !s.output.empty() && s.split_every == 0;
  try {
    return parse_integer("--frames", text, 2, one_file ? kMaxFrames : kMaxSplitFrames);
  } catch (const UsageError& error) {
    long long frames = 0;
    const auto [end, code] = std::from_chars(text.data(), text.data() + text.size(), frames);
    if (!one_file || code != std::errc() || end != text.data() + text.size() ||
        frames <= kMaxFrames)
      throw;
    throw UsageError(std::string(error.what()) + ": " + std::to_string(frames - 1) +
                     " morph targets are more than the " + std::to_string(kMaxMorphTargets) +
                     " that viewers play in one mesh; --split-every T writes several files of "
                     "at most T targets, --frames-dir DIR one mesh per frame");
  }
}

//! Standard input and output can each carry one thing.
void check_streams(const InterpolateSettings& s) {
  if (s.source == "-" && s.target == "-")
    throw UsageError("interpolate: SOURCE and TARGET cannot both be '-' (standard input)");
  const bool reads_stdin = s.source == "-" || s.target == "-";
  if (reads_stdin && s.input_format.empty())
    throw UsageError("interpolate: an input '-' needs --input-format obj|off|ply|stl|glb");
  if (!reads_stdin && !s.input_format.empty())
    throw UsageError("--input-format: applies only to an input given as '-'");
  if (s.output == "-" && s.log == "-")
    throw UsageError("--log -: standard output already carries the GLB of -o -");
  if (s.output == "-" && s.split_every > 0)
    throw UsageError("--split-every: cannot split -o - (standard output is one file)");
  if (s.quiet && s.verbose) throw UsageError("--quiet and --verbose contradict each other");
}

InterpolateSettings parse(const std::vector<std::string>& args, bool& help) {
  InterpolateSettings s;
  OptionReader reader(args);
  std::vector<std::string> positionals;
  std::string text, frames_text;
  bool frames_given = false;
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
    } else if (reader.value("--times", text)) {
      s.interpolation.keyframe_times = parse_number_list("--times", text, 0, 1e6);
    } else if (reader.value("--rest", text)) {
      s.rest = text;
    } else if (reader.value("--rigid-pins", text)) {
      s.rigid_pin_files.push_back(text);
    } else if (reader.value("--frames", text)) {
      frames_text = text;  // its range depends on --split-every and -o
      frames_given = true;
    } else if (reader.value("--fps", text)) {
      s.fps = parse_number("--fps", text, 1e-3, 1e4);
    } else if (reader.value("--ease", text)) {
      s.interpolation.timing = Easing::parse(text);
    } else if (reader.value("--continuations", text)) {
      s.interpolation.continuations = parse_integer("--continuations", text, 0, 1000);
    } else if (reader.flag("--no-extrapolate")) {
      s.interpolation.extrapolate = false;
    } else if (reader.flag("--verbose", "-v")) {
      s.verbose = true;
    } else if (reader.flag("--quiet", "-q")) {
      s.quiet = true;
    } else if (reader.value("--log", text)) {
      s.log = text;
    } else if (reader.value("--input-format", text)) {
      if (!is_stdin_format(text))
        throw UsageError("--input-format: unknown format '" + text +
                         "' (expected obj, off, ply, stl or glb)");
      s.input_format = text;
    } else if (reader.value("--split-every", text)) {
      s.split_every = parse_integer("--split-every", text, 1, kMaxMorphTargets);
    } else if (reader.value("--frames-dir", text)) {
      s.frames_dir = text;
    } else if (reader.value("--frames-format", text)) {
      s.frames_format = parse_frame_format(text);
    } else if (reader.value("--mesh", text)) {
      s.selection.mesh = text;
    } else if (reader.value("--primitive", text)) {
      s.selection.primitive = parse_integer("--primitive", text, 0, 1 << 30);
    } else if (!read_solver_option(reader, s.interpolation.solver) &&
               !read_stiffness(reader, s.interpolation.stiffness, s.volume_given)) {
      reader.reject("interpolate");
    }
  }
  if (positionals.size() < 2)
    throw UsageError("interpolate takes SOURCE and TARGET, or more keyframes (got " +
                     std::to_string(positionals.size()) +
                     " files; see 'shellmorph interpolate --help')");
  s.source = positionals[0];
  s.target = positionals[1];
  s.later_keyframes.assign(positionals.begin() + 2, positionals.end());
  check_streams(s);
  if (s.output.empty() && s.frames_dir.empty())
    throw UsageError("interpolate: missing -o OUT.glb or -o OUT.gltf (or --frames-dir DIR)");
  const std::string ext = lower_extension(s.output);
  if (!s.output.empty() && s.output != "-" && ext != ".glb" && ext != ".gltf")
    throw UsageError(s.output + ": unsupported output format '" + ext +
                     "' (expected .glb or .gltf)");
  if (frames_given) s.interpolation.frames = parse_frames(frames_text, s);
  return s;
}

//! Refuses, before any work, outputs that would overwrite an input or that
//! cannot be created.
void check_output(const InterpolateSettings& s) {
  std::vector<std::string> inputs = {s.source, s.target};
  inputs.insert(inputs.end(), s.later_keyframes.begin(), s.later_keyframes.end());
  check_output_path(s.output, inputs);
}

//! One note naming the frames whose step from the previous frame had to be
//! split to converge: what was done, and how to avoid it.
void report_substeps(const std::vector<FrameReport>& reports) {
  std::vector<int> split, restarted;
  int most = 0, restarts = 0;
  for (const FrameReport& r : reports) {
    if (r.solves <= 1) continue;
    split.push_back(r.frame);
    most = std::max(most, r.solves);
    if (r.damped_restarts > 0) restarted.push_back(r.frame);
    restarts += r.damped_restarts;
  }
  if (split.empty()) return;
  const std::string restarted_in = restarts == 0
                                       ? ""
                                       : "; " + std::to_string(restarts) + " damped " +
                                             (restarts == 1 ? "restart" : "restarts") + " in " +
                                             (restarted.size() == 1 ? "frame " : "frames ") +
                                             format_frame_list(restarted);
  std::fprintf(stderr,
               "note: %s %s %s solved in substeps from the previous frame (up to %d solves%s): "
               "the step was too large to solve at once; more --frames avoid this\n",
               split.size() == 1 ? "frame" : "frames", format_frame_list(split).c_str(),
               split.size() == 1 ? "was" : "were", most, restarted_in.c_str());
}

//! Loads a keyframe; "-" is standard input, spooled to a temporary file.
MeshFile load_input(const std::string& path, const MeshFile* reference,
                    const InterpolateSettings& s) {
  if (path != "-") return load_keyframe(path, reference, s.selection);
  const TemporaryFile spooled(s.input_format);
  spool_stdin(spooled);
  try {
    MeshFile file = load_keyframe(spooled.path(), reference, s.selection);
    file.path = "-";
    return file;
  } catch (const TopologyError& e) {
    throw TopologyError(name_as_stdin(e.what(), spooled.path()));
  } catch (const InputError& e) {
    throw InputError(name_as_stdin(e.what(), spooled.path()));
  }
}

void report_frame(const FrameReport& report, int frames, bool verbose, bool quiet,
                  ProgressBar* progress) {
  if (!report.solve.converged && !quiet) {
    if (progress) progress->interrupt();
    std::fprintf(stderr,
                 "warning: frame %d (t = %.4g) did not converge: %s after %d iterations in %d "
                 "substeps (energy %.6g)\n",
                 report.frame, report.t, report.solve.reason.c_str(), report.solve.iterations,
                 report.solves, report.solve.final_energy);
  }
  if (verbose) {
    std::fprintf(
        stderr,
        "frame %d/%d t=%.4f solves=%d continuations=%d iterations=%d factorizations=%d (%.3fs) "
        "cg=%d (%.3fs) subspace=%d quasi-newton=%d evaluation %.3fs energy=%.6g -> %.6g "
        "%.3fs\n",
        report.frame, frames - 1, report.t, report.solves, report.continuations,
        report.solve.iterations, report.solve.factorizations, report.solve.factorization_seconds,
        report.solve.preconditioned_iterations, report.solve.solve_seconds,
        report.solve.subspace_steps, report.solve.quasi_newton_steps,
        report.solve.evaluation_seconds, report.solve.initial_energy, report.solve.final_energy,
        report.seconds);
  }
}

}  // namespace

int run_interpolate(const std::vector<std::string>& args) {
  bool help = false;
  const InterpolateSettings s = parse(args, help);
  if (help) {
    std::printf(kHelp, stiffness_help(21).c_str());
    return 0;
  }
  check_output(s);
  const MeshFile source = load_input(s.source, nullptr, s);
  const MeshFile target = load_input(s.target, &source, s);
  if (const std::string unkept = unkept_warning(source); !unkept.empty() && !s.quiet)
    std::fprintf(stderr, "%s\n", unkept.c_str());
  const std::vector<int> pins = load_pins(s.pin_files, source);
  InterpolationOptions interpolation = s.interpolation;
  for (const std::string& file : s.rigid_pin_files) {
    interpolation.rigid_pin_groups.push_back(load_pins({file}, source));
    interpolation.rigid_pin_group_names.push_back(file);
  }
  const bool volume_requested = s.volume_given && s.interpolation.stiffness.volume > 0;
  for (const std::string& note : keyframe_notes(source, target, volume_requested,
                                                threads_for(s.interpolation.solver.threads)))
    if (!s.quiet) std::fprintf(stderr, "%s\n", note.c_str());
  std::unique_ptr<FrameLog> log;
  if (!s.log.empty()) log = std::make_unique<FrameLog>(s.log);
  const auto start = std::chrono::steady_clock::now();

  // Keyframes after the first two, and the rest mesh, match the source.
  std::vector<MeshFile> later;
  for (const std::string& path : s.later_keyframes) later.push_back(load_input(path, &source, s));
  std::vector<const TriangleMesh*> keyframes = {&source.mesh, &target.mesh};
  for (const MeshFile& k : later) keyframes.push_back(&k.mesh);
  std::unique_ptr<MeshFile> rest;
  if (!s.rest.empty()) {
    rest = std::make_unique<MeshFile>(load_input(s.rest, &source, s));
    interpolation.rest = &rest->mesh;
  }
  interpolation.fps = s.fps;

  const int frames = scheduled_frame_count(static_cast<int>(keyframes.size()), interpolation);
  if (frames > kMaxFrames && !s.output.empty() && s.split_every == 0)
    throw UsageError(std::to_string(frames) + " frames need " + std::to_string(frames - 1) +
                     " morph targets, more than the " + std::to_string(kMaxMorphTargets) +
                     " that viewers play in one mesh (--split-every T writes several files of "
                     "at most T targets, --frames-dir DIR one mesh per frame)");
  std::unique_ptr<ProgressBar> progress;
  if (isatty(STDERR_FILENO) && !s.verbose && !s.quiet)
    progress = std::make_unique<ProgressBar>(frames - static_cast<int>(keyframes.size()));
  int iterations = 0, solved = 0;         // for the progress bar: keyframes are not solved
  std::unique_ptr<SegmentModel> segment;  // the log's energy model, per segment
  int segment_number = -1;
  FoldWarning folds(keyframes, interpolation.stiffness);
  auto write_log_line = [&](FrameLog& to, const FrameReport& r, const std::vector<Vec3>& positions,
                            int folded) {
    if (!segment || segment_number != r.segment) {
      segment_number = r.segment;
      segment = std::make_unique<SegmentModel>(*keyframes[r.segment], *keyframes[r.segment + 1],
                                               interpolation);
    }
    to.write_frame(r, *segment, positions, folded);
  };
  const Interpolation animation =
      interpolate_sequence(keyframes, pins, interpolation,
                           [&](const FrameReport& r, const std::vector<Vec3>& positions) {
                             iterations += r.solve.iterations;
                             const int folded = folds.add(r, positions);
                             report_frame(r, frames, s.verbose, s.quiet, progress.get());
                             if (progress) progress->update(++solved, iterations);
                             // Streamed as frames are done: a farm tails the log.
                             if (log) write_log_line(*log, r, positions, folded);
                           });
  if (progress) progress->finish();
  if (!s.quiet) report_substeps(animation.reports);
  const std::vector<int> crossing = self_intersecting_frames(
      source.mesh, animation.frames, threads_for(s.interpolation.solver.threads));
  if (!crossing.empty() && !s.quiet)
    std::fprintf(stderr, "%s\n", crossing_warning("frame", crossing).c_str());
  if (const std::string dents = folds.message(); !dents.empty() && !s.quiet)
    std::fprintf(stderr, "%s\n", dents.c_str());

  GltfAnimationOptions output;
  output.fps = s.fps;
  if (s.output == "-") {
    const TemporaryFile glb("glb");
    write_gltf_animation(glb.path(), source, animation.frames, output);
    copy_to_stdout(glb.path());
  } else if (!s.output.empty() && s.split_every > 0) {
    write_gltf_animation_parts(s.output, source, animation.frames, output, s.split_every);
  } else if (!s.output.empty()) {
    write_gltf_animation(s.output, source, animation.frames, output);
  }
  if (!s.frames_dir.empty())
    write_frame_meshes(s.frames_dir, source, animation.frames, s.frames_format);
  if (log)
    log->write_summary(
        frames, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return 0;
}

}  // namespace shellmorph::cli
