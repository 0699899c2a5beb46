#include "rounded_factor.h"

#include "elimination_tree.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <system_error>
#include <thread>

namespace shellmorph {
namespace {

// Four doubles, as the compiler's vector extension: four rows at a time in
// both passes (SSE2 pairs or one AVX2 register, the same sums).
typedef double Doubles4 __attribute__((vector_size(32)));
typedef float Floats4 __attribute__((vector_size(16)));

//! acc += c[0..3] * w (by reference: no vector passed or returned by value,
//! whose calling convention would differ between the two kernels).
__attribute__((always_inline)) inline void add_products(Doubles4& acc, const float* c,
                                                        const Doubles4& w) {
  Floats4 f;
  std::memcpy(&f, c, sizeof f);
  acc += __builtin_convertvector(f, Doubles4) * w;
}

//! out = c[0..3] * w, each lane rounded as the scalar c[i] * w[i] is.
__attribute__((always_inline)) inline void set_products(Doubles4& out, const float* c,
                                                        const Doubles4& w) {
  Floats4 f;
  std::memcpy(&f, c, sizeof f);
  out = __builtin_convertvector(f, Doubles4) * w;
}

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

// L z = y (forward) and L^T x = z (backward) on the permuted vector y, in
// place, for the supernodes begin .. end-1 (backward: from end-1 down): each
// supernode's rows are gathered into w, solved against its dense block four
// columns at a time (one pass over w per four columns), and scattered back.
// Inlined into the two kernels below, which differ only in the instructions
// the compiler may use; neither fuses a multiply and an add
// (-ffp-contract=off for this file, CMakeLists.txt), so both round alike.
__attribute__((always_inline)) inline void forward_supernodes(const SupernodalLayout& f,
                                                              const float* values,
                                                              const double* inverse, double* y,
                                                              double* w, int begin, int end) {
  for (int s = begin; s < end; ++s) {
    const int columns = f.super[s + 1] - f.super[s], height = f.pi[s + 1] - f.pi[s];
    const int* row = f.rows + f.pi[s];
    const float* block = values + f.px[s];
    const double* d = inverse + f.super[s];
    for (int i = 0; i < height; ++i) w[i] = y[row[i]];
    int j = 0;
    for (; j + 4 <= columns; j += 4) {
      const float* c0 = block + static_cast<std::size_t>(j) * height;
      const float *c1 = c0 + height, *c2 = c1 + height, *c3 = c2 + height;
      const double w0 = w[j] * d[j];
      const double w1 = (w[j + 1] - c0[j + 1] * w0) * d[j + 1];
      const double w2 = (w[j + 2] - c0[j + 2] * w0 - c1[j + 2] * w1) * d[j + 2];
      const double w3 = (w[j + 3] - c0[j + 3] * w0 - c1[j + 3] * w1 - c2[j + 3] * w2) * d[j + 3];
      w[j] = w0;
      w[j + 1] = w1;
      w[j + 2] = w2;
      w[j + 3] = w3;
      const Doubles4 v0 = {w0, w0, w0, w0}, v1 = {w1, w1, w1, w1};
      const Doubles4 v2 = {w2, w2, w2, w2}, v3 = {w3, w3, w3, w3};
      const std::uintptr_t ahead = ahead_of(c0, 8 * height);
      int i = j + 4;
      for (; i + 4 <= height; i += 4) {
        prefetch(ahead, 4 * i);
        Doubles4 wi, a, b, a1, b1;
        set_products(a, c0 + i, v0);
        set_products(a1, c1 + i, v1);
        set_products(b, c2 + i, v2);
        set_products(b1, c3 + i, v3);
        std::memcpy(&wi, w + i, sizeof wi);
        wi -= (a + a1) + (b + b1);
        std::memcpy(w + i, &wi, sizeof wi);
      }
      for (; i < height; ++i) w[i] -= (c0[i] * w0 + c1[i] * w1) + (c2[i] * w2 + c3[i] * w3);
    }
    for (; j < columns; ++j) {
      const float* c = block + static_cast<std::size_t>(j) * height;
      const double wj = w[j] * d[j];
      w[j] = wj;
      for (int i = j + 1; i < height; ++i) w[i] -= c[i] * wj;
    }
    for (int i = 0; i < height; ++i) y[row[i]] = w[i];
  }
}

__attribute__((always_inline)) inline void backward_supernodes(const SupernodalLayout& f,
                                                               const float* values,
                                                               const double* inverse, double* y,
                                                               double* w, int begin, int end) {
  for (int s = end - 1; s >= begin; --s) {
    const int columns = f.super[s + 1] - f.super[s], height = f.pi[s + 1] - f.pi[s];
    const int* row = f.rows + f.pi[s];
    const float* block = values + f.px[s];
    const double* d = inverse + f.super[s];
    for (int i = 0; i < height; ++i) w[i] = y[row[i]];
    int j = columns - 1;
    for (; j >= 3; j -= 4) {  // columns j-3 .. j
      const float* c0 = block + static_cast<std::size_t>(j - 3) * height;
      const float *c1 = c0 + height, *c2 = c1 + height, *c3 = c2 + height;
      // Four lanes per column, added up in a fixed order at the end.
      Doubles4 a0 = {0, 0, 0, 0}, a1 = a0, a2 = a0, a3 = a0;
      int i = j + 1;
      const std::uintptr_t ahead = ahead_of(c0, -8 * height);
      for (; i + 4 <= height; i += 4) {
        prefetch(ahead, 4 * i);
        Doubles4 wi;
        std::memcpy(&wi, w + i, sizeof wi);
        add_products(a0, c0 + i, wi);
        add_products(a1, c1 + i, wi);
        add_products(a2, c2 + i, wi);
        add_products(a3, c3 + i, wi);
      }
      double s0 = (a0[0] + a0[1]) + (a0[2] + a0[3]), s1 = (a1[0] + a1[1]) + (a1[2] + a1[3]);
      double s2 = (a2[0] + a2[1]) + (a2[2] + a2[3]), s3 = (a3[0] + a3[1]) + (a3[2] + a3[3]);
      for (; i < height; ++i) {
        const double wi = w[i];
        s0 += c0[i] * wi;
        s1 += c1[i] * wi;
        s2 += c2[i] * wi;
        s3 += c3[i] * wi;
      }
      const double x3 = (w[j] - s3) * d[j];
      const double x2 = (w[j - 1] - s2 - c2[j] * x3) * d[j - 1];
      const double x1 = (w[j - 2] - s1 - c1[j] * x3 - c1[j - 1] * x2) * d[j - 2];
      const double x0 = (w[j - 3] - s0 - c0[j] * x3 - c0[j - 1] * x2 - c0[j - 2] * x1) * d[j - 3];
      w[j] = x3;
      w[j - 1] = x2;
      w[j - 2] = x1;
      w[j - 3] = x0;
    }
    for (; j >= 0; --j) {  // the first columns % 4, one at a time, in four lanes too
      const float* c = block + static_cast<std::size_t>(j) * height;
      Doubles4 a = {0, 0, 0, 0};
      int i = j + 1;
      for (; i + 4 <= height; i += 4) {
        Doubles4 wi;
        std::memcpy(&wi, w + i, sizeof wi);
        add_products(a, c + i, wi);
      }
      double sum = (a[0] + a[1]) + (a[2] + a[3]);
      for (; i < height; ++i) sum += c[i] * w[i];
      w[j] = (w[j] - sum) * d[j];
    }
    for (int j = 0; j < columns; ++j) y[row[j]] = w[j];
  }
}

void forward_portable(const SupernodalLayout& f, const float* values, const double* inverse,
                      double* y, double* w, int begin, int end) {
  forward_supernodes(f, values, inverse, y, w, begin, end);
}
void backward_portable(const SupernodalLayout& f, const float* values, const double* inverse,
                       double* y, double* w, int begin, int end) {
  backward_supernodes(f, values, inverse, y, w, begin, end);
}

#if defined(__x86_64__) && defined(__GNUC__)
// Measured on the twisted camel's factor (9,770 vertices, 4.4 million
// entries, 1,752 supernodes), every solve of one run of 24 frames against
// CHOLMOD's double-precision solve of the same right-hand side: 0.43 of its
// time (median of 277; 0.415 to 0.441 between the quartiles; 0.63 before
// the prefetching). On the 100k-vertex tube's, 0.53 (median of 102).
__attribute__((target("avx2"))) void forward_avx2(const SupernodalLayout& f, const float* values,
                                                  const double* inverse, double* y, double* w,
                                                  int begin, int end) {
  forward_supernodes(f, values, inverse, y, w, begin, end);
}
__attribute__((target("avx2"))) void backward_avx2(const SupernodalLayout& f, const float* values,
                                                   const double* inverse, double* y, double* w,
                                                   int begin, int end) {
  backward_supernodes(f, values, inverse, y, w, begin, end);
}
#define SHELLMORPH_HAVE_AVX2_KERNEL 1
#endif

typedef void (*Pass)(const SupernodalLayout&, const float*, const double*, double*, double*, int,
                     int);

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

void RoundedFactor::round(const SupernodalLayout& layout, double* values, std::size_t count) {
  const bool new_layout = layout.super != layout_.super ||
                          layout.supernodes != layout_.supernodes || layout.pi != layout_.pi ||
                          layout.rows != layout_.rows || layout.size != layout_.size;
  layout_ = layout;
  if (new_layout) split();
  round_in_place(values, count);
  values_ = reinterpret_cast<const float*>(values);
  inverse_diagonal_.resize(layout.size);
  for (int s = 0; s < layout.supernodes; ++s) {
    const int height = layout.pi[s + 1] - layout.pi[s];
    for (int k = layout.super[s]; k < layout.super[s + 1]; ++k) {
      const int j = k - layout.super[s];
      inverse_diagonal_[k] =
          1.0 /
          static_cast<double>(values_[layout.px[s] + static_cast<std::size_t>(j) * height + j]);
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
  const SupernodalLayout& f = layout_;
  const int n = f.size;
  permuted_.resize(n);
  work_.resize(n);
  for (int k = 0; k < n; ++k) permuted_[k] = rhs[f.perm[k]];
  Pass forward = forward_portable, backward = backward_portable;
#ifdef SHELLMORPH_HAVE_AVX2_KERNEL
  if (kernel != Kernel::portable && avx2_supported()) {
    forward = forward_avx2;
    backward = backward_avx2;
  }
#endif
  (void)kernel;
  double* y = permuted_.data();
  const float* values = values_;
  const double* inverse = inverse_diagonal_.data();
  // Group 1 works on its own copy of y, whose top rows start at 0 as they do
  // in y: each group's updates of the top rows are summed apart and added to
  // them in a fixed order, so the bits do not depend on the thread count.
  held_.clear();
  for (int s : split_.top)
    for (int k = f.super[s]; k < f.super[s + 1]; ++k) {
      held_.push_back(y[k]);
      y[k] = 0;
    }
  side_.assign(permuted_.begin(), permuted_.end());
  side_work_.resize(n);
  auto pass = [&](Pass run, int g, double* vector, double* w) {
    for (const auto& [begin, end] : split_.groups[g])
      run(f, values, inverse, vector, w, begin, end);
  };
  // Between the groups' passes: their updates of the top rows added up, the
  // top solved forward and then backward.
  auto middle = [&] {
    for (const auto& [begin, end] : split_.groups[1])
      for (int k = f.super[begin]; k < f.super[end]; ++k) y[k] = side_[k];
    std::size_t i = 0;
    for (int s : split_.top)
      for (int k = f.super[s]; k < f.super[s + 1]; ++k) y[k] = (held_[i++] + y[k]) + side_[k];
    for (int s : split_.top) forward(f, values, inverse, y, work_.data(), s, s + 1);
    for (auto s = split_.top.rbegin(); s != split_.top.rend(); ++s)
      backward(f, values, inverse, y, work_.data(), *s, *s + 1);
  };
  std::atomic<int> stage{0};
  std::thread helper;
  if (threads > 1 && uses_two_threads()) {
    // One helper thread for both of group 1's passes (starting a thread
    // costs about 0.05 ms here); it waits for the top in between. Group 1's
    // backward pass writes only its own rows of y, as group 0's does.
    try {
      helper = std::thread([&] {
        pass(forward, 1, side_.data(), side_work_.data());
        stage.store(1, std::memory_order_release);
        while (stage.load(std::memory_order_acquire) != 2) std::this_thread::yield();
        pass(backward, 1, y, side_work_.data());
      });
    } catch (const std::system_error&) {  // no thread to be had: all on this one
    }
  }
  if (helper.joinable()) {
    pass(forward, 0, y, work_.data());
    while (stage.load(std::memory_order_acquire) != 1) std::this_thread::yield();
    middle();
    stage.store(2, std::memory_order_release);
    pass(backward, 0, y, work_.data());
    helper.join();
  } else {
    pass(forward, 0, y, work_.data());
    pass(forward, 1, side_.data(), side_work_.data());
    middle();
    pass(backward, 0, y, work_.data());
    pass(backward, 1, y, side_work_.data());
  }
  Eigen::VectorXd x(n);
  for (int k = 0; k < n; ++k) x[f.perm[k]] = permuted_[k];
  return x;
}

}  // namespace shellmorph
