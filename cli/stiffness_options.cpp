#include "commands.h"

namespace shellmorph::cli {

const char* const kStiffnessHelp =
    "  --stretch L    stiffness lambda of edge lengths (default 1)\n"
    "  --bend M       stiffness mu of dihedral angles (default 0.001)\n"
    "  --volume N     stiffness nu of enclosed volume, closed meshes only (default 1000)\n"
    "                 Only the ratios matter; see shellmorph(1). A closed shape squashed\n"
    "                 at constant volume dents: --volume 10 keeps it smooth\n"
    "                 (its volume then gives, up to 8 % for a ball squashed to 60 %)\n";

bool read_stiffness(OptionReader& reader, Stiffness& stiffness, bool& volume_given) {
  std::string text;
  if (reader.value("--stretch", text)) {
    stiffness.stretch = parse_number("--stretch", text, 1e-12, 1e12);
  } else if (reader.value("--bend", text)) {
    stiffness.bend = parse_number("--bend", text, 0, 1e12);
  } else if (reader.value("--volume", text)) {
    stiffness.volume = parse_number("--volume", text, 0, 1e12);
    volume_given = true;
  } else {
    return false;
  }
  return true;
}

}  // namespace shellmorph::cli
