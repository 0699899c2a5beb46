// shellmorph energy SOURCE TARGET MESH [--t T] [options]

#include "commands.h"
#include "errors.h"
#include "keyframes.h"

#include <cstdio>

namespace shellmorph::cli {
namespace {

const char* const kHelp =
    "usage: shellmorph energy SOURCE TARGET MESH [--t T] [options]\n"
    "\n"
    "Prints, as one JSON object on stdout, the shell energy of MESH's positions\n"
    "against the targets of the SOURCE -> TARGET interpolation at time T:\n"
    "  {\"stretch\":..., \"bend\":..., \"volume\":..., \"total\":...}\n"
    "each term weighted and with its 1/2, as interpolate minimizes it. All three\n"
    "meshes must have the same connectivity. Zero means MESH matches the\n"
    "targets exactly (SOURCE at T = 0, TARGET at T = 1).\n"
    "\n"
    "options:\n"
    "  --t T          time of the targets, 0 to 1 (default 0)\n"
    "%s"
    "  -h, --help     this text\n"
    "\n"
    "exit codes: 0 success, 1 usage, 2 bad input\n";

}  // namespace

int run_energy(const std::vector<std::string>& args) {
  OptionReader reader(args);
  std::vector<std::string> files;
  Stiffness stiffness;
  bool volume_given = false;
  double t = 0;
  std::string text;
  while (!reader.done()) {
    if (!reader.at_option()) {
      files.push_back(reader.positional());
    } else if (reader.flag("--help", "-h")) {
      std::printf(kHelp, stiffness_help(17).c_str());
      return 0;
    } else if (reader.value("--t", text)) {
      t = parse_number("--t", text, 0, 1);
    } else if (!read_stiffness(reader, stiffness, volume_given)) {
      reader.reject("energy");
    }
  }
  if (files.size() != 3)
    throw UsageError("energy takes SOURCE, TARGET and MESH (got " + std::to_string(files.size()) +
                     " files; see 'shellmorph energy --help')");
  const MeshFile source = load_keyframe(files[0]);
  const MeshFile target = load_keyframe(files[1], &source);
  const MeshFile mesh = load_keyframe(files[2], &source);
  const ShellModel model(source.mesh, {&target.mesh}, stiffness);
  const EnergyTerms e = shell_energy(model, model.targets({t}), mesh.mesh.positions);
  std::printf("{\"stretch\":%s,\"bend\":%s,\"volume\":%s,\"total\":%s}\n",
              format_number(e.stretch).c_str(), format_number(e.bend).c_str(),
              format_number(e.volume).c_str(), format_number(e.total()).c_str());
  return 0;
}

}  // namespace shellmorph::cli
