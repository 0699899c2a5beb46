#include "test_meshes.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace shellmorph {

TriangleMesh unit_box() {
  TriangleMesh box;
  // Vertex v has coordinates (bit 0, bit 1, bit 2) of v.
  for (int v = 0; v < 8; ++v) box.positions.emplace_back(v & 1, (v >> 1) & 1, (v >> 2) & 1);
  box.triangles = {{0, 2, 1}, {1, 2, 3},   // z = 0, facing -z
                   {4, 5, 6}, {5, 7, 6},   // z = 1, facing +z
                   {0, 1, 4}, {1, 5, 4},   // y = 0, facing -y
                   {2, 6, 3}, {3, 6, 7},   // y = 1, facing +y
                   {0, 4, 2}, {2, 4, 6},   // x = 0, facing -x
                   {1, 3, 5}, {3, 7, 5}};  // x = 1, facing +x
  return box;
}

TriangleMesh tetrahedron() {
  TriangleMesh tet;
  tet.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return tet;
}

std::string temp_dir() {
  // One directory per process: ctest may run test processes in parallel.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("shellmorph_tests_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string write_temp_file(const std::string& name, const std::string& contents) {
  const std::string path = (std::filesystem::path(temp_dir()) / name).string();
  std::ofstream stream(path, std::ios::binary | std::ios::trunc);
  stream.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  if (!stream) throw std::runtime_error("cannot write test file " + path);
  return path;
}

}  // namespace shellmorph
