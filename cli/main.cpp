// shellmorph: physically plausible in-betweens of two keyframe meshes,
// written as a glTF 2.0 morph-target animation.

#include "commands.h"
#include "errors.h"
#include "signal_cleanup.h"

#include <clocale>
#include <cstdio>
#include <exception>
#include <iostream>
#include <new>

namespace {

const char* const kUsage =
    "usage: shellmorph interpolate SOURCE TARGET -o OUT.{gltf,glb} [options]\n"
    "       shellmorph deform REST --example EX --handles FILE -o OUT [options]\n"
    "       shellmorph energy SOURCE TARGET MESH [--t T] [options]\n"
    "       shellmorph check FILE... [--json]\n"
    "       shellmorph compare A B [--tolerance REL] [--absolute FLOOR]\n"
    "       shellmorph batch JOBS.jsonl [--shard I/N] [--jobs N]\n"
    "       shellmorph preview ANIM.glb -o SHEET.png [--frames N] [--size WxH]\n"
    "       shellmorph --help | --version\n"
    "\n"
    "Fills in the frames between two keyframe meshes of the same connectivity by\n"
    "interpolating edge lengths, dihedral angles and volume, and writes a glTF\n"
    "morph-target animation. 'shellmorph COMMAND --help' describes a command.\n"
    "\n"
    "commands:\n"
    "  interpolate    solve the in-between frames and write the animation\n"
    "  deform         drag handle vertices; the shape follows example poses\n"
    "  energy         print the shell energy of a mesh against the targets at t\n"
    "  check          report what is wrong or unusual about mesh files\n"
    "  compare        compare two glTF outputs within a tolerance (golden files)\n"
    "  batch          run the interpolate jobs of a JSON-lines manifest (farms)\n"
    "  preview        draw evenly spaced frames of an animation into one PNG\n"
    "\n"
    "exit codes: 0 success, 1 usage, 2 bad input, 3 solver failure,\n"
    "            4 cannot write output\n";

int dispatch(const std::vector<std::string>& args) {
  using namespace shellmorph;
  if (args.empty()) throw UsageError("missing command (see 'shellmorph --help')");
  const std::string& command = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (command == "--help" || command == "-h" || command == "help") {
    std::cout << kUsage;
    return 0;
  }
  if (command == "--version") {
    std::cout << "shellmorph " << SHELLMORPH_VERSION << "\n";
    return 0;
  }
  if (command == "interpolate") return cli::run_interpolate(rest);
  if (command == "deform") return cli::run_deform(rest);
  if (command == "energy") return cli::run_energy(rest);
  if (command == "check") return cli::run_check(rest);
  if (command == "compare") return cli::run_compare(rest);
  if (command == "batch") return cli::run_batch(rest);
  if (command == "preview") return cli::run_preview(rest);
  throw UsageError("unknown command '" + command +
                   "' (expected interpolate, deform, energy, check, compare, batch or preview; see "
                   "'shellmorph --help')");
}

}  // namespace

int main(int argc, char** argv) {
  std::setlocale(LC_ALL, "C");
  std::ios::sync_with_stdio(true);
  shellmorph::remove_files_on_signals();
  try {
    return dispatch(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const shellmorph::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "error: internal error: " << e.what() << "\n";
    return 3;
  }
}
