#include "rounded_factor.h"

#include "elimination_tree.h"
#include "parallel.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <thread>

namespace shellmorph {
namespace {

// Four doubles, as the compiler's vector extension: four rows at a time in
// both passes (SSE2 pairs or one AVX2 register, the same sums).
typedef double Doubles4 __attribute__((vector_size(32)));
typedef float Floats4 __attribute__((vector_size(16)));

// The factor is read once per solve, a few hundred bytes per column: too
// short a stream for the hardware prefetcher, which left the solves waiting
// on memory. So each group of four columns fetches, as it goes, the bytes of
// the group after next (eight columns on; four was 8 % slower). Measured on
// a synthetic factor of 1,500 supernodes of 20 columns and 180 rows (5.4
// million entries, 21.5 MB): 7.0 ms a solve without, 2.5 to 3.1 ms with.
// The twisted camel's factor (4.4 million entries): 4.1 to 4.5 ms a solve
// with the factor in cache, 2.5 ms with; 4.9 to 5.0 ms on average in a
// 24-frame run, 3.4 to 3.5 ms with. The 26k armadillo's, read from memory:
// 16.0 ms, 12.6 ms with. The address is only a hint (prefetches do not
// fault), so it is computed as an integer: it may lie outside the factor.
__attribute__((always_inline)) inline std::uintptr_t ahead_of(const float* c, int floats) {
  return reinterpret_cast<std::uintptr_t>(c) + static_cast<std::intptr_t>(floats) * 4;
}
__attribute__((always_inline)) inline void prefetch(std::uintptr_t base, int floats) {
  __builtin_prefetch(reinterpret_cast<const void*>(base + static_cast<std::uintptr_t>(floats) * 4));
}

//! The factor's entries c[0..3] in double precision (exactly); by
//! reference: no vector passed or returned by value, whose calling
//! convention would differ between the kernels.
__attribute__((always_inline)) inline void widen(Doubles4& out, const float* c) {
  Floats4 f;
  std::memcpy(&f, c, sizeof f);
  out = __builtin_convertvector(f, Doubles4);
}

//! Rows i .. i+3 of the four columns from c0 on (`height` floats apart),
//! widened.
__attribute__((always_inline)) inline void widen_rows(Doubles4& f0, Doubles4& f1, Doubles4& f2,
                                                      Doubles4& f3, const float* c0, int height,
                                                      int i) {
  widen(f0, c0 + i);
  widen(f1, c0 + height + i);
  widen(f2, c0 + 2 * height + i);
  widen(f3, c0 + 3 * height + i);
}

// L z = y (forward) and L^T x = z (backward) on the permuted vectors y[0..R-1]
// (R = 1 or 2 right-hand sides), in place, for the supernodes begin .. end-1
// (backward: from end-1 down): each supernode's rows are gathered into w,
// solved against its dense block four columns at a time (one pass over w per
// four columns), and scattered back. With two right-hand sides each entry of
// the factor is read once for both, and each vector's sums are the one
// vector's, in the same order. Inlined into the kernels below, which differ
// only in the instructions the compiler may use; none fuses a multiply and an
// add (-ffp-contract=off for this file, CMakeLists.txt), so all round alike.
template <int R>
__attribute__((always_inline)) inline void forward_supernodes(const SupernodalLayout& f,
                                                              const float* const* blocks,
                                                              const double* inverse,
                                                              double* const* y, double* const* w,
                                                              int begin, int end) {
  for (int s = begin; s < end; ++s) {
    const int columns = f.super[s + 1] - f.super[s], height = f.pi[s + 1] - f.pi[s];
    const int* row = f.rows + f.pi[s];
    const float* block = blocks[s];
    const double* d = inverse + f.super[s];
    for (int r = 0; r < R; ++r)
      for (int i = 0; i < height; ++i) w[r][i] = y[r][row[i]];
    int j = 0;
    for (; j + 4 <= columns; j += 4) {
      const float* c0 = block + static_cast<std::size_t>(j) * height;
      const float *c1 = c0 + height, *c2 = c1 + height, *c3 = c2 + height;
      double w0[R], w1[R], w2[R], w3[R];
      for (int r = 0; r < R; ++r) {
        double* x = w[r];
        w0[r] = x[j] * d[j];
        w1[r] = (x[j + 1] - c0[j + 1] * w0[r]) * d[j + 1];
        w2[r] = (x[j + 2] - c0[j + 2] * w0[r] - c1[j + 2] * w1[r]) * d[j + 2];
        w3[r] = (x[j + 3] - c0[j + 3] * w0[r] - c1[j + 3] * w1[r] - c2[j + 3] * w2[r]) * d[j + 3];
        x[j] = w0[r];
        x[j + 1] = w1[r];
        x[j + 2] = w2[r];
        x[j + 3] = w3[r];
      }
      const std::uintptr_t ahead = ahead_of(c0, 8 * height);
      int i = j + 4;
      for (; i + 4 <= height; i += 4) {
        prefetch(ahead, 4 * i);
        Doubles4 f0, f1, f2, f3;
        widen_rows(f0, f1, f2, f3, c0, height, i);
        for (int r = 0; r < R; ++r) {
          const Doubles4 v0 = {w0[r], w0[r], w0[r], w0[r]}, v1 = {w1[r], w1[r], w1[r], w1[r]};
          const Doubles4 v2 = {w2[r], w2[r], w2[r], w2[r]}, v3 = {w3[r], w3[r], w3[r], w3[r]};
          Doubles4 wi;
          std::memcpy(&wi, w[r] + i, sizeof wi);
          wi -= (f0 * v0 + f1 * v1) + (f2 * v2 + f3 * v3);
          std::memcpy(w[r] + i, &wi, sizeof wi);
        }
      }
      for (; i < height; ++i)
        for (int r = 0; r < R; ++r)
          w[r][i] -= (c0[i] * w0[r] + c1[i] * w1[r]) + (c2[i] * w2[r] + c3[i] * w3[r]);
    }
    for (; j < columns; ++j) {
      const float* c = block + static_cast<std::size_t>(j) * height;
      for (int r = 0; r < R; ++r) {
        double* x = w[r];
        const double wj = x[j] * d[j];
        x[j] = wj;
        for (int i = j + 1; i < height; ++i) x[i] -= c[i] * wj;
      }
    }
    for (int r = 0; r < R; ++r)
      for (int i = 0; i < height; ++i) y[r][row[i]] = w[r][i];
  }
}

template <int R>
__attribute__((always_inline)) inline void backward_supernodes(const SupernodalLayout& f,
                                                               const float* const* blocks,
                                                               const double* inverse,
                                                               double* const* y, double* const* w,
                                                               int begin, int end) {
  for (int s = end - 1; s >= begin; --s) {
    const int columns = f.super[s + 1] - f.super[s], height = f.pi[s + 1] - f.pi[s];
    const int* row = f.rows + f.pi[s];
    const float* block = blocks[s];
    const double* d = inverse + f.super[s];
    for (int r = 0; r < R; ++r)
      for (int i = 0; i < height; ++i) w[r][i] = y[r][row[i]];
    int j = columns - 1;
    for (; j >= 3; j -= 4) {  // columns j-3 .. j
      const float* c0 = block + static_cast<std::size_t>(j - 3) * height;
      const float *c1 = c0 + height, *c2 = c1 + height, *c3 = c2 + height;
      // Four lanes per column, added up in a fixed order at the end.
      Doubles4 a0[R], a1[R], a2[R], a3[R];
      for (int r = 0; r < R; ++r) a0[r] = a1[r] = a2[r] = a3[r] = Doubles4{0, 0, 0, 0};
      int i = j + 1;
      const std::uintptr_t ahead = ahead_of(c0, -8 * height);
      for (; i + 4 <= height; i += 4) {
        prefetch(ahead, 4 * i);
        Doubles4 f0, f1, f2, f3;
        widen_rows(f0, f1, f2, f3, c0, height, i);
        for (int r = 0; r < R; ++r) {
          Doubles4 wi;
          std::memcpy(&wi, w[r] + i, sizeof wi);
          a0[r] += f0 * wi;
          a1[r] += f1 * wi;
          a2[r] += f2 * wi;
          a3[r] += f3 * wi;
        }
      }
      for (int r = 0; r < R; ++r) {
        double* x = w[r];
        double s0 = (a0[r][0] + a0[r][1]) + (a0[r][2] + a0[r][3]);
        double s1 = (a1[r][0] + a1[r][1]) + (a1[r][2] + a1[r][3]);
        double s2 = (a2[r][0] + a2[r][1]) + (a2[r][2] + a2[r][3]);
        double s3 = (a3[r][0] + a3[r][1]) + (a3[r][2] + a3[r][3]);
        for (int k = i; k < height; ++k) {
          const double wk = x[k];
          s0 += c0[k] * wk;
          s1 += c1[k] * wk;
          s2 += c2[k] * wk;
          s3 += c3[k] * wk;
        }
        const double x3 = (x[j] - s3) * d[j];
        const double x2 = (x[j - 1] - s2 - c2[j] * x3) * d[j - 1];
        const double x1 = (x[j - 2] - s1 - c1[j] * x3 - c1[j - 1] * x2) * d[j - 2];
        const double x0 = (x[j - 3] - s0 - c0[j] * x3 - c0[j - 1] * x2 - c0[j - 2] * x1) * d[j - 3];
        x[j] = x3;
        x[j - 1] = x2;
        x[j - 2] = x1;
        x[j - 3] = x0;
      }
    }
    for (; j >= 0; --j) {  // the first columns % 4, one at a time, in four lanes too
      const float* c = block + static_cast<std::size_t>(j) * height;
      Doubles4 a[R];
      for (int r = 0; r < R; ++r) a[r] = Doubles4{0, 0, 0, 0};
      int i = j + 1;
      for (; i + 4 <= height; i += 4) {
        Doubles4 fi;
        widen(fi, c + i);
        for (int r = 0; r < R; ++r) {
          Doubles4 wi;
          std::memcpy(&wi, w[r] + i, sizeof wi);
          a[r] += fi * wi;
        }
      }
      for (int r = 0; r < R; ++r) {
        double* x = w[r];
        double sum = (a[r][0] + a[r][1]) + (a[r][2] + a[r][3]);
        for (int k = i; k < height; ++k) sum += c[k] * x[k];
        x[j] = (x[j] - sum) * d[j];
      }
    }
    for (int r = 0; r < R; ++r)
      for (int k = 0; k < columns; ++k) y[r][row[k]] = w[r][k];
  }
}

// One kernel per pass, processor and count of right-hand sides.
#define SHELLMORPH_ROUNDED_PASSES(suffix, attributes)                                          \
  template <int R>                                                                             \
  attributes void forward_##suffix(const SupernodalLayout& f, const float* const* blocks,      \
                                   const double* inverse, double* const* y, double* const* w,  \
                                   int begin, int end) {                                       \
    forward_supernodes<R>(f, blocks, inverse, y, w, begin, end);                               \
  }                                                                                            \
  template <int R>                                                                             \
  attributes void backward_##suffix(const SupernodalLayout& f, const float* const* blocks,     \
                                    const double* inverse, double* const* y, double* const* w, \
                                    int begin, int end) {                                      \
    backward_supernodes<R>(f, blocks, inverse, y, w, begin, end);                              \
  }

SHELLMORPH_ROUNDED_PASSES(portable, )

#if defined(__x86_64__) && defined(__GNUC__)
// Measured on the twisted camel's factor (9,770 vertices, 4.4 million
// entries, 1,752 supernodes), every solve of one run of 24 frames against
// CHOLMOD's double-precision solve of the same right-hand side: 0.43 of its
// time (median of 277; 0.415 to 0.441 between the quartiles; 0.63 before
// the prefetching). On the 100k-vertex tube's, 0.53 (median of 102).
SHELLMORPH_ROUNDED_PASSES(avx2, __attribute__((target("avx2"))))
#define SHELLMORPH_HAVE_AVX2_KERNEL 1
#endif

template <int R>
using Pass = void (*)(const SupernodalLayout&, const float* const*, const double*, double* const*,
                      double* const*, int, int);

}  // namespace

bool RoundedFactor::avx2_supported() {
#ifdef SHELLMORPH_HAVE_AVX2_KERNEL
  static const bool supported = __builtin_cpu_supports("avx2");
  return supported;
#else
  return false;
#endif
}

namespace {

// Chunk by chunk through a buffer (memcpy, so the compiler sees the two
// types share the bytes): chunk c's floats land on bytes that chunks up to c
// held, already read. The second half of the doubles' bytes stays as it is,
// resident but unused, so the rounded factor costs no memory beyond the
// factor's: the peak is the factorization's. Rounded into a copy of its own,
// the 100k-vertex tube of bench/scale.sh (1.2e8 factor entries) peaked at
// 2,034 MiB instead of 1,578, the 200k one at 4,313 instead of 3,320.
// Handing the unused half back to the system (madvise) would not lower that
// peak, and the next factorization would fault it in again (on the 100k
// tube 0.38 s more system time a factorization).
void round_in_place(double* values, std::size_t count) {
  constexpr std::size_t kChunk = 1024;
  double in[kChunk];
  float out[kChunk];
  auto* bytes = reinterpret_cast<unsigned char*>(values);
  for (std::size_t first = 0; first < count; first += kChunk) {
    const std::size_t n = std::min(kChunk, count - first);
    std::memcpy(in, bytes + first * sizeof(double), n * sizeof(double));
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(in[i]);
    std::memcpy(bytes + first * sizeof(float), out, n * sizeof(float));
  }
}

}  // namespace

void RoundedFactor::round(const SupernodalLayout& layout, double* values, std::size_t count,
                          int threads) {
  const bool new_layout = layout.super != layout_.super ||
                          layout.supernodes != layout_.supernodes || layout.pi != layout_.pi ||
                          layout.rows != layout_.rows || layout.size != layout_.size;
  layout_ = layout;
  if (new_layout) split();
  // On two threads, in two parts, each in place: the supernodes before
  // `middle` (the first to start past half the entries) into the first half
  // of the bytes they held, the rest into the first half of theirs. The
  // parts' bytes are apart, and every entry rounds alike, so the solves read
  // the same floats, from other places. Measured on 5.3 million entries (the
  // twisted camel's factor), six times each: 7.3 to 8.2 ms on one thread
  // (1.4 ns an entry), 4.2 to 5.0 on two (once 8.4).
  int middle = layout.supernodes;
  if (threads > 1 && count >= kSplitRounding && layout.supernodes > 1)
    middle = std::clamp(static_cast<int>(std::upper_bound(layout.px, layout.px + layout.supernodes,
                                                          static_cast<long>(count / 2)) -
                                         layout.px),
                        1, layout.supernodes - 1);
  const std::size_t second = middle < layout.supernodes ? layout.px[middle] : count;
  run_side_by_side(
      second < count, [&] { round_in_place(values, second); },
      [&] { round_in_place(values + second, count - second); });
  values_ = reinterpret_cast<const float*>(values);
  blocks_.resize(layout.supernodes);
  for (int s = 0; s < layout.supernodes; ++s)
    blocks_[s] = values_ + layout.px[s] + (s < middle ? 0 : second);
  inverse_diagonal_.resize(layout.size);
  for (int s = 0; s < layout.supernodes; ++s) {
    const int height = layout.pi[s + 1] - layout.pi[s];
    for (int k = layout.super[s]; k < layout.super[s + 1]; ++k) {
      const int j = k - layout.super[s];
      inverse_diagonal_[k] =
          1.0 / static_cast<double>(blocks_[s][static_cast<std::size_t>(j) * height + j]);
    }
  }
}

// Two groups of whole subtrees, solved side by side, weighed by their
// entries: a solve reads each entry once a pass.
void RoundedFactor::split() {
  const SupernodalLayout& f = layout_;
  std::vector<double> entries(f.supernodes);
  for (int s = 0; s < f.supernodes; ++s)
    entries[s] = static_cast<double>(f.super[s + 1] - f.super[s]) * (f.pi[s + 1] - f.pi[s]);
  split_ = split_elimination_tree(f, entries);
}

Eigen::VectorXd RoundedFactor::solve(const Eigen::VectorXd& rhs, int threads, Kernel kernel) {
  Eigen::VectorXd x(rhs.size());
  const double* in = rhs.data();
  double* out = x.data();
  solve_batch<1>(&in, &out, threads, kernel);
  return x;
}

Eigen::MatrixXd RoundedFactor::solve_columns(const Eigen::MatrixXd& rhs, int threads,
                                             Kernel kernel) {
  Eigen::MatrixXd x(rhs.rows(), rhs.cols());
  Eigen::Index c = 0;
  for (; c + 2 <= rhs.cols(); c += 2) {
    const double* in[2] = {rhs.col(c).data(), rhs.col(c + 1).data()};
    double* out[2] = {x.col(c).data(), x.col(c + 1).data()};
    solve_batch<2>(in, out, threads, kernel);
  }
  if (c < rhs.cols()) {
    const double* in = rhs.col(c).data();
    double* out = x.col(c).data();
    solve_batch<1>(&in, &out, threads, kernel);
  }
  return x;
}

template <int R>
void RoundedFactor::solve_batch(const double* const* rhs, double* const* x, int threads,
                                Kernel kernel) {
  const SupernodalLayout& f = layout_;
  const int n = f.size;
  // Per right-hand side r: its permuted vector y[r], group 1's copy of it
  // side[r], and work space for each group.
  permuted_.resize(static_cast<std::size_t>(R) * n);
  side_.resize(static_cast<std::size_t>(R) * n);
  work_.resize(static_cast<std::size_t>(R) * n);
  side_work_.resize(static_cast<std::size_t>(R) * n);
  double *y[R], *side[R], *work[R], *side_work[R];
  for (int r = 0; r < R; ++r) {
    y[r] = permuted_.data() + static_cast<std::size_t>(r) * n;
    side[r] = side_.data() + static_cast<std::size_t>(r) * n;
    work[r] = work_.data() + static_cast<std::size_t>(r) * n;
    side_work[r] = side_work_.data() + static_cast<std::size_t>(r) * n;
    for (int k = 0; k < n; ++k) y[r][k] = rhs[r][f.perm[k]];
  }
  Pass<R> forward = forward_portable<R>, backward = backward_portable<R>;
#ifdef SHELLMORPH_HAVE_AVX2_KERNEL
  if (kernel != Kernel::portable && avx2_supported()) {
    forward = forward_avx2<R>;
    backward = backward_avx2<R>;
  }
#endif
  (void)kernel;
  const float* const* values = blocks_.data();
  const double* inverse = inverse_diagonal_.data();
  // Group 1 works on its own copy of y, whose top rows start at 0 as they do
  // in y: each group's updates of the top rows are summed apart and added to
  // them in a fixed order, so the bits do not depend on the thread count.
  held_.clear();
  for (int r = 0; r < R; ++r)
    for (int s : split_.top)
      for (int k = f.super[s]; k < f.super[s + 1]; ++k) {
        held_.push_back(y[r][k]);
        y[r][k] = 0;
      }
  for (int r = 0; r < R; ++r) std::copy(y[r], y[r] + n, side[r]);
  auto pass = [&](Pass<R> run, int g, double* const* vectors, double* const* w) {
    for (const auto& [begin, end] : split_.groups[g])
      run(f, values, inverse, vectors, w, begin, end);
  };
  // Between the groups' passes: their updates of the top rows added up, the
  // top solved forward and then backward.
  auto middle = [&] {
    std::size_t i = 0;
    for (int r = 0; r < R; ++r) {
      for (const auto& [begin, end] : split_.groups[1])
        for (int k = f.super[begin]; k < f.super[end]; ++k) y[r][k] = side[r][k];
      for (int s : split_.top)
        for (int k = f.super[s]; k < f.super[s + 1]; ++k)
          y[r][k] = (held_[i++] + y[r][k]) + side[r][k];
    }
    for (int s : split_.top) forward(f, values, inverse, y, work, s, s + 1);
    for (auto s = split_.top.rbegin(); s != split_.top.rend(); ++s)
      backward(f, values, inverse, y, work, *s, *s + 1);
  };
  std::atomic<int> stage{0};
  // One helper for both of group 1's passes; it waits for the top in
  // between (a thread of its own: WorkerPool). Group 1's backward pass
  // writes only its own rows of y, as group 0's does.
  auto helper = [&] {
    pass(forward, 1, side, side_work);
    stage.store(1, std::memory_order_release);
    while (stage.load(std::memory_order_acquire) != 2) std::this_thread::yield();
    pass(backward, 1, y, side_work);
  };
  WorkerPool::Job job(helper);
  if (threads > 1 && uses_two_threads() && WorkerPool::instance().start(job)) {
    pass(forward, 0, y, work);
    while (stage.load(std::memory_order_acquire) != 1) std::this_thread::yield();
    middle();
    stage.store(2, std::memory_order_release);
    pass(backward, 0, y, work);
    job.wait();
  } else {  // one thread, or no second to be had: all on this one
    pass(forward, 0, y, work);
    pass(forward, 1, side, side_work);
    middle();
    pass(backward, 0, y, work);
    pass(backward, 1, y, side_work);
  }
  for (int r = 0; r < R; ++r)
    for (int k = 0; k < n; ++k) x[r][f.perm[k]] = y[r][k];
}

}  // namespace shellmorph
