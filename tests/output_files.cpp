#include "output_files.h"

#include <sys/wait.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "test_meshes.h"

namespace shellmorph {
namespace {

std::string quoted(const std::string& text) {
  std::string result = "'";
  for (const char c : text) result += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return result + "'";
}

}  // namespace

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

std::string glb_json(const std::string& bytes) {
  if (bytes.size() < 20) return "";
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, 4);
  std::string json = bytes.substr(20, length);
  while (!json.empty() && json.back() == ' ') json.pop_back();
  return json;
}

std::string without_buffer_uri(std::string gltf) {
  const std::string uri = ",\n      \"uri\": \"data:application/octet-stream;base64,";
  const size_t begin = gltf.find(uri);
  if (begin == std::string::npos) return "";
  gltf.erase(begin, gltf.find('"', begin + uri.size()) + 1 - begin);
  return gltf;
}

CommandRun run_shellmorph(const std::vector<std::string>& arguments) {
  const std::string out = temp_dir() + "/shellmorph.out", err = temp_dir() + "/shellmorph.err";
  std::string command = "OPENBLAS_NUM_THREADS=1 " + quoted(SHELLMORPH_BINARY);
  for (const std::string& argument : arguments) command += " " + quoted(argument);
  command += " >" + quoted(out) + " 2>" + quoted(err) + " </dev/null";
  const int status = std::system(command.c_str());
  CommandRun run;
  run.exit_code = status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = file_bytes(out);
  run.err = file_bytes(err);
  return run;
}

}  // namespace shellmorph
