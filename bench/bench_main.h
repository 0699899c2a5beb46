// The main() of a benchmark program that parses its arguments into A and
// runs: the usage on standard error and exit 1 for arguments it does not
// take, the error and exit 2 for one that stops it (a file it cannot read).
#pragma once

#include <cstdio>
#include <exception>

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
