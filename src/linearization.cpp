#include "linearization.h"

#include "cost_functions.h"
#include "errors.h"
#include "parallel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>

namespace shellmorph {
namespace {

const double kInfinity = std::numeric_limits<double>::infinity();

//! An edge or wedge block with its place in the sparsity pattern; its weight
//! and target are kept apart (ShellLinearization::Impl::block_weight).
struct LocalBlock {
  int size = 0;                   //!< vertices: 2 (edge) or 4 (wedge)
  std::array<int, 4> vertices{};  //!< mesh vertex numbers
  std::array<int, 4> unknown{};   //!< block column of each vertex, -1 when fixed
  bool edge = false;              //!< an edge-length block (vertices i, j)
  int element = 0;                //!< its edge's or wedge's number in the model's topology
};

//! A volume block: touches every vertex of its component.
struct VolumeBlock {
  std::unique_ptr<ceres::CostFunction> cost;
  std::vector<int> vertices;
  std::vector<double> jacobian;  //!< 3 per vertex
};

//! What one block adds somewhere: its number and which slot.
struct Contribution {
  int block;
  int part;
};

//! The 3x3 block of J^T J that one pair of a block's free vertices adds, in
//! the column of the slot `col`, whose unknown number is the larger; packed
//! (12 bytes), so that assembling reads these in order and the Jacobians
//! but not the blocks. Measured on the camel of bench/scale.sh: an assembly
//! took 1.8 ms on two threads (2.7 on one) instead of 3.9 (7.2) when each
//! term was a block number and the number of a pair kept in the block.
struct HessianTerm {
  int block;
  int rank3;               //!< 3 x the row block's position among the column's row blocks
  unsigned char row, col;  //!< the two slots
  bool edge;               //!< an edge block, which may add a second-order term
};

//! Contributions grouped by destination, each group in block order.
struct Gather {
  std::vector<int> start;  //!< destination d's are entries[start[d] .. start[d+1])
  std::vector<Contribution> entries;
};

// The part of an edge block's r d2r/dx2 that is positive semidefinite, as its
// coefficient c: for r = w (l - l*), d2r/dx_i2 = w (I - n n^T) / l (n the
// unit edge vector, the same block with the other sign across the edge), so
// r d2r = w^2 (l - l*) / l (I - n n^T). It is positive where the edge is
// stretched and is then kept; a compressed edge's (negative: it softens the
// shell towards buckling) is left out, so the matrix stays J^T J plus a
// positive semidefinite part and Cholesky needs no safeguard. The wedge
// blocks' second-order terms are left out too. `jacobian` is either vertex's
// row, w n (j) or -w n (i), `of_j` which one.
double edge_curvature(const Vec3& xi, const Vec3& xj, double residual, const double* jacobian,
                      bool of_j) {
  const Vec3 d = xj - xi;
  const double l = d.norm();
  const double w = (of_j ? 1.0 : -1.0) * Eigen::Map<const Vec3>(jacobian).dot(d) / l;
  const double c = residual * w / l;
  return std::isfinite(c) && c > 0 ? c : 0.0;
}

// Numbers the free vertices breadth first over the mesh's edges (each
// component from its lowest-numbered vertex, neighbours in increasing
// order), so that a block's vertices get nearby columns whatever the mesh's
// own vertex order. Returns the column count; unknown_of gets each vertex's
// column, or -1 for a fixed one.
int number_columns(const ShellTopology& topology, const std::vector<bool>& fixed,
                   std::vector<int>& unknown_of) {
  const int n = topology.vertex_count;
  std::vector<int> start(n + 1, 0), neighbours(2 * topology.edges.size());
  for (const Edge& e : topology.edges) {
    ++start[e.i + 1];
    ++start[e.j + 1];
  }
  for (int v = 0; v < n; ++v) start[v + 1] += start[v];
  std::vector<int> next(start.begin(), start.end() - 1);
  for (const Edge& e : topology.edges) {
    neighbours[next[e.i]++] = e.j;
    neighbours[next[e.j]++] = e.i;
  }
  for (int v = 0; v < n; ++v)
    std::sort(neighbours.begin() + start[v], neighbours.begin() + start[v + 1]);
  unknown_of.assign(n, -1);
  std::vector<char> queued(n, 0);
  std::vector<int> queue;
  queue.reserve(n);
  int columns = 0;
  for (int root = 0; root < n; ++root) {
    if (queued[root] || fixed.at(root)) continue;
    queued[root] = 1;
    queue.assign(1, root);
    for (size_t q = 0; q < queue.size(); ++q) {
      const int v = queue[q];
      unknown_of[v] = columns++;
      for (int k = start[v]; k < start[v + 1]; ++k) {
        const int u = neighbours[k];
        if (queued[u] || fixed.at(u)) continue;
        queued[u] = 1;
        queue.push_back(u);
      }
    }
  }
  return columns;
}

// The edges and the wedges each by their lowest column (number_columns),
// blocks of fixed vertices only last, ties in the topology's order: a
// column's blocks then lie near its neighbours' in memory, and the blocks'
// cost functions are created, and so allocated, in that order.
BlockOrder order_by_column(const ShellTopology& topology, const std::vector<int>& unknown_of) {
  auto sorted = [&](size_t count, auto lowest_column) {
    std::vector<int> key(count), order(count);
    for (size_t k = 0; k < count; ++k) {
      key[k] = lowest_column(k);
      order[k] = static_cast<int>(k);
    }
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
    return order;
  };
  auto lowest = [&](std::initializer_list<int> vertices) {
    int column = std::numeric_limits<int>::max();
    for (int v : vertices)
      if (unknown_of[v] >= 0) column = std::min(column, unknown_of[v]);
    return column;
  };
  BlockOrder order;
  order.edges = sorted(topology.edges.size(), [&](size_t k) {
    const Edge& e = topology.edges[k];
    return lowest({e.i, e.j});
  });
  order.wedges = sorted(topology.wedges.size(), [&](size_t k) {
    const Wedge& w = topology.wedges[k];
    return lowest({w.i, w.j, w.k, w.l});
  });
  return order;
}

}  // namespace

struct ShellLinearization::Impl {
  Impl(const ShellModel& model, const std::vector<bool>& fixed, int threads);
  void build_pattern();
  //! block_target from the lengths and angles of `q`.
  void copy_targets(const ShellQuantities& q);
  void build_gathers();
  bool evaluate_blocks(const std::vector<Vec3>& x, bool with_jacobians);
  //! Evaluates local blocks [begin, end) (evaluate_blocks' thread body).
  void evaluate_range(const std::vector<Vec3>& x, bool with_jacobians, int begin, int end);
  double sum_local_energy() const;
  double add_volumes(const std::vector<Vec3>& x, Eigen::VectorXd* gradient,
                     Eigen::MatrixXd* volume_rows);
  void assemble_hessian(double* hessian) const;
  //! Also fills hessian_diagonal.
  void assemble_gradient(Eigen::VectorXd& gradient);
  //! For each block column u, on `thread_count` threads: out[k][3u .. 3u+2]
  //! = the sum, in block order, of what add(contribution, its Jacobian row,
  //! sum) adds to sum[3k .. 3k+2] for each of u's blocks. The order is the
  //! same for every thread count. Several outputs share one pass over the
  //! Jacobians.
  template <int Outputs = 1, typename Add>
  void gather_columns(int thread_count, const std::array<double*, Outputs>& out,
                      const Add& add) const {
    parallel_for(columns, thread_count, [&](int begin, int end) {
      for (int u = begin; u < end; ++u) {
        double sum[3 * Outputs] = {};
        for (int e = gradient_gather.start[u]; e < gradient_gather.start[u + 1]; ++e) {
          const Contribution& contribution = gradient_gather.entries[e];
          add(contribution, &jacobians[12 * contribution.block + 3 * contribution.part], sum);
        }
        for (int k = 0; k < Outputs; ++k)
          for (int d = 0; d < 3; ++d) out[k][3 * u + d] = sum[3 * k + d];
      }
    });
  }
  //! Runs body(begin, end) over ranges of the local blocks on up to
  //! `thread_count` threads, each thread taking the same share of the edges
  //! and of the wedges: a wedge (three cross products and an atan2) costs
  //! several edges (a square root), and the edges come first, so contiguous
  //! halves of the blocks left one thread with nearly all the work.
  //! Measured on the camel of bench/scale.sh (58,608 blocks): an energy
  //! evaluation took 3.0 ms on one thread or two that way, and takes
  //! 1.7-1.8 ms on two this way (3.1-3.4 on one); with the Jacobians 2.5-2.6
  //! ms (4.7 on one).
  template <typename Body>
  void for_block_shares(int thread_count, const Body& body) const {
    const int count = static_cast<int>(local.size());
    const int wedge_blocks = count - edge_blocks;
    parallel_for(count, thread_count, [&](int begin, int end) {
      // [begin, end) as a share of [0, count), applied to the edges and to
      // the wedges; consecutive ranges' shares meet, so they cover each once.
      auto share = [count](int first, int size, int at) {
        return first + static_cast<int>(static_cast<long long>(size) * at / count);
      };
      body(share(0, edge_blocks, begin), share(0, edge_blocks, end));
      body(share(edge_blocks, wedge_blocks, begin), share(edge_blocks, wedge_blocks, end));
    });
  }
  void build_weight_columns(const ShellModel& model);
  void assemble_weights(const Eigen::MatrixXd& volume_rows, WeightLinearization& out) const;

  int threads;
  std::vector<int> unknown_of;  //!< vertex -> block column, -1 when fixed
  int columns = 0;              //!< free vertices
  //! The volume blocks read its volumes, which set_targets() keeps current;
  //! its lengths and angles stay the rest shape's, only read to make the
  //! blocks (block_target holds the current ones).
  ShellQuantities targets;
  std::vector<LocalBlock> local;
  //! Per local block, packed in block order for evaluate_range(): its weight
  //! and its target, which set_targets() copies in. The residuals
  //! are evaluated from these by the cost functions' own code
  //! (cost_functions.h), not through each block's Ceres cost function (an
  //! allocation of its own, reading its target from `targets` in the
  //! topology's order): on the camel of bench/scale.sh an energy evaluation
  //! took 1.83-1.85 instead of 2.25-2.29 ms on one thread (1.03-1.10 instead
  //! of 1.24-1.41 on two), a linearization 3.7-3.8 instead of 4.4-4.7 (2.2-2.5
  //! instead of 2.4-2.8); bench_scale's evaluation time a frame fell from
  //! 0.028-0.033 to 0.024 s.
  std::vector<double> block_weight, block_target;
  //! Per local block, for a wedge: the cosine and sine of its target angle
  //! (angle_from), recomputed only where the target changed (an energy
  //! evaluation for each first guess of a frame sets the same targets).
  std::vector<std::array<double, 2>> target_cosine_sine;
  std::vector<VolumeBlock> volumes;
  std::vector<double> residuals;  //!< per local block, from the last evaluation
  std::vector<double> jacobians;  //!< 12 per local block
  std::vector<char> evaluated;    //!< per local block: Evaluate succeeded
  //! Per local block: the coefficient c of its second-order term
  //! c (I - n n^T) (edge_curvature), 0 for wedges and compressed edges;
  //! computed only while second_order is on.
  std::vector<double> curvature;
  //! The last linearization's diagonal of J^T J (with the curvature terms
  //! when on), made with the gradient.
  std::vector<double> hessian_diagonal;
  bool second_order = false;             //!< add the curvature terms to J^T J
  std::vector<double> volume_residuals;  //!< per volume block, from the last evaluation
  //! Per local block, for multiply(): J_b p, and for a stretched edge k P
  //! (p_j - p_i), P = I - n n^T (the second-order term's part of the product).
  std::vector<double> block_products;
  //! Per local block, its slots' block columns (-1: fixed or no such
  //! slot), packed for multiply(); the edge blocks come first.
  std::vector<std::array<int, 4>> block_columns;
  int edge_blocks = 0;

  //! J_alpha: column i is dr/dalpha_i = -w delta_i, per local block
  //! (local_weight_columns[i]) and per volume block (volume_weight_columns[i]).
  std::vector<std::vector<double>> local_weight_columns, volume_weight_columns;
  Eigen::MatrixXd weight_gram;

  std::vector<int> column_start, row_index, diagonal;
  //! Per block column b, its terms hessian_terms[hessian_start[b] ..
  //! hessian_start[b + 1]), in block order.
  std::vector<int> hessian_start;
  std::vector<HessianTerm> hessian_terms;
  Gather gradient_gather;  //!< per block column: (block, slot)
};

ShellLinearization::Impl::Impl(const ShellModel& model, const std::vector<bool>& fixed,
                               int thread_count)
    : threads(std::max(1, thread_count)), targets(model.rest()) {
  columns = number_columns(model.topology(), fixed, unknown_of);
  const BlockOrder order = order_by_column(model.topology(), unknown_of);
  make_cost_blocks(
      model, targets,
      [&](ceres::CostFunction* cost, const std::vector<int>& vertices, BlockKind kind) {
        if (kind == BlockKind::volume) {
          VolumeBlock block;
          block.cost.reset(cost);
          block.vertices = vertices;
          block.jacobian.resize(3 * vertices.size());
          volumes.push_back(std::move(block));
          return;
        }
        delete cost;  // evaluated from block_weight and block_target instead
        LocalBlock block;
        block.size = static_cast<int>(vertices.size());
        block.edge = kind == BlockKind::edge;
        const size_t k = local.size();  // edges first, then wedges (make_cost_blocks)
        block.element = block.edge ? order.edges[k] : order.wedges[k - order.edges.size()];
        std::copy(vertices.begin(), vertices.end(), block.vertices.begin());
        local.push_back(std::move(block));
      },
      order);
  for (LocalBlock& block : local)
    for (int s = 0; s < block.size; ++s) block.unknown[s] = unknown_of[block.vertices[s]];
  const ShellWeights& weights = model.weights();
  block_weight.resize(local.size());
  for (size_t b = 0; b < local.size(); ++b)
    block_weight[b] =
        local[b].edge ? weights.stretch[local[b].element] : weights.bend[local[b].element];
  copy_targets(targets);
  block_columns.assign(local.size(), {-1, -1, -1, -1});
  for (size_t b = 0; b < local.size(); ++b)
    std::copy(local[b].unknown.begin(), local[b].unknown.begin() + local[b].size,
              block_columns[b].begin());
  while (edge_blocks < static_cast<int>(local.size()) && local[edge_blocks].edge) ++edge_blocks;
  if (std::any_of(local.begin() + edge_blocks, local.end(),
                  [](const LocalBlock& block) { return block.edge; }))
    throw SolverError("internal: the edge blocks do not come first (make_cost_blocks)");
  residuals.resize(local.size());
  block_products.resize(4 * local.size());
  curvature.assign(local.size(), 0.0);
  jacobians.resize(12 * local.size());
  evaluated.resize(local.size());
  volume_residuals.assign(volumes.size(), 0.0);
  build_pattern();
  build_gathers();
  build_weight_columns(model);
}

// Every block's residual is w (q(x) - q*) and the targets are
// rest + sum_i alpha_i delta_i, so dr/dalpha_i = -w delta_i.
void ShellLinearization::Impl::build_weight_columns(const ShellModel& model) {
  const ShellWeights& w = model.weights();
  const int k = model.example_count();
  local_weight_columns.assign(k, std::vector<double>(local.size()));
  volume_weight_columns.assign(k, std::vector<double>(volumes.size()));
  for (int i = 0; i < k; ++i) {
    const ShellQuantities& delta = model.example_delta(i);
    for (size_t b = 0; b < local.size(); ++b) {
      const int e = local[b].element;
      local_weight_columns[i][b] =
          local[b].edge ? -w.stretch[e] * delta.lengths[e] : -w.bend[e] * delta.angles[e];
    }
    for (size_t c = 0; c < volumes.size(); ++c)
      volume_weight_columns[i][c] = -w.volume[c] * delta.volumes[c];
  }
  weight_gram.resize(k, k);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      double sum = 0;
      for (size_t b = 0; b < local.size(); ++b)
        sum += local_weight_columns[i][b] * local_weight_columns[j][b];
      for (size_t c = 0; c < volumes.size(); ++c)
        sum += volume_weight_columns[i][c] * volume_weight_columns[j][c];
      weight_gram(i, j) = sum;
    }
}

// J_x^T J_alpha gathered per column like the gradient (J_x^T r), with the
// weight columns in place of the residuals; J_alpha^T r in block order.
void ShellLinearization::Impl::assemble_weights(const Eigen::MatrixXd& volume_rows,
                                                WeightLinearization& out) const {
  const int k = static_cast<int>(local_weight_columns.size());
  out.cross.resize(3 * columns, k);
  out.gradient.resize(k);
  for (int i = 0; i < k; ++i) {
    const std::vector<double>& a = local_weight_columns[i];
    gather_columns(threads, {out.cross.col(i).data()},
                   [&](const Contribution& contribution, const double* j, double* sum) {
                     for (int d = 0; d < 3; ++d) sum[d] += a[contribution.block] * j[d];
                   });
    double g = 0;
    for (size_t b = 0; b < local.size(); ++b) g += a[b] * residuals[b];
    for (size_t c = 0; c < volumes.size(); ++c) {
      out.cross.col(i) += volume_weight_columns[i][c] * volume_rows.col(c);
      g += volume_weight_columns[i][c] * volume_residuals[c];
    }
    out.gradient[i] = g;
  }
}

// The pattern holds, for each block column b, the 3x3 blocks of the rows
// a <= b that share an edge or wedge with b: the upper triangle of J^T J.
void ShellLinearization::Impl::build_pattern() {
  std::vector<std::vector<int>> rows_of(columns);
  for (int b = 0; b < columns; ++b) rows_of[b].push_back(b);
  for (const LocalBlock& block : local)
    for (int p = 0; p < block.size; ++p)
      for (int q = 0; q < block.size; ++q)
        if (block.unknown[p] >= 0 && block.unknown[q] > block.unknown[p])
          rows_of[block.unknown[q]].push_back(block.unknown[p]);
  const int unknowns = 3 * columns;
  column_start.assign(unknowns + 1, 0);
  diagonal.assign(unknowns, 0);
  for (auto& rows : rows_of) {
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  }
  for (int b = 0; b < columns; ++b) {
    for (int c = 0; c < 3; ++c) {
      column_start[3 * b + c] = static_cast<int>(row_index.size());
      for (int a : rows_of[b]) {
        const int last_row = a == b ? c : 2;  // upper triangle of the diagonal block
        for (int r = 0; r <= last_row; ++r) row_index.push_back(3 * a + r);
      }
      diagonal[3 * b + c] = static_cast<int>(row_index.size()) - 1;
    }
  }
  column_start[unknowns] = static_cast<int>(row_index.size());

  // Each block's pairs (row slot p, column slot q) with unknowns a <= b, by
  // column b, in block order: the sums are then taken in the same order
  // whatever the thread count.
  auto for_each_pair = [&](auto visit) {
    for (size_t k = 0; k < local.size(); ++k) {
      const LocalBlock& block = local[k];
      for (int p = 0; p < block.size; ++p)
        for (int q = 0; q < block.size; ++q) {
          const int a = block.unknown[p], b = block.unknown[q];
          if (a >= 0 && b >= 0 && (a < b || (a == b && p == q))) visit(k, p, q, a, b);
        }
    }
  };
  hessian_start.assign(columns + 1, 0);
  for_each_pair([&](size_t, int, int, int, int b) { ++hessian_start[b + 1]; });
  for (int b = 0; b < columns; ++b) hessian_start[b + 1] += hessian_start[b];
  hessian_terms.resize(hessian_start[columns]);
  std::vector<int> next(hessian_start.begin(), hessian_start.end() - 1);
  for_each_pair([&](size_t k, int p, int q, int a, int b) {
    const auto& rows = rows_of[b];
    const int rank = static_cast<int>(std::lower_bound(rows.begin(), rows.end(), a) - rows.begin());
    hessian_terms[next[b]++] = {static_cast<int>(k), 3 * rank, static_cast<unsigned char>(p),
                                static_cast<unsigned char>(q), local[k].edge};
  });
}

// Contributions sorted by destination column, stable in block order, so that
// every sum is taken in the same order whatever the thread count.
void ShellLinearization::Impl::build_gathers() {
  auto build = [&](Gather& gather, auto for_each_part) {
    gather.start.assign(columns + 1, 0);
    for (size_t b = 0; b < local.size(); ++b)
      for_each_part(local[b], [&](int column, int) { ++gather.start[column + 1]; });
    for (int c = 0; c < columns; ++c) gather.start[c + 1] += gather.start[c];
    gather.entries.resize(gather.start[columns]);
    std::vector<int> next(gather.start.begin(), gather.start.end() - 1);
    for (size_t b = 0; b < local.size(); ++b)
      for_each_part(local[b], [&](int column, int part) {
        gather.entries[next[column]++] = {static_cast<int>(b), part};
      });
  };
  build(gradient_gather, [](const LocalBlock& block, auto add) {
    for (int s = 0; s < block.size; ++s)
      if (block.unknown[s] >= 0) add(block.unknown[s], s);
  });
}

bool ShellLinearization::Impl::evaluate_blocks(const std::vector<Vec3>& x, bool with_jacobians) {
  for_block_shares(threads,
                   [&](int begin, int end) { evaluate_range(x, with_jacobians, begin, end); });
  return std::all_of(evaluated.begin(), evaluated.end(), [](char ok) { return ok != 0; });
}

void ShellLinearization::Impl::evaluate_range(const std::vector<Vec3>& x, bool with_jacobians,
                                              int begin, int end) {
  double* jacobian_slots[4];
  for (int b = begin; b < end; ++b) {
    const LocalBlock& block = local[b];
    double* jacobian = &jacobians[12 * b];
    for (int s = 0; s < block.size; ++s)
      jacobian_slots[s] = block.unknown[s] >= 0 ? jacobian + 3 * s : nullptr;
    const std::array<int, 4>& v = block.vertices;
    evaluated[b] =
        block.edge ? edge_length_residual(x[v[0]], x[v[1]], block_weight[b], block_target[b],
                                          with_jacobians, residuals[b], jacobian_slots[0],
                                          jacobian_slots[1])
                   : dihedral_angle_residual(x[v[0]], x[v[1]], x[v[2]], x[v[3]], block_weight[b],
                                             target_cosine_sine[b][0], target_cosine_sine[b][1],
                                             with_jacobians, residuals[b], jacobian_slots);
    if (with_jacobians && second_order && block.edge &&
        (block.unknown[0] >= 0 || block.unknown[1] >= 0))
      curvature[b] =
          edge_curvature(x[block.vertices[0]], x[block.vertices[1]], residuals[b],
                         block.unknown[1] >= 0 ? jacobian + 3 : jacobian, block.unknown[1] >= 0);
  }
}

double ShellLinearization::Impl::sum_local_energy() const {
  double energy = 0;
  for (double r : residuals) energy += 0.5 * r * r;
  return energy;
}

// Adds the volume blocks' energy; with outputs, also their rows of J and
// their part of the gradient.
double ShellLinearization::Impl::add_volumes(const std::vector<Vec3>& x, Eigen::VectorXd* gradient,
                                             Eigen::MatrixXd* volume_rows) {
  double energy = 0;
  std::vector<const double*> parameters;
  std::vector<double*> jacobian_slots;
  for (size_t c = 0; c < volumes.size(); ++c) {
    VolumeBlock& block = volumes[c];
    parameters.resize(block.vertices.size());
    jacobian_slots.resize(block.vertices.size());
    for (size_t s = 0; s < block.vertices.size(); ++s) {
      parameters[s] = x[block.vertices[s]].data();
      jacobian_slots[s] = unknown_of[block.vertices[s]] >= 0 ? &block.jacobian[3 * s] : nullptr;
    }
    double& r = volume_residuals[c];
    if (!block.cost->Evaluate(parameters.data(), &r, gradient ? jacobian_slots.data() : nullptr))
      return kInfinity;
    energy += 0.5 * r * r;
    if (gradient == nullptr) continue;
    volume_rows->col(c).setZero();
    for (size_t s = 0; s < block.vertices.size(); ++s) {
      const int u = unknown_of[block.vertices[s]];
      if (u < 0) continue;
      for (int d = 0; d < 3; ++d) {
        (*volume_rows)(3 * u + d, c) = block.jacobian[3 * s + d];
        (*gradient)[3 * u + d] += r * block.jacobian[3 * s + d];
      }
    }
  }
  return energy;
}

void ShellLinearization::Impl::assemble_hessian(double* values) const {
  parallel_for(columns, threads, [&](int begin, int end) {
    for (int b = begin; b < end; ++b) {
      double* const columns_of_b[3] = {values + column_start[3 * b],
                                       values + column_start[3 * b + 1],
                                       values + column_start[3 * b + 2]};
      std::fill(columns_of_b[0], values + column_start[3 * b + 3], 0.0);
      for (int e = hessian_start[b]; e < hessian_start[b + 1]; ++e) {
        const HessianTerm& term = hessian_terms[e];
        const double* jacobian = &jacobians[12 * term.block];
        const double* jr = jacobian + 3 * term.row;
        const double* jc = jacobian + 3 * term.col;
        const bool on_diagonal = term.row == term.col;
        for (int c = 0; c < 3; ++c) {
          double* column = columns_of_b[c] + term.rank3;
          const int last_row = on_diagonal ? c : 2;
          for (int r = 0; r <= last_row; ++r) column[r] += jr[r] * jc[c];
        }
        const double k = second_order && term.edge ? curvature[term.block] : 0.0;
        if (k == 0) continue;
        // k (I - n n^T) on a vertex's own block, -k (I - n n^T) across the
        // edge; n is along either vertex's Jacobian row (+-w n).
        const double sign = on_diagonal ? k : -k;
        const double* n = block_columns[term.block][1] >= 0 ? jacobian + 3 : jacobian;
        const double nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
        for (int c = 0; c < 3; ++c) {
          double* column = columns_of_b[c] + term.rank3;
          const int last_row = on_diagonal ? c : 2;
          for (int r = 0; r <= last_row; ++r)
            column[r] += sign * ((r == c ? 1.0 : 0.0) - n[r] * n[c] / nn);
        }
      }
    }
  });
}

// J^T r and the diagonal of J^T J (with the second-order terms when on) in
// one pass over the Jacobians: a separate pass for the diagonal took 0.013 s
// a frame on the 26k-vertex armadillo.
void ShellLinearization::Impl::assemble_gradient(Eigen::VectorXd& gradient) {
  hessian_diagonal.resize(3 * columns);
  gather_columns<2>(threads, {gradient.data(), hessian_diagonal.data()},
                    [&](const Contribution& contribution, const double* j, double* sum) {
                      const int b = contribution.block;
                      const double r = residuals[b];
                      for (int d = 0; d < 3; ++d) {
                        sum[d] += r * j[d];
                        sum[3 + d] += j[d] * j[d];
                      }
                      const double k = second_order && b < edge_blocks ? curvature[b] : 0.0;
                      if (k == 0) return;
                      const double* jacobian = &jacobians[12 * b];
                      const double* n = block_columns[b][1] >= 0 ? jacobian + 3 : jacobian;
                      const double nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
                      for (int d = 0; d < 3; ++d) sum[3 + d] += k * (1.0 - n[d] * n[d] / nn);
                    });
}

ShellLinearization::ShellLinearization(const ShellModel& model, const std::vector<bool>& fixed,
                                       int threads)
    : impl_(std::make_unique<Impl>(model, fixed, threads)) {}

ShellLinearization::~ShellLinearization() = default;

int ShellLinearization::unknowns() const { return 3 * impl_->columns; }
int ShellLinearization::unknown_of(int vertex) const {
  const int column = impl_->unknown_of[vertex];
  return column < 0 ? -1 : 3 * column;
}
int ShellLinearization::volume_count() const { return static_cast<int>(impl_->volumes.size()); }
const std::vector<int>& ShellLinearization::column_start() const { return impl_->column_start; }
const std::vector<int>& ShellLinearization::row_index() const { return impl_->row_index; }
const std::vector<int>& ShellLinearization::diagonal() const { return impl_->diagonal; }

void ShellLinearization::set_second_order(bool on) { impl_->second_order = on; }
bool ShellLinearization::second_order() const { return impl_->second_order; }

void ShellLinearization::Impl::copy_targets(const ShellQuantities& q) {
  // A new block's target starts as NaN, equal to no angle: its cosine and
  // sine are computed the first time.
  block_target.resize(local.size(), std::numeric_limits<double>::quiet_NaN());
  target_cosine_sine.resize(local.size());
  for (size_t b = 0; b < local.size(); ++b) {
    if (local[b].edge) {
      block_target[b] = q.lengths[local[b].element];
      continue;
    }
    const double angle = q.angles[local[b].element];
    if (block_target[b] == angle) continue;
    block_target[b] = angle;
    target_cosine_sine[b] = {std::cos(angle), std::sin(angle)};
  }
}

void ShellLinearization::set_targets(const ShellQuantities& q) {
  std::copy(q.volumes.begin(), q.volumes.end(), impl_->targets.volumes.begin());
  impl_->copy_targets(q);
}

double ShellLinearization::energy(const std::vector<Vec3>& x) {
  if (!impl_->evaluate_blocks(x, false)) return kInfinity;
  const double energy = impl_->sum_local_energy() + impl_->add_volumes(x, nullptr, nullptr);
  return std::isfinite(energy) ? energy : kInfinity;
}

double ShellLinearization::linearize(const std::vector<Vec3>& x, Eigen::VectorXd& gradient,
                                     Eigen::MatrixXd& volume_rows, WeightLinearization* weights) {
  if (!impl_->evaluate_blocks(x, true)) return kInfinity;
  gradient.resize(unknowns());
  volume_rows.resize(unknowns(), volume_count());
  impl_->assemble_gradient(gradient);
  const double energy = impl_->sum_local_energy() + impl_->add_volumes(x, &gradient, &volume_rows);
  if (!std::isfinite(energy)) return kInfinity;
  if (weights != nullptr) impl_->assemble_weights(volume_rows, *weights);
  return energy;
}

void ShellLinearization::assemble(double* hessian) const { impl_->assemble_hessian(hessian); }

// Two passes, like the gradient: each block's J_b p (and a stretched edge's
// second-order part) first, then each column gathers its blocks'
// contributions in block order. Both passes on the threads from
// kThreadedProductBlocks blocks on, the first with for_block_shares. Two
// threads against one, ms a product: camel (58,608 blocks) 0.80-0.91
// against 0.98-1.01, 10k tube 0.46-0.58 against 0.77, armadillo (156,000)
// 2.1-2.6 against 3.6; but the 2.5k-vertex sphere (15,360) 0.24-0.25
// against 0.16, where starting the threads costs more than they save. With
// the pool's waiting threads (WorkerPool) instead of new ones, two threads
// from 4,000 blocks on were still slower there (bench_evaluation: the 2.5k
// sphere 0.19-0.20 against 0.17 ms, the finger's 12,000 blocks 0.175
// against 0.115).
void ShellLinearization::multiply(const Eigen::VectorXd& p, Eigen::VectorXd& out) {
  constexpr size_t kThreadedProductBlocks = 40000;
  Impl& m = *impl_;
  const int threads = m.local.size() >= kThreadedProductBlocks ? m.threads : 1;
  out.resize(unknowns());
  const bool terms = m.second_order;
  m.for_block_shares(threads, [&](int begin, int end) {
    for (int b = begin; b < end; ++b) {
      const std::array<int, 4>& columns = m.block_columns[b];
      const double* jacobian = &m.jacobians[12 * b];
      double* product = &m.block_products[4 * b];
      double s = 0;
      for (int slot = 0; slot < 4; ++slot) {
        const int u = columns[slot];
        if (u < 0) continue;
        const double* ps = p.data() + 3 * u;
        const double* j = jacobian + 3 * slot;
        s += j[0] * ps[0] + j[1] * ps[1] + j[2] * ps[2];
      }
      product[0] = s;
      if (b >= m.edge_blocks) continue;
      const double k = terms ? m.curvature[b] : 0.0;
      if (k == 0) {
        product[1] = product[2] = product[3] = 0;
        continue;
      }
      // k P (p_j - p_i), P = I - n n^T; a fixed vertex does not move.
      double across[3] = {0, 0, 0};
      for (int slot = 0; slot < 2; ++slot) {
        const int u = columns[slot];
        if (u < 0) continue;
        for (int d = 0; d < 3; ++d) across[d] += (slot == 1 ? 1.0 : -1.0) * p[3 * u + d];
      }
      const double* n = columns[1] >= 0 ? jacobian + 3 : jacobian;
      const double nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
      const double along = (n[0] * across[0] + n[1] * across[1] + n[2] * across[2]) / nn;
      for (int d = 0; d < 3; ++d) product[1 + d] = k * (across[d] - along * n[d]);
    }
  });
  m.gather_columns(threads, {out.data()},
                   [&](const Contribution& contribution, const double* j, double* sum) {
                     const double* product = &m.block_products[4 * contribution.block];
                     for (int d = 0; d < 3; ++d) sum[d] += product[0] * j[d];
                     if (contribution.block < m.edge_blocks) {
                       // +k P (p_j - p_i) at j (slot 1), the negative at i.
                       const double sign = contribution.part == 1 ? 1.0 : -1.0;
                       for (int d = 0; d < 3; ++d) sum[d] += sign * product[1 + d];
                     }
                   });
}

void ShellLinearization::hessian_diagonal(std::vector<double>& out) const {
  out = impl_->hessian_diagonal;
}

const Eigen::MatrixXd& ShellLinearization::weight_gram() const { return impl_->weight_gram; }

}  // namespace shellmorph
