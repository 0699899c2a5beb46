// shellmorph compare A B [--tolerance REL] [--absolute FLOOR] [--max-reports N]

#include <cstdio>
#include <iostream>

#include "commands.h"
#include "errors.h"
#include "gltf_compare.h"

namespace shellmorph::cli {
namespace {

const char* const kHelp =
    "usage: shellmorph compare A B [--tolerance REL] [--absolute FLOOR]\n"
    "                          [--max-reports N]\n"
    "\n"
    "Golden-file comparison of two glTF files (.gltf or .glb, either against either).\n"
    "The JSON must have the same structure and values (numbers compared by value,\n"
    "whatever their formatting); every accessor is decoded, sparse ones included,\n"
    "and compared component by component; images byte for byte. How the data is\n"
    "stored is not compared (buffers, buffer views, sparse or dense, data URI or\n"
    "GLB chunk), nor asset.generator. The first differences go to stdout, each\n"
    "naming the JSON pointer or the accessor, its role, element and component, and\n"
    "both values.\n"
    "\n"
    "options:\n"
    "  --tolerance REL    numbers x, y match if |x - y| <= max(REL * max(|x|, |y|),\n"
    "                     FLOOR) (default 0: exactly equal)\n"
    "  --absolute FLOOR   the absolute floor of that bound (default 0)\n"
    "  --max-reports N    differences listed (default 10)\n"
    "  -h, --help         this text\n"
    "\n"
    "exit codes: 0 equal within the tolerance, 1 different, 2 bad input or usage\n";

struct CompareSettings {
  std::string a, b;
  CompareOptions options;
};

CompareSettings parse(const std::vector<std::string>& args, bool& help) {
  CompareSettings s;
  OptionReader reader(args);
  std::vector<std::string> positionals;
  std::string text;
  while (!reader.done()) {
    if (!reader.at_option()) {
      positionals.push_back(reader.positional());
    } else if (reader.flag("--help", "-h")) {
      help = true;
      return s;
    } else if (reader.value("--tolerance", text)) {
      s.options.tolerance = parse_number("--tolerance", text, 0, 1);
    } else if (reader.value("--absolute", text)) {
      s.options.absolute = parse_number("--absolute", text, 0, 1e300);
    } else if (reader.value("--max-reports", text)) {
      s.options.max_reports = parse_integer("--max-reports", text, 0, 1000000);
    } else {
      reader.reject("compare");
    }
  }
  if (positionals.size() != 2)
    throw UsageError("compare takes two files A and B (got " + std::to_string(positionals.size()) +
                     "; see 'shellmorph compare --help')");
  s.a = positionals[0];
  s.b = positionals[1];
  return s;
}

void print_result(const CompareSettings& s, const CompareResult& result) {
  const std::string bound = "tolerance " + format_number(s.options.tolerance) + " relative, " +
                            format_number(s.options.absolute) + " absolute";
  if (result.equal()) {
    std::printf("equal: %s and %s match (%lld accessors, %lld values, %lld images; %s)\n",
                s.a.c_str(), s.b.c_str(), result.accessors_compared, result.values_compared,
                result.images_compared, bound.c_str());
    return;
  }
  const long long total = result.json_differences + result.data_differences;
  std::printf("different: %s and %s differ in %lld places (%lld in the JSON, %lld in the data; %s)",
              s.a.c_str(), s.b.c_str(), total, result.json_differences, result.data_differences,
              bound.c_str());
  if (!result.differences.empty()) std::printf("; the first %zu:", result.differences.size());
  std::printf("\n");
  for (const std::string& line : result.differences) std::printf("  %s\n", line.c_str());
}

}  // namespace

int run_compare(const std::vector<std::string>& args) {
  bool help = false;
  CompareSettings s;
  try {
    s = parse(args, help);
  } catch (const UsageError& error) {
    // Exit 1 means "different" here, so a usage error is trouble, like bad input.
    std::cerr << "error: " << error.what() << "\n";
    return 2;
  }
  if (help) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const CompareResult result = compare_gltf_files(s.a, s.b, s.options);
  print_result(s, result);
  std::fflush(stdout);
  return result.equal() ? 0 : 1;
}

}  // namespace shellmorph::cli
