// Example-driven deformation (DESIGN.md §3, Fröhlich & Botsch 2011): a rest
// shape, example poses of the same connectivity, and handles the user drags.
// The shape follows the handles "like the examples": the example weights
// alpha are unknowns solved with the positions, the targets being
// rest + sum_i alpha_i (example_i - rest). Interpolation is the special case
// of one example with alpha fixed to t; both use the same ShellModel and
// FrameSolver.
#pragma once

#include "handles.h"
#include "shell.h"
#include "solver.h"

#include <functional>
#include <vector>

namespace shellmorph {

struct DeformOptions {
  Stiffness stiffness;  //!< lambda, mu, nu
  //! Iteration limit and tolerances per solve. A deformation starts far
  //! from its solution (the handles jump), so it gets more iterations than
  //! an interpolation frame: measured on the sample tube dragged to its 45
  //! degree pose, one solve needs 93; with 30 the step was split into 64
  //! substeps (1863 iterations, 24x the time).
  SolverOptions solver = [] {
    SolverOptions o;
    o.max_iterations = 200;
    return o;
  }();
  //! Fixed example weights, one per example; empty: solved.
  std::vector<double> alpha;
  //! The handles move from their rest positions to their targets in this
  //! many warm-started steps (>= 1), each one solved.
  int steps = 1;
};

//! One step's solve.
struct DeformStep {
  int step = 0;               //!< 1..steps
  double s = 0;               //!< how far the handles have moved, step / steps
  FrameResult solve;          //!< iterations, energies, summed over its solves
  int solves = 0;             //!< 1, or more when the step had to be split
  std::vector<double> alpha;  //!< the weights after the step
};

struct Deformation {
  //! frames[0] is the rest shape; frames[k] the result of step k, so
  //! frames.back() is the deformed shape.
  std::vector<std::vector<Vec3>> frames;
  std::vector<double> alpha;  //!< the weights of the result
  EnergyTerms energy;         //!< of the result against model.targets(alpha)
  std::vector<DeformStep> steps;
  int iterations = 0;      //!< over all solves
  bool converged = false;  //!< every step's last solve converged
};

//! Called after each solved step with its report and positions.
using DeformCallback = std::function<void(const DeformStep&, const std::vector<Vec3>&)>;

//! Deforms `rest` so that each handle's vertex sits at its position, the
//! pins stay at their rest positions, and the rest follows the examples.
//! \param handles  welded vertex numbers of `rest` and their positions
//! \param pins     welded vertex numbers held at rest (not handles)
//! \pre the meshes are validated and share `rest`'s triangles
//! \throw UsageError for bad options (weights count, steps, a vertex both
//!        pinned and a handle, nothing left to solve); SolverError when a step cannot
//!        be solved to finite positions
Deformation deform(const TriangleMesh& rest, const std::vector<const TriangleMesh*>& examples,
                   const std::vector<Handle>& handles, const std::vector<int>& pins,
                   const DeformOptions& options, const DeformCallback& on_step = {});

}  // namespace shellmorph
