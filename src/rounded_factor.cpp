#include "rounded_factor.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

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

// L z = y and then L^T x = z on the permuted vector y, in place, one
// supernode at a time: its rows are gathered into w, solved against its
// dense block four columns at a time (one pass over w per four columns),
// and scattered back. Inlined into the two kernels below, which differ only
// in the instructions the compiler may use; neither fuses a multiply and an
// add (-ffp-contract=off for this file, CMakeLists.txt), so both round alike.
__attribute__((always_inline)) inline void solve_supernodes(const SupernodalLayout& f,
                                                            const float* values,
                                                            const double* inverse, double* y,
                                                            double* w) {
  for (int s = 0; s < f.supernodes; ++s) {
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
  for (int s = f.supernodes - 1; s >= 0; --s) {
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

void solve_portable(const SupernodalLayout& f, const float* values, const double* inverse,
                    double* y, double* w) {
  solve_supernodes(f, values, inverse, y, w);
}

#if defined(__x86_64__) && defined(__GNUC__)
// Measured on the twisted camel's factor (9,770 vertices, 4.4 million
// entries, 1,752 supernodes), every solve of one run of 24 frames against
// CHOLMOD's double-precision solve of the same right-hand side: 0.43 of its
// time (median of 277; 0.415 to 0.441 between the quartiles; 0.63 before
// the prefetching). On the 100k-vertex tube's, 0.53 (median of 102).
__attribute__((target("avx2"))) void solve_avx2(const SupernodalLayout& f, const float* values,
                                                const double* inverse, double* y, double* w) {
  solve_supernodes(f, values, inverse, y, w);
}
#define SHELLMORPH_HAVE_AVX2_KERNEL 1
#endif

}  // namespace

bool RoundedFactor::avx2_supported() {
#ifdef SHELLMORPH_HAVE_AVX2_KERNEL
  static const bool supported = __builtin_cpu_supports("avx2");
  return supported;
#else
  return false;
#endif
}

void RoundedFactor::round(const SupernodalLayout& layout, const double* values, std::size_t count) {
  layout_ = layout;
  values_.resize(count);
  std::transform(values, values + count, values_.begin(),
                 [](double v) { return static_cast<float>(v); });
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

Eigen::VectorXd RoundedFactor::solve(const Eigen::VectorXd& rhs, Kernel kernel) {
  const int n = layout_.size;
  permuted_.resize(n);
  work_.resize(n);
  for (int k = 0; k < n; ++k) permuted_[k] = rhs[layout_.perm[k]];
  const bool avx2 = kernel != Kernel::portable && avx2_supported();
#ifdef SHELLMORPH_HAVE_AVX2_KERNEL
  if (avx2)
    solve_avx2(layout_, values_.data(), inverse_diagonal_.data(), permuted_.data(), work_.data());
  else
#endif
    solve_portable(layout_, values_.data(), inverse_diagonal_.data(), permuted_.data(),
                   work_.data());
  (void)avx2;
  Eigen::VectorXd x(n);
  for (int k = 0; k < n; ++k) x[layout_.perm[k]] = permuted_[k];
  return x;
}

}  // namespace shellmorph
