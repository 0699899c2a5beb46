#include "test_meshes.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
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

TriangleMesh grid_box(int n) {
  TriangleMesh box;
  std::map<std::array<int, 3>, int> index;  // grid point -> vertex
  auto vertex = [&](const std::array<int, 3>& p) {
    const auto [at, added] = index.emplace(p, static_cast<int>(box.positions.size()));
    if (added) box.positions.emplace_back(double(p[0]) / n, double(p[1]) / n, double(p[2]) / n);
    return at->second;
  };
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;  // e_b x e_c = e_a
    for (int side = 0; side <= 1; ++side) {
      for (int u = 0; u < n; ++u) {
        for (int v = 0; v < n; ++v) {
          auto at = [&](int du, int dv) {
            std::array<int, 3> p{};
            p[a] = side * n;
            p[b] = u + du;
            p[c] = v + dv;
            return vertex(p);
          };
          const int p00 = at(0, 0), p10 = at(1, 0), p11 = at(1, 1), p01 = at(0, 1);
          if (side == 1) {  // counter-clockwise seen from +e_a
            box.triangles.push_back({p00, p10, p11});
            box.triangles.push_back({p00, p11, p01});
          } else {
            box.triangles.push_back({p00, p11, p10});
            box.triangles.push_back({p00, p01, p11});
          }
        }
      }
    }
  }
  return box;
}

TriangleMesh tetrahedron() {
  TriangleMesh tet;
  tet.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return tet;
}

double largest_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double largest = 0;
  for (size_t v = 0; v < a.size(); ++v) largest = std::max(largest, (a[v] - b[v]).norm());
  return largest;
}

namespace {

//! One directory per process (ctest may run test processes in parallel),
//! removed with what is in it when the process exits.
struct ProcessDirectory {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("shellmorph_tests_" + std::to_string(::getpid()));
  ~ProcessDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path, ignored);
  }
};

}  // namespace

std::string temp_dir() {
  static const ProcessDirectory dir;
  std::filesystem::create_directories(dir.path);
  return dir.path.string();
}

std::string write_temp_file(const std::string& name, const std::string& contents) {
  const std::string path = (std::filesystem::path(temp_dir()) / name).string();
  std::ofstream stream(path, std::ios::binary | std::ios::trunc);
  stream.write(contents.data(), static_cast<std::streamsize>(contents.size()));
  if (!stream) throw std::runtime_error("cannot write test file " + path);
  return path;
}

}  // namespace shellmorph
