#include "validation.h"

#include <algorithm>
#include <cmath>
#include <locale>
#include <numeric>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "errors.h"

namespace shellmorph {
namespace {

//! Messages must not depend on the user's locale.
std::string format_number(double value) {
  std::ostringstream stream;
  stream.imbue(std::locale::classic());
  stream << value;
  return stream.str();
}

std::string format_triple(int a, int b, int c) {
  return "(" + std::to_string(a) + ", " + std::to_string(b) + ", " + std::to_string(c) + ")";
}

//! How messages name the vertices and faces of the welded mesh: by the
//! file's own numbers, which are what the user can look up.
class FileNumbers {
 public:
  explicit FileNumbers(const MeshFile& file) : file_(file) {
    file_vertex_.assign(file.mesh.positions.size(), -1);
    for (std::size_t v = 0; v < file.welded_index.size(); ++v) {
      const int welded = file.welded_index[v];
      if (welded >= 0 && welded < static_cast<int>(file_vertex_.size()) &&
          file_vertex_[welded] < 0) {
        file_vertex_[welded] = static_cast<int>(v);
      }
    }
  }

  //! The first file vertex welded into `welded`.
  int vertex(int welded) const {
    const int v =
        welded >= 0 && welded < static_cast<int>(file_vertex_.size()) ? file_vertex_[welded] : -1;
    return v >= 0 ? v : welded;
  }

  //! The file face that triangle `t` comes from.
  int face(int t) const {
    return t < static_cast<int>(file_.source_face.size()) ? file_.source_face[t] : t;
  }

  //! Triangle `t` in file vertex numbers.
  Triangle file_triangle(int t) const {
    if (t < static_cast<int>(file_.file_triangles.size())) return file_.file_triangles[t];
    const Triangle& welded = file_.mesh.triangles[t];
    return {vertex(welded[0]), vertex(welded[1]), vertex(welded[2])};
  }

 private:
  const MeshFile& file_;          //!< the mesh being named
  std::vector<int> file_vertex_;  //!< welded vertex -> first file vertex
};

void check_not_empty(const MeshFile& file) {
  if (file.mesh.positions.empty() || file.mesh.triangles.empty()) {
    throw TopologyError(file.path + ": empty mesh (expected at least one triangle)");
  }
}

void check_indices(const MeshFile& file, const FileNumbers& numbers) {
  const int count = file.mesh.vertex_count();
  for (int t = 0; t < file.mesh.triangle_count(); ++t) {
    for (const int v : file.mesh.triangles[t]) {
      if (v >= 0 && v < count) continue;
      throw InputError(file.path + ": face " + std::to_string(numbers.face(t)) +
                       " refers to vertex " + std::to_string(v) +
                       ", which does not exist (expected a vertex number below " +
                       std::to_string(count) + ", counted from 0)");
    }
  }
}

double bounding_box_diagonal(const std::vector<Vec3>& positions) {
  Vec3 low = positions.front();
  Vec3 high = positions.front();
  for (const Vec3& p : positions) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  return (high - low).norm();
}

void check_repeated_vertices(const MeshFile& file, const FileNumbers& numbers, int t) {
  const Triangle& welded = file.mesh.triangles[t];
  const Triangle original = numbers.file_triangle(t);
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if (welded[i] != welded[j]) continue;
    const std::string face = file.path + ": face " + std::to_string(numbers.face(t));
    if (original[i] == original[j]) {
      throw TopologyError(face + " uses vertex " + std::to_string(original[i]) +
                          " twice (expected three distinct vertices)");
    }
    throw TopologyError(face + " has vertices " + std::to_string(original[i]) + " and " +
                        std::to_string(original[j]) +
                        " at the same position (expected three distinct vertices)");
  }
}

void check_triangle_shapes(const MeshFile& file, const FileNumbers& numbers) {
  const double diagonal = bounding_box_diagonal(file.mesh.positions);
  const double min_area = 1e-12 * diagonal * diagonal;
  for (int t = 0; t < file.mesh.triangle_count(); ++t) {
    check_repeated_vertices(file, numbers, t);
    const Triangle& tri = file.mesh.triangles[t];
    const Vec3& a = file.mesh.positions[tri[0]];
    const double area =
        0.5 * (file.mesh.positions[tri[1]] - a).cross(file.mesh.positions[tri[2]] - a).norm();
    if (area <= min_area) {
      throw TopologyError(file.path + ": face " + std::to_string(numbers.face(t)) +
                          " has zero area (area " + format_number(area) +
                          ", bounding-box diagonal " + format_number(diagonal) +
                          ") (expected a non-degenerate triangle)");
    }
  }
}

//! One triangle side, keyed by its undirected edge.
struct Side {
  int low;       //!< smaller welded vertex of the edge
  int high;      //!< larger welded vertex of the edge
  int triangle;  //!< the triangle this side belongs to
  bool forward;  //!< the triangle runs low -> high along it

  bool operator<(const Side& other) const {
    return std::tie(low, high, triangle) < std::tie(other.low, other.high, other.triangle);
  }
};

std::vector<Side> sorted_sides(const TriangleMesh& mesh) {
  std::vector<Side> sides;
  sides.reserve(3 * mesh.triangles.size());
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    for (int i = 0; i < 3; ++i) {
      const int from = mesh.triangles[t][i];
      const int to = mesh.triangles[t][(i + 1) % 3];
      sides.push_back({std::min(from, to), std::max(from, to), t, from < to});
    }
  }
  std::sort(sides.begin(), sides.end());
  return sides;
}

std::string format_edge(const FileNumbers& numbers, int from, int to) {
  return "(" + std::to_string(numbers.vertex(from)) + ", " + std::to_string(numbers.vertex(to)) +
         ")";
}

[[noreturn]] void throw_shared_edge(const MeshFile& file, const FileNumbers& numbers,
                                    const std::vector<Side>& sides, std::size_t begin,
                                    std::size_t end) {
  const std::size_t kListed = 8;  // a long list hides the point
  std::string faces;
  for (std::size_t s = begin; s < end && s < begin + kListed; ++s) {
    faces += (s == begin ? "" : ", ") + std::to_string(numbers.face(sides[s].triangle));
  }
  if (end - begin > kListed) faces += ", ...";
  throw TopologyError(file.path + ": edge " +
                      format_edge(numbers, sides[begin].low, sides[begin].high) + " is shared by " +
                      std::to_string(end - begin) + " faces (" + faces +
                      ") (expected at most 2: a manifold surface)");
}

[[noreturn]] void throw_inconsistent(const MeshFile& file, const FileNumbers& numbers,
                                     const Side& first, const Side& second) {
  const std::string edge = first.forward ? format_edge(numbers, first.low, first.high)
                                         : format_edge(numbers, first.high, first.low);
  throw TopologyError(file.path + ": faces " + std::to_string(numbers.face(first.triangle)) +
                      " and " + std::to_string(numbers.face(second.triangle)) +
                      " are oriented inconsistently along edge " + edge +
                      " (expected a consistently oriented surface)");
}

//! Checks every edge group; returns the pairs of triangles sharing an edge.
std::vector<std::pair<Side, Side>> check_edges(const MeshFile& file, const FileNumbers& numbers,
                                               const std::vector<Side>& sides) {
  std::vector<std::pair<Side, Side>> shared;
  for (std::size_t begin = 0; begin < sides.size();) {
    std::size_t end = begin + 1;
    while (end < sides.size() && sides[end].low == sides[begin].low &&
           sides[end].high == sides[begin].high) {
      ++end;
    }
    if (end - begin > 2) throw_shared_edge(file, numbers, sides, begin, end);
    if (end - begin == 2) {
      if (sides[begin].forward == sides[begin + 1].forward) {
        throw_inconsistent(file, numbers, sides[begin], sides[begin + 1]);
      }
      shared.emplace_back(sides[begin], sides[begin + 1]);
    }
    begin = end;
  }
  return shared;
}

//! Union-find over triangle corners; corners joined across shared edges
//! form the fans around a vertex.
class CornerSets {
 public:
  explicit CornerSets(int count) : parent_(count) { std::iota(parent_.begin(), parent_.end(), 0); }
  int root(int corner) {
    while (parent_[corner] != corner) {
      parent_[corner] = parent_[parent_[corner]];  // path halving keeps trees flat
      corner = parent_[corner];
    }
    return corner;
  }
  void unite(int a, int b) {
    const int ra = root(a);
    const int rb = root(b);
    if (ra != rb) parent_[std::max(ra, rb)] = std::min(ra, rb);
  }

 private:
  std::vector<int> parent_;  //!< corner -> parent corner
};

int corner_of(const TriangleMesh& mesh, int triangle, int vertex) {
  const Triangle& tri = mesh.triangles[triangle];
  const int position = tri[0] == vertex ? 0 : (tri[1] == vertex ? 1 : 2);
  return 3 * triangle + position;
}

void check_vertex_fans(const MeshFile& file, const FileNumbers& numbers,
                       const std::vector<std::pair<Side, Side>>& shared) {
  const TriangleMesh& mesh = file.mesh;
  CornerSets sets(3 * mesh.triangle_count());
  for (const auto& [a, b] : shared) {
    for (const int v : {a.low, a.high}) {
      sets.unite(corner_of(mesh, a.triangle, v), corner_of(mesh, b.triangle, v));
    }
  }
  std::vector<std::pair<int, int>> vertex_fan;  // (vertex, root corner of its fan)
  vertex_fan.reserve(3 * mesh.triangles.size());
  for (int corner = 0; corner < 3 * mesh.triangle_count(); ++corner) {
    vertex_fan.emplace_back(mesh.triangles[corner / 3][corner % 3], sets.root(corner));
  }
  std::sort(vertex_fan.begin(), vertex_fan.end());
  vertex_fan.erase(std::unique(vertex_fan.begin(), vertex_fan.end()), vertex_fan.end());
  for (std::size_t i = 0; i < vertex_fan.size();) {
    std::size_t end = i + 1;
    while (end < vertex_fan.size() && vertex_fan[end].first == vertex_fan[i].first) ++end;
    if (end - i > 1) {
      throw TopologyError(file.path + ": vertex " +
                          std::to_string(numbers.vertex(vertex_fan[i].first)) +
                          " is non-manifold: its faces form " + std::to_string(end - i) +
                          " separate fans (expected a single fan around each vertex)");
    }
    i = end;
  }
}

}  // namespace

void check_finite(const MeshFile& file) {
  for (std::size_t v = 0; v < file.file_positions.size(); ++v) {
    const Vec3& p = file.file_positions[v];
    if (std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z())) continue;
    throw InputError(file.path + ": vertex " + std::to_string(v) +
                     " has a non-finite coordinate (" + format_number(p.x()) + ", " +
                     format_number(p.y()) + ", " + format_number(p.z()) +
                     ") (expected finite numbers)");
  }
}

void validate_mesh(const MeshFile& file) {
  check_not_empty(file);
  check_finite(file);
  const FileNumbers numbers(file);
  check_indices(file, numbers);
  check_triangle_shapes(file, numbers);
  const std::vector<Side> sides = sorted_sides(file.mesh);
  check_vertex_fans(file, numbers, check_edges(file, numbers, sides));
}

void check_same_connectivity(const MeshFile& source, const MeshFile& target) {
  const std::string expected = " (expected the same mesh in another pose)";
  if (source.mesh.vertex_count() != target.mesh.vertex_count()) {
    throw TopologyError(target.path + ": has " + std::to_string(target.mesh.vertex_count()) +
                        " vertices, " + source.path + " has " +
                        std::to_string(source.mesh.vertex_count()) + expected);
  }
  if (source.mesh.triangle_count() != target.mesh.triangle_count()) {
    throw TopologyError(target.path + ": has " + std::to_string(target.mesh.triangle_count()) +
                        " triangles, " + source.path + " has " +
                        std::to_string(source.mesh.triangle_count()) + expected);
  }
  const FileNumbers source_numbers(source);
  const FileNumbers target_numbers(target);
  for (int t = 0; t < source.mesh.triangle_count(); ++t) {
    const Triangle& a = source.mesh.triangles[t];
    const Triangle& b = target.mesh.triangles[t];
    if (a == b) continue;
    throw TopologyError(target.path + ": face " + std::to_string(target_numbers.face(t)) + " is " +
                        format_triple(b[0], b[1], b[2]) + ", " + source.path + " face " +
                        std::to_string(source_numbers.face(t)) + " is " +
                        format_triple(a[0], a[1], a[2]) +
                        " (expected the same faces in the same order; vertices at the same "
                        "position count as one)");
  }
}

}  // namespace shellmorph
