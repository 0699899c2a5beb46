#include "commands.h"

#include <algorithm>
#include <sstream>

namespace shellmorph::cli {

std::string stiffness_help(size_t column) {
  const char* const options[][2] = {
      {"--stretch L", "stiffness lambda of edge lengths (default 1)"},
      {"--bend M", "stiffness mu of dihedral angles (default 0.001)"},
      {"--volume N",
       "stiffness nu of enclosed volume, closed meshes only (default 1000). Only the ratios "
       "matter; see shellmorph(1). A closed shape squashed at constant volume dents: --volume~10 "
       "keeps it smooth (its volume then gives, up to 8~% for a ball squashed to 60~%)"}};
  // Lines of at most kWidth columns; a '~' in a text is a space where the
  // line does not break.
  constexpr size_t kWidth = 80;
  std::string help;
  for (const auto& option : options) {
    std::string line = std::string("  ") + option[0];
    line.resize(std::max(column, line.size() + 1), ' ');
    std::istringstream words(option[1]);
    std::string word;
    bool first = true;
    while (words >> word) {
      if (!first && line.size() + 1 + word.size() > kWidth) {
        help += line + "\n";
        line.assign(column, ' ');
        first = true;
      }
      line += (first ? "" : " ") + word;
      first = false;
    }
    help += line + "\n";
  }
  std::replace(help.begin(), help.end(), '~', ' ');
  return help;
}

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
