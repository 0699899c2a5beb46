// shellmorph preview ANIM.glb -o SHEET.png [--frames N] [--size WxH] [--compare-linear]

#include "commands.h"
#include "errors.h"
#include "preview_render.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace shellmorph::cli {
namespace {

const char* const kHelp =
    "usage: shellmorph preview ANIM.glb -o SHEET.png [options]\n"
    "\n"
    "Draws evenly spaced frames of a morph-target animation (.glb or .gltf, as\n"
    "interpolate writes it) side by side into one PNG: each frame shaded, seen\n"
    "from one fixed camera that frames the whole animation, first frame on the\n"
    "left. A glance shows whether the mesh swung, stretched or collapsed.\n"
    "\n"
    "options:\n"
    "  -o, --output PNG   the contact sheet (required)\n"
    "  --frames N         tiles, 1 to 64 (default 8); at most the animation's frames\n"
    "  --size WxH         the whole sheet in pixels (default 1600x240); the tiles\n"
    "                     share the width\n"
    "  --compare-linear   draw the linear blend of the first and last frame faintly\n"
    "                     (blue) behind each frame, the baseline the solver improves\n"
    "                     on\n"
    "  -h, --help         this text\n"
    "\n"
    "exit codes: 0 success, 1 usage, 2 bad input, 4 cannot write\n";

void parse_size(const std::string& text, PreviewOptions& options) {
  const size_t x = text.find_first_of("xX");
  if (x == std::string::npos)
    throw UsageError("--size: '" + text + "' is not WxH (expected e.g. 1600x240)");
  options.width = parse_integer("--size", text.substr(0, x), 16, 16384);
  options.height = parse_integer("--size", text.substr(x + 1), 16, 16384);
}

}  // namespace

int run_preview(const std::vector<std::string>& args) {
  OptionReader reader(args);
  std::vector<std::string> files;
  std::string output, text;
  PreviewOptions options;
  bool frames_given = false;
  while (!reader.done()) {
    if (!reader.at_option()) {
      files.push_back(reader.positional());
    } else if (reader.flag("--help", "-h")) {
      std::printf("%s", kHelp);
      return 0;
    } else if (reader.value("--output", text, "-o")) {
      output = text;
    } else if (reader.value("--frames", text)) {
      options.frames = parse_integer("--frames", text, 1, 64);
      frames_given = true;
    } else if (reader.value("--size", text)) {
      parse_size(text, options);
    } else if (reader.flag("--compare-linear")) {
      options.compare_linear = true;
    } else {
      reader.reject("preview");
    }
  }
  if (files.size() != 1)
    throw UsageError("preview takes one animation ANIM.glb (got " + std::to_string(files.size()) +
                     " files; see 'shellmorph preview --help')");
  if (output.empty()) throw UsageError("preview: missing -o SHEET.png");
  if (options.width < options.frames * 8)
    throw UsageError("--size: " + std::to_string(options.width) + " pixels are too narrow for " +
                     std::to_string(options.frames) + " tiles (expected at least 8 a tile)");
  const AnimationFrames animation = read_animation_frames(files[0]);
  const int available = static_cast<int>(animation.frames.size());
  if (options.frames > available && frames_given) {
    std::fprintf(stderr, "warning: %s: %d frames, fewer than --frames %d; drawing all %d\n",
                 files[0].c_str(), available, options.frames, available);
  }
  options.frames = std::min(options.frames, available);
  write_png(output, render_contact_sheet(animation, options));
  return 0;
}

}  // namespace shellmorph::cli
