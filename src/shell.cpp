#include "shell.h"

#include "geometry.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace shellmorph {
namespace {

//! A directed edge of one triangle: from -> to, with the third vertex.
struct HalfEdge {
  int from, to, opposite;
};

int find_root(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

//! Groups triangles into vertex-connected components (in order of their
//! first triangle) and marks which components have a boundary edge.
void split_components(const TriangleMesh& mesh, const std::vector<Edge>& boundary_edges,
                      ShellTopology& topology) {
  std::vector<int> parent(mesh.vertex_count());
  std::iota(parent.begin(), parent.end(), 0);
  for (const Triangle& t : mesh.triangles) {
    const int r0 = find_root(parent, t[0]);
    parent[find_root(parent, t[1])] = r0;
    parent[find_root(parent, t[2])] = r0;
  }
  std::vector<int> component_of_root(mesh.vertex_count(), -1);
  std::vector<std::vector<Triangle>> components;
  for (const Triangle& t : mesh.triangles) {
    int& c = component_of_root[find_root(parent, t[0])];
    if (c < 0) {
      c = static_cast<int>(components.size());
      components.emplace_back();
    }
    components[c].push_back(t);
  }
  std::vector<bool> open(components.size(), false);
  for (const Edge& e : boundary_edges) open[component_of_root[find_root(parent, e.i)]] = true;
  for (size_t c = 0; c < components.size(); ++c) {
    if (open[c])
      ++topology.open_component_count;
    else
      topology.closed_components.push_back(std::move(components[c]));
  }
}

}  // namespace

ShellTopology build_topology(const TriangleMesh& mesh) {
  ShellTopology topology;
  topology.vertex_count = mesh.vertex_count();
  topology.referenced.assign(mesh.vertex_count(), false);

  std::vector<HalfEdge> halfedges;
  halfedges.reserve(3 * mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    for (int c = 0; c < 3; ++c) {
      halfedges.push_back({t[c], t[(c + 1) % 3], t[(c + 2) % 3]});
      topology.referenced[t[c]] = true;
    }
  }
  // Sorting by the undirected edge puts the two halves of an interior edge
  // next to each other; the order is deterministic.
  auto key = [](const HalfEdge& h) {
    return std::make_pair(std::min(h.from, h.to), std::max(h.from, h.to));
  };
  std::sort(halfedges.begin(), halfedges.end(), [&](const HalfEdge& a, const HalfEdge& b) {
    return std::make_tuple(key(a), a.from) < std::make_tuple(key(b), b.from);
  });

  std::vector<Edge> boundary_edges;
  for (size_t h = 0; h < halfedges.size();) {
    const auto [i, j] = key(halfedges[h]);
    topology.edges.push_back({i, j});
    if (h + 1 < halfedges.size() && key(halfedges[h + 1]) == key(halfedges[h])) {
      // The half i -> j belongs to the triangle (i, j, k); j -> i to (j, i, l).
      const HalfEdge& a = halfedges[h].from == i ? halfedges[h] : halfedges[h + 1];
      const HalfEdge& b = halfedges[h].from == i ? halfedges[h + 1] : halfedges[h];
      topology.wedges.push_back({i, j, a.opposite, b.opposite});
      h += 2;
    } else {
      boundary_edges.push_back({i, j});
      h += 1;
    }
  }
  split_components(mesh, boundary_edges, topology);
  return topology;
}

ShellQuantities measure_shell(const ShellTopology& topology, const std::vector<Vec3>& x) {
  ShellQuantities q;
  q.lengths.reserve(topology.edges.size());
  for (const Edge& e : topology.edges) q.lengths.push_back(edge_length(x[e.i], x[e.j]));
  q.angles.reserve(topology.wedges.size());
  for (const Wedge& w : topology.wedges)
    q.angles.push_back(dihedral_angle(x[w.i], x[w.j], x[w.k], x[w.l]));
  for (const auto& component : topology.closed_components) {
    double volume = 0;
    for (const Triangle& t : component) volume += signed_volume(x[t[0]], x[t[1]], x[t[2]]);
    q.volumes.push_back(volume);
  }
  return q;
}

void copy_in_place(const ShellQuantities& from, ShellQuantities& to) {
  std::copy(from.lengths.begin(), from.lengths.end(), to.lengths.begin());
  std::copy(from.angles.begin(), from.angles.end(), to.angles.begin());
  std::copy(from.volumes.begin(), from.volumes.end(), to.volumes.begin());
}

ShellModel::ShellModel(const TriangleMesh& rest, const std::vector<const TriangleMesh*>& examples,
                       const Stiffness& stiffness, bool chain_examples)
    : topology_(build_topology(rest)), rest_(measure_shell(topology_, rest.positions)) {
  const auto& x = rest.positions;
  for (const Edge& e : topology_.edges)
    weights_.stretch.push_back(std::sqrt(stiffness.stretch) / edge_length(x[e.i], x[e.j]));
  for (const Wedge& w : topology_.wedges) {
    const double area =
        triangle_area(x[w.i], x[w.j], x[w.k]) + triangle_area(x[w.j], x[w.i], x[w.l]);
    weights_.bend.push_back(std::sqrt(stiffness.bend) * edge_length(x[w.i], x[w.j]) /
                            std::sqrt(area));
  }
  for (double volume : rest_.volumes)
    weights_.volume.push_back(std::sqrt(stiffness.volume) / std::abs(volume));

  for (const TriangleMesh* example : examples) {
    ShellQuantities delta = measure_shell(topology_, example->positions);
    for (size_t e = 0; e < delta.lengths.size(); ++e) delta.lengths[e] -= rest_.lengths[e];
    const ShellQuantities* previous =
        chain_examples && !example_deltas_.empty() ? &example_deltas_.back() : nullptr;
    for (size_t w = 0; w < delta.angles.size(); ++w) {
      const double from = previous ? rest_.angles[w] + previous->angles[w] : rest_.angles[w];
      const double base = previous ? previous->angles[w] : 0.0;
      delta.angles[w] = base + wrap_angle(delta.angles[w] - from);
    }
    for (size_t c = 0; c < delta.volumes.size(); ++c) delta.volumes[c] -= rest_.volumes[c];
    example_deltas_.push_back(std::move(delta));
  }
}

ShellQuantities ShellModel::targets(const std::vector<double>& alpha) const {
  ShellQuantities q = rest_;
  for (size_t i = 0; i < example_deltas_.size(); ++i) {
    const double a = alpha.at(i);
    const ShellQuantities& d = example_deltas_[i];
    for (size_t e = 0; e < q.lengths.size(); ++e) q.lengths[e] += a * d.lengths[e];
    for (size_t w = 0; w < q.angles.size(); ++w) q.angles[w] += a * d.angles[w];
    for (size_t c = 0; c < q.volumes.size(); ++c) q.volumes[c] += a * d.volumes[c];
  }
  return q;
}

EnergyTerms shell_energy(const ShellModel& model, const ShellQuantities& targets,
                         const std::vector<Vec3>& positions) {
  const ShellQuantities q = measure_shell(model.topology(), positions);
  const ShellWeights& w = model.weights();
  auto half_square = [](double r) { return 0.5 * r * r; };
  EnergyTerms terms;
  for (size_t e = 0; e < q.lengths.size(); ++e)
    terms.stretch += half_square(w.stretch[e] * (q.lengths[e] - targets.lengths[e]));
  for (size_t i = 0; i < q.angles.size(); ++i)
    terms.bend += half_square(w.bend[i] * wrap_angle(q.angles[i] - targets.angles[i]));
  for (size_t c = 0; c < q.volumes.size(); ++c)
    terms.volume += half_square(w.volume[c] * (q.volumes[c] - targets.volumes[c]));
  return terms;
}

}  // namespace shellmorph
