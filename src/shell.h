// The discrete shell of a triangle mesh (DESIGN.md §2): its elements (edges,
// wedges, closed components), their intrinsic quantities, the weights taken
// from the rest shape and the targets the solver matches.
#pragma once

#include "mesh.h"

#include <vector>

namespace shellmorph {

//! An edge between vertices i < j.
struct Edge {
  int i, j;
};

//! An interior edge with its two triangles: edge (i, j), k opposite in the
//! triangle (i, j, k), l opposite in the triangle (j, i, l).
struct Wedge {
  int i, j, k, l;
};

//! The elements of the shell energy; depends on connectivity only.
struct ShellTopology {
  int vertex_count = 0;
  std::vector<Edge> edges;    //!< every edge once, sorted
  std::vector<Wedge> wedges;  //!< every interior edge once, sorted by edge
  //! Triangles of each closed connected component (those that get a volume
  //! term); components with a boundary are not listed.
  std::vector<std::vector<Triangle>> closed_components;
  int open_component_count = 0;  //!< components with a boundary (no volume)
  std::vector<bool> referenced;  //!< vertex lies on at least one triangle
};

//! Builds edges, wedges and components.
//! \pre the mesh is manifold and consistently oriented (validate_mesh).
ShellTopology build_topology(const TriangleMesh& mesh);

//! Edge lengths, dihedral angles and component volumes of one shape.
struct ShellQuantities {
  std::vector<double> lengths;  //!< per edge
  std::vector<double> angles;   //!< per wedge, in (-pi, pi]
  std::vector<double> volumes;  //!< per closed component
};

ShellQuantities measure_shell(const ShellTopology& topology, const std::vector<Vec3>& positions);

//! Copies `from` into `to` element by element, keeping `to`'s storage (cost
//! blocks point into it). \pre both have the same sizes
void copy_in_place(const ShellQuantities& from, ShellQuantities& to);

//! Stiffness of the three terms. Only their ratios shape the result; the
//! defaults were chosen by measurement on bent tubes (see the README).
struct Stiffness {
  double stretch = 1.0;    //!< lambda: weight of relative edge-length errors
  double bend = 0.001;     //!< mu: weight of dihedral-angle errors
  double volume = 1000.0;  //!< nu: weight of relative volume errors
};

//! Per-element residual weights w (the energy is 1/2 sum (w * error)^2).
struct ShellWeights {
  std::vector<double> stretch;  //!< sqrt(lambda) / L_e
  std::vector<double> bend;     //!< sqrt(mu) L_e / sqrt(A_e)
  std::vector<double> volume;   //!< sqrt(nu) / |V_c|
};

//! A shell model: a rest shape, example shapes of the same connectivity, and
//! the weights. Targets at example weights alpha are
//! rest + sum_i alpha_i (example_i - rest), with angle differences wrapped
//! into (-pi, pi]; interpolation between A and B is one example, alpha = t.
class ShellModel {
 public:
  //! \param chain_examples  the examples are a sequence: each one's angle
  //!        differences are unwrapped from the example before it rather than
  //!        from the rest, so an angle that passes through +-pi between two
  //!        examples takes the short way between them
  ShellModel(const TriangleMesh& rest, const std::vector<const TriangleMesh*>& examples,
             const Stiffness& stiffness, bool chain_examples = false);

  const ShellTopology& topology() const { return topology_; }
  const ShellWeights& weights() const { return weights_; }
  const ShellQuantities& rest() const { return rest_; }
  int example_count() const { return static_cast<int>(example_deltas_.size()); }
  //! Example i's quantities minus the rest's (angles unwrapped as above):
  //! the derivative of targets() with respect to alpha_i.
  const ShellQuantities& example_delta(int i) const { return example_deltas_.at(i); }

  //! Target quantities at example weights alpha (one per example).
  ShellQuantities targets(const std::vector<double>& alpha) const;

 private:
  ShellTopology topology_;
  ShellWeights weights_;
  ShellQuantities rest_;
  std::vector<ShellQuantities> example_deltas_;  //!< example - rest, angles wrapped
};

//! The three terms of E and their sum, each with its 1/2.
struct EnergyTerms {
  double stretch = 0, bend = 0, volume = 0;
  double total() const { return stretch + bend + volume; }
};

EnergyTerms shell_energy(const ShellModel& model, const ShellQuantities& targets,
                         const std::vector<Vec3>& positions);

}  // namespace shellmorph
