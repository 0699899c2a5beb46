// shellmorph batch JOBS.jsonl [--shard I/N]: many interpolate jobs from a
// manifest, one JSON object a line. Each job becomes an interpolate argument
// vector, so a job means exactly what the same options mean on the command
// line.

#include "commands.h"
#include "errors.h"
#include "job_processes.h"
#include "parallel.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

namespace shellmorph::cli {
namespace {

const char* const kHelp =
    "usage: shellmorph batch JOBS.jsonl [--shard I/N] [--jobs N] [--threads N]\n"
    "                        [--quiet]\n"
    "\n"
    "Runs the interpolate jobs of a manifest in order (or N at a time: --jobs),\n"
    "one JSON object a line:\n"
    "  {\"source\":\"a.obj\", \"target\":\"b.obj\", \"output\":\"ab.glb\", \"pins\":[\"p.txt\"],\n"
    "   \"frames\":24, \"fps\":24, \"stretch\":1, \"bend\":1, \"volume\":0}\n"
    "source, target and output are required, the rest optional (as interpolate's\n"
    "options of the same names; \"log\": a --log file). Paths are relative to the\n"
    "working directory.\n"
    "Blank lines are skipped. A failed job does not stop the batch: its error is\n"
    "printed with its line number, and a summary line ends the run on stderr.\n"
    "\n"
    "options:\n"
    "  --shard I/N    run only the jobs on lines whose 0-based index is I modulo N\n"
    "                 (0 <= I < N), so that N machines share one manifest\n"
    "  --jobs N       run N jobs at a time, each a process of its own, their\n"
    "                 messages printed whole as each ends (default 1: one at a\n"
    "                 time, in this process); the same outputs, errors, summary\n"
    "                 and exit status. Jobs side by side use the cores better than\n"
    "                 one on all of them: on a 2-core machine --jobs 2 finished\n"
    "                 the same jobs 1.3 to 1.65 times sooner. Memory adds up\n"
    "  --threads N    pass --threads N to every job (0: one per CPU the process\n"
    "                 may run on; the default, divided among --jobs)\n"
    "  --keep-going   go on past a failed job (the default; there is no other mode)\n"
    "  -q, --quiet    pass --quiet to every job (errors and the summary only)\n"
    "  -h, --help     this text\n"
    "\n"
    "exit codes: 0 every job succeeded; else the exit code of the first failed\n"
    "job (1 usage, 2 bad input, 3 solver failure, 4 cannot write), 2 for a bad\n"
    "manifest line; 1 for a bad batch command line, 2 for an unreadable manifest\n";

struct Shard {
  int index = 0, count = 1;
};

Shard parse_shard(const std::string& text) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos)
    throw UsageError("--shard: '" + text + "' is not I/N (expected e.g. 3/16)");
  Shard shard;
  shard.count = parse_integer("--shard", text.substr(slash + 1), 1, 1 << 20);
  shard.index = parse_integer("--shard", text.substr(0, slash), 0, shard.count - 1);
  return shard;
}

std::string number_text(const nlohmann::json& value, const std::string& key, bool integer) {
  if (integer ? !value.is_number_integer() : !value.is_number())
    throw InputError("\"" + key + "\" must be " + (integer ? "a whole number" : "a number"));
  return integer ? std::to_string(value.get<long long>()) : format_number(value.get<double>());
}

std::string path_text(const nlohmann::json& value, const std::string& key) {
  if (!value.is_string() || value.get<std::string>().empty())
    throw InputError("\"" + key + "\" must be a file name");
  const std::string path = value.get<std::string>();
  if (path == "-")
    throw InputError("\"" + key + "\" cannot be '-' in a batch (expected a file name)");
  return path;
}

//! The interpolate arguments of one manifest line.
//! \throw InputError (without the file and line) for a line that is not such an object
std::vector<std::string> job_arguments(const std::string& line, bool quiet,
                                       const std::string& threads) {
  nlohmann::json job;
  try {
    job = nlohmann::json::parse(line);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(std::string("not JSON (") + e.what() + ")");
  }
  if (!job.is_object()) throw InputError("expected a JSON object {\"source\":..., ...}");
  for (const char* key : {"source", "target", "output"})
    if (!job.contains(key)) throw InputError(std::string("missing \"") + key + "\"");
  std::vector<std::string> args = {path_text(job["source"], "source"),
                                   path_text(job["target"], "target"), "--output",
                                   path_text(job["output"], "output")};
  for (const auto& [key, value] : job.items()) {
    if (key == "source" || key == "target" || key == "output") continue;
    if (key == "pins") {
      if (value.is_string()) {
        args.insert(args.end(), {"--pins", path_text(value, key)});
      } else if (value.is_array()) {
        for (const auto& pins : value) args.insert(args.end(), {"--pins", path_text(pins, key)});
      } else {
        throw InputError("\"pins\" must be a file name or a list of them");
      }
    } else if (key == "log") {
      args.insert(args.end(), {"--log", path_text(value, key)});
    } else if (key == "frames") {
      args.insert(args.end(), {"--frames", number_text(value, key, true)});
    } else if (key == "fps" || key == "stretch" || key == "bend" || key == "volume") {
      args.insert(args.end(), {"--" + key, number_text(value, key, false)});
    } else {
      throw InputError("unknown key \"" + key +
                       "\" (expected source, target, output, pins, log, frames, fps, "
                       "stretch, bend, volume)");
    }
  }
  if (!threads.empty()) args.insert(args.end(), {"--threads", threads});
  if (quiet) args.push_back("--quiet");
  return args;
}

struct Failure {
  int line = 0;
  int exit_code = 0;
  std::string message;
};

}  // namespace

int run_batch(const std::vector<std::string>& args) {
  OptionReader reader(args);
  std::vector<std::string> files;
  Shard shard;
  bool quiet = false;
  int at_once = 1;            // --jobs
  std::string text, threads;  // threads: --threads N for every job, or ""
  while (!reader.done()) {
    if (!reader.at_option()) {
      files.push_back(reader.positional());
    } else if (reader.flag("--help", "-h")) {
      std::printf("%s", kHelp);
      return 0;
    } else if (reader.value("--shard", text)) {
      shard = parse_shard(text);
    } else if (reader.value("--threads", text)) {
      threads = std::to_string(parse_integer("--threads", text, 0, 1024));
    } else if (reader.value("--jobs", text)) {
      at_once = parse_integer("--jobs", text, 1, 256);
    } else if (reader.flag("--quiet", "-q")) {
      quiet = true;
    } else if (!reader.flag("--keep-going")) {
      reader.reject("batch");
    }
  }
  if (files.size() != 1)
    throw UsageError("batch takes one manifest JOBS.jsonl (got " + std::to_string(files.size()) +
                     " files; see 'shellmorph batch --help')");
  const std::string& manifest = files[0];
  std::ifstream in(manifest);
  if (!in) throw InputError(manifest + ": cannot open (expected a JSON-lines manifest)");
  // Jobs side by side share the CPUs unless told otherwise.
  if (at_once > 1 && threads.empty())
    threads = std::to_string(std::max(1, hardware_threads() / at_once));

  int jobs = 0;
  std::vector<Failure> failures;
  auto where = [&](int line_number) { return manifest + ":" + std::to_string(line_number); };
  auto fail = [&](int line_number, int exit_code, const std::string& message) {
    std::cerr << "error: " << where(line_number) << ": " << message << std::endl;
    failures.push_back({line_number, exit_code, message});
  };
  // A job run side by side: its messages as it wrote them, its errors (main's
  // "error: ..." lines) naming its manifest line as a job run here would.
  auto report = [&](const EndedJob& ended) {
    std::istringstream lines(ended.messages);
    std::string message, first_error;
    const std::string error = "error: ";
    while (std::getline(lines, message)) {
      if (message.compare(0, error.size(), error) == 0) {
        message = message.substr(error.size());
        if (first_error.empty()) first_error = message;
        message = error + where(ended.tag) + ": " + message;
      }
      std::cerr << message << '\n';
    }
    std::cerr.flush();
    if (ended.exit_code != 0) failures.push_back({ended.tag, ended.exit_code, first_error});
  };
  JobProcesses side_by_side;
  std::string line;
  for (int index = 0; std::getline(in, line); ++index) {
    if (index % shard.count != shard.index) continue;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    ++jobs;
    const int line_number = index + 1;
    // A line that is no job at all is bad input, exit 2; a job's own errors
    // are reported with their exit code.
    try {
      const std::vector<std::string> job_args = job_arguments(line, quiet, threads);
      if (at_once > 1) {
        if (side_by_side.running() == static_cast<std::size_t>(at_once))
          report(side_by_side.wait_any());
        // Where no process can be started (a process limit), the job runs
        // here, as without --jobs.
        std::string reason;
        if (side_by_side.start(line_number, job_args, reason)) continue;
        if (!quiet)
          std::cerr << "note: " << where(line_number) << ": " << reason
                    << "; it runs in the batch's own process" << std::endl;
      }
      run_interpolate(job_args);
    } catch (const Error& e) {
      fail(line_number, e.exit_code(), e.what());
    } catch (const std::exception& e) {
      fail(line_number, 3, std::string("internal error: ") + e.what());
    }
  }
  while (side_by_side.running() > 0) report(side_by_side.wait_any());
  if (in.bad()) throw InputError(manifest + ": cannot read");
  std::sort(failures.begin(), failures.end(),
            [](const Failure& a, const Failure& b) { return a.line < b.line; });

  std::string summary = "batch: " + std::to_string(jobs) + (jobs == 1 ? " job, " : " jobs, ") +
                        std::to_string(jobs - static_cast<int>(failures.size())) + " succeeded, " +
                        std::to_string(failures.size()) + " failed";
  if (shard.count > 1)
    summary += " (shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) + ")";
  for (size_t i = 0; i < failures.size(); ++i)
    summary += (i ? "; line " : " (line ") + std::to_string(failures[i].line) + ": exit " +
               std::to_string(failures[i].exit_code);
  if (!failures.empty()) summary += ")";
  std::cerr << summary << std::endl;
  return failures.empty() ? 0 : failures.front().exit_code;
}

}  // namespace shellmorph::cli
