#include "mesh_check.h"

// CGAL stays in this file: its headers cost more compile time than the rest
// of the library together.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <boost/iterator/function_output_iterator.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <exception>
#include <tuple>

#include "animation.h"  // length_scale
#include "errors.h"
#include "mesh_io.h"
#include "parallel.h"
#include "validation.h"

namespace shellmorph {
namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Surface = CGAL::Surface_mesh<Point>;

Point to_point(const Vec3& p) { return Point(p.x(), p.y(), p.z()); }

bool all_finite(const std::vector<Vec3>& positions) {
  return std::all_of(positions.begin(), positions.end(),
                     [](const Vec3& p) { return p.allFinite(); });
}

//! Welded vertex -> the first file vertex welded into it (what messages name).
std::vector<int> first_file_vertices(const MeshFile& file) {
  std::vector<int> first(file.mesh.positions.size(), -1);
  for (std::size_t v = 0; v < file.welded_index.size(); ++v) {
    const int welded = file.welded_index[v];
    if (welded >= 0 && welded < static_cast<int>(first.size()) && first[welded] < 0)
      first[welded] = static_cast<int>(v);
  }
  for (std::size_t w = 0; w < first.size(); ++w)
    if (first[w] < 0) first[w] = static_cast<int>(w);
  return first;
}

int file_face(const MeshFile& file, int triangle) {
  return triangle < static_cast<int>(file.source_face.size()) ? file.source_face[triangle]
                                                              : triangle;
}

int count_file_faces(const MeshFile& file) {
  if (file.source_face.empty()) return file.mesh.triangle_count();
  return *std::max_element(file.source_face.begin(), file.source_face.end()) + 1;
}

bool has_repeated_vertex(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }

// ---------------------------------------------------------------------------
// Vertices

void find_unreferenced(const MeshFile& file, const std::vector<int>& file_vertex,
                       MeshFindings& findings) {
  std::vector<bool> referenced(file.mesh.positions.size(), false);
  for (const Triangle& t : file.mesh.triangles)
    for (const int v : t) referenced[v] = true;
  for (std::size_t v = 0; v < referenced.size(); ++v) {
    if (referenced[v]) continue;
    if (findings.unreferenced_vertices.count++ == 0)
      findings.unreferenced_vertices.first = file_vertex[v];
  }
}

//! Vertices with another vertex closer than `radius`, found by hashing into
//! cubes of that size and looking at the 27 cubes around each vertex.
int count_near_duplicates(const std::vector<Vec3>& positions, double radius) {
  if (!(radius > 0) || positions.size() < 2) return 0;
  Vec3 low = positions.front();
  for (const Vec3& p : positions) low = low.cwiseMin(p);
  using Cell = std::array<std::int64_t, 3>;
  const auto cell_of = [&](const Vec3& p) {
    const Vec3 scaled = (p - low) / radius;
    return Cell{static_cast<std::int64_t>(std::floor(scaled.x())),
                static_cast<std::int64_t>(std::floor(scaled.y())),
                static_cast<std::int64_t>(std::floor(scaled.z()))};
  };
  std::vector<std::pair<Cell, int>> cells;
  cells.reserve(positions.size());
  for (std::size_t v = 0; v < positions.size(); ++v)
    cells.emplace_back(cell_of(positions[v]), static_cast<int>(v));
  std::sort(cells.begin(), cells.end());
  int count = 0;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const Cell home = cell_of(positions[v]);
    bool found = false;
    for (int dx = -1; dx <= 1 && !found; ++dx) {
      for (int dy = -1; dy <= 1 && !found; ++dy) {
        for (int dz = -1; dz <= 1 && !found; ++dz) {
          const Cell cell{home[0] + dx, home[1] + dy, home[2] + dz};
          auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(cell, -1));
          for (; it != cells.end() && it->first == cell && !found; ++it) {
            found = it->second != static_cast<int>(v) &&
                    (positions[it->second] - positions[v]).norm() < radius;
          }
        }
      }
    }
    count += found ? 1 : 0;
  }
  return count;
}

// ---------------------------------------------------------------------------
// Edges and faces

//! One triangle side along the undirected edge (low, high).
struct Side {
  int low, high;
  bool forward;  //!< the triangle runs low -> high
  int triangle;
  bool operator<(const Side& other) const {
    return std::tie(low, high, triangle) < std::tie(other.low, other.high, other.triangle);
  }
};

void note_edge(EdgesAndFirst& edges, const Side& side, const std::vector<int>& file_vertex) {
  if (edges.count++ > 0) return;
  const int from = side.forward ? side.low : side.high;
  const int to = side.forward ? side.high : side.low;
  edges.first = {file_vertex[from], file_vertex[to]};
}

void find_edge_problems(const TriangleMesh& mesh, const std::vector<int>& file_vertex,
                        MeshFindings& findings) {
  std::vector<Side> sides;
  sides.reserve(3 * mesh.triangles.size());
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    if (has_repeated_vertex(tri)) continue;  // counted as degenerate
    for (int c = 0; c < 3; ++c) {
      const int from = tri[c];
      const int to = tri[(c + 1) % 3];
      sides.push_back({std::min(from, to), std::max(from, to), from < to, t});
    }
  }
  std::sort(sides.begin(), sides.end());
  for (std::size_t begin = 0; begin < sides.size();) {
    std::size_t end = begin + 1;
    while (end < sides.size() && sides[end].low == sides[begin].low &&
           sides[end].high == sides[begin].high)
      ++end;
    if (end - begin > 2) note_edge(findings.non_manifold_edges, sides[begin], file_vertex);
    if (end - begin == 2 && sides[begin].forward == sides[begin + 1].forward)
      note_edge(findings.inconsistent_edges, sides[begin], file_vertex);
    begin = end;
  }
}

//! Repeated vertices, exactly collinear corners (CGAL's predicate), or an
//! area at or below validate_mesh's threshold.
void find_degenerate_faces(const MeshFile& file, bool finite, MeshFindings& findings) {
  const TriangleMesh& mesh = file.mesh;
  const double diagonal = finite ? length_scale(mesh) : 0;
  const double min_area = 1e-12 * diagonal * diagonal;
  for (int t = 0; t < mesh.triangle_count(); ++t) {
    const Triangle& tri = mesh.triangles[t];
    bool degenerate = has_repeated_vertex(tri);
    if (!degenerate && finite) {
      const Vec3& a = mesh.positions[tri[0]];
      const Vec3& b = mesh.positions[tri[1]];
      const Vec3& c = mesh.positions[tri[2]];
      degenerate = CGAL::collinear(to_point(a), to_point(b), to_point(c)) ||
                   0.5 * (b - a).cross(c - a).norm() <= min_area;
    }
    if (!degenerate) continue;
    const int face = file_face(file, t);
    if (findings.degenerate_faces.count++ == 0 || face < findings.degenerate_faces.first)
      findings.degenerate_faces.first = face;
  }
}

// ---------------------------------------------------------------------------
// The CGAL surface

//! Collects the vertices CGAL's orienter splits because their faces form
//! several fans. Copied by the orienter, so it writes through a pointer.
struct SplitVertexRecorder : PMP::Default_orientation_visitor {
  std::vector<std::size_t>* split = nullptr;
  void non_manifold_vertex(std::size_t vertex, std::size_t) { split->push_back(vertex); }
};

//! A surface made from the triangles without a repeated vertex, with the
//! welded triangle each face comes from.
struct BuiltSurface {
  Surface surface;
  std::vector<int> face_triangle;  //!< face index -> triangle of the welded mesh
  bool split = false;              //!< the orienter had to split vertices
};

//! Builds the surface after CGAL's orienter made the soup a combinatorial
//! manifold (splitting vertices, flipping faces); false if it could not.
bool build_surface(const MeshFile& file, const std::vector<int>& file_vertex,
                   MeshFindings& findings, BuiltSurface& built) {
  std::vector<Point> points;
  points.reserve(file.mesh.positions.size());
  for (const Vec3& p : file.mesh.positions) points.push_back(to_point(p));
  std::vector<std::vector<std::size_t>> polygons;
  for (int t = 0; t < file.mesh.triangle_count(); ++t) {
    const Triangle& tri = file.mesh.triangles[t];
    if (has_repeated_vertex(tri)) continue;
    polygons.push_back({static_cast<std::size_t>(tri[0]), static_cast<std::size_t>(tri[1]),
                        static_cast<std::size_t>(tri[2])});
    built.face_triangle.push_back(t);
  }
  std::vector<std::size_t> split;
  SplitVertexRecorder recorder;
  recorder.split = &split;
  built.split = !PMP::orient_polygon_soup(points, polygons, CGAL::parameters::visitor(recorder));
  std::sort(split.begin(), split.end());
  split.erase(std::unique(split.begin(), split.end()), split.end());
  findings.non_manifold_vertices.count = static_cast<long long>(split.size());
  if (!split.empty()) findings.non_manifold_vertices.first = file_vertex[split.front()];
  if (polygons.empty() || !PMP::is_polygon_soup_a_polygon_mesh(polygons)) return false;
  for (const Point& p : points) built.surface.add_vertex(p);
  for (const std::vector<std::size_t>& polygon : polygons) {
    std::array<Surface::Vertex_index, 3> corners;
    for (int c = 0; c < 3; ++c)
      corners[c] = Surface::Vertex_index(static_cast<Surface::size_type>(polygon[c]));
    if (built.surface.add_face(corners) == Surface::null_face()) return false;
  }
  return true;
}

template <typename Visit>
auto visiting_iterator(Visit visit) {
  return boost::make_function_output_iterator(visit);
}

void find_components(const MeshFile& file, const BuiltSurface& built, MeshFindings& findings) {
  const Surface& surface = built.surface;
  Surface copy = surface;  // extract_boundary_cycles wants a mutable mesh
  int loops = 0;
  PMP::extract_boundary_cycles(copy, visiting_iterator([&](Surface::Halfedge_index) { ++loops; }));
  findings.boundary_loops = loops;

  std::vector<std::size_t> label(surface.number_of_faces());
  const auto label_map = CGAL::make_property_map(label);
  const std::size_t count = PMP::connected_components(
      surface, label_map, CGAL::parameters::face_index_map(get(CGAL::face_index, surface)));
  findings.components = static_cast<int>(count);
  std::vector<bool> open(count, false);
  for (const Surface::Halfedge_index h : surface.halfedges()) {
    if (surface.is_border(h)) open[label[surface.face(surface.opposite(h))]] = true;
  }
  // Volumes with the file's own winding: the orienter may have flipped faces.
  std::vector<double> volume(count, 0.0);
  for (const Surface::Face_index f : surface.faces()) {
    const Triangle& t = file.mesh.triangles[built.face_triangle[f]];
    const std::vector<Vec3>& x = file.mesh.positions;
    volume[label[f]] += x[t[0]].cross(x[t[1]]).dot(x[t[2]]) / 6;
  }
  for (std::size_t c = 0; c < count; ++c) {
    if (open[c]) continue;
    ++findings.closed_components;
    findings.closed_volumes.push_back(volume[c]);
  }
}

void find_self_intersections(const MeshFile& file, const BuiltSurface& built,
                             MeshFindings& findings) {
  findings.intersections_checked = true;
  std::pair<int, int> first{-1, -1};
  long long count = 0;
  const auto record = [&](const std::pair<Surface::Face_index, Surface::Face_index>& pair) {
    if (pair.first == pair.second) return;  // a degenerate face, counted elsewhere
    int a = file_face(file, built.face_triangle[pair.first]);
    int b = file_face(file, built.face_triangle[pair.second]);
    if (a > b) std::swap(a, b);
    if (count++ == 0 || std::make_pair(a, b) < first) first = {a, b};
  };
  PMP::self_intersections(built.surface, visiting_iterator(record));
  findings.self_intersections = count;
  findings.first_intersection = first;
}

}  // namespace

int MeshFindings::outward_components() const {
  return static_cast<int>(
      std::count_if(closed_volumes.begin(), closed_volumes.end(), [](double v) { return v > 0; }));
}

int MeshFindings::inward_components() const {
  return static_cast<int>(
      std::count_if(closed_volumes.begin(), closed_volumes.end(), [](double v) { return v < 0; }));
}

MeshFindings inspect_mesh(const MeshFile& file) {
  MeshFindings findings;
  findings.file_vertices = static_cast<int>(file.file_positions.size());
  findings.file_faces = count_file_faces(file);
  findings.triangles = file.mesh.triangle_count();
  findings.vertices = file.mesh.vertex_count();
  findings.duplicated_vertices = findings.file_vertices - findings.vertices;
  const bool finite = all_finite(file.mesh.positions);
  const std::vector<int> file_vertex = first_file_vertices(file);
  if (finite) {
    findings.near_duplicate_vertices =
        count_near_duplicates(file.mesh.positions, kNearDuplicate * length_scale(file.mesh));
  }
  find_unreferenced(file, file_vertex, findings);
  find_edge_problems(file.mesh, file_vertex, findings);
  find_degenerate_faces(file, finite, findings);

  BuiltSurface built;
  findings.surface_built = build_surface(file, file_vertex, findings, built);
  if (!findings.surface_built) return findings;
  find_components(file, built, findings);
  if (finite && !built.split) find_self_intersections(file, built, findings);
  return findings;
}

std::vector<FileCheck> check_files(const std::vector<std::string>& paths) {
  std::vector<FileCheck> checks;
  MeshFile first;
  bool first_loaded = false;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    FileCheck check;
    check.path = paths[i];
    MeshFile file;
    try {
      file = read_mesh(paths[i]);
      check.loaded = true;
    } catch (const InputError& error) {
      check.problem = error.what();
    }
    if (check.loaded) {
      check.findings = inspect_mesh(file);
      try {
        validate_mesh(file);
      } catch (const InputError& error) {
        check.problem = error.what();
      }
    }
    if (i > 0 && check.loaded && first_loaded) {
      check.connectivity_checked = true;
      try {
        check_same_connectivity(first, file);
      } catch (const TopologyError& error) {
        check.connectivity_problem = error.what();
      }
    }
    if (i == 0 && check.loaded) {
      first = std::move(file);
      first_loaded = true;
    }
    checks.push_back(std::move(check));
  }
  return checks;
}

// A frame's check took 0.028 s on a 9,770-vertex camel (0.68 s of a 3.4 s
// run of 24 frames), so the frames are shared among threads, each with a
// surface of its own, taking the next frame not yet taken (a frame that
// intersects ends its check early, so fixed ranges can come out uneven). On
// two threads: the camel 0.34 s, the 10k tube bent by 180 degrees 0.29 to
// 0.36 s instead of 0.56 to 0.59.
std::vector<int> self_intersecting_frames(const TriangleMesh& mesh,
                                          const std::vector<std::vector<Vec3>>& frames,
                                          int threads) {
  const int count = static_cast<int>(frames.size());
  const int workers = std::clamp(threads, 1, std::max(count, 1));
  std::vector<char> intersects(frames.size(), 0);
  std::vector<std::exception_ptr> failures(workers);
  std::atomic<int> next_frame{0};
  parallel_for(
      workers, workers,
      [&](int first_worker, int end_worker) {
        for (int w = first_worker; w < end_worker; ++w) {
          failures[w] = exception_of([&] {
            Surface surface;
            for (const Vec3& p : mesh.positions) surface.add_vertex(to_point(p));
            for (const Triangle& t : mesh.triangles) {
              surface.add_face(Surface::Vertex_index(static_cast<Surface::size_type>(t[0])),
                               Surface::Vertex_index(static_cast<Surface::size_type>(t[1])),
                               Surface::Vertex_index(static_cast<Surface::size_type>(t[2])));
            }
            for (int k = next_frame++; k < count; k = next_frame++) {
              for (const Surface::Vertex_index v : surface.vertices())
                surface.point(v) = to_point(frames[k][v]);
              intersects[k] = PMP::does_self_intersect(surface) ? 1 : 0;
            }
          });
        }
      },
      1);
  for (const std::exception_ptr& failure : failures)
    if (failure) std::rethrow_exception(failure);
  std::vector<int> intersecting;
  for (int k = 0; k < count; ++k)
    if (intersects[k]) intersecting.push_back(k);
  return intersecting;
}

std::string format_frame_list(const std::vector<int>& frames) {
  std::string text;
  for (std::size_t i = 0; i < frames.size();) {
    std::size_t end = i + 1;
    while (end < frames.size() && frames[end] == frames[end - 1] + 1) ++end;
    if (!text.empty()) text += ", ";
    text += std::to_string(frames[i]);
    if (end - i > 1) text += "-" + std::to_string(frames[end - 1]);
    i = end;
  }
  return text;
}

}  // namespace shellmorph
