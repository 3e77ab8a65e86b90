#pragma once
/**
 * @file base/simd.h
 * Pack2: two doubles that every operation treats at once (one SSE2 instruction for the two), for
 * the pair loops, which run the same arithmetic on many independent pairs.
 *
 * The pair loops are latency-bound: a pair's chain of a square root, two or three divisions and
 * the multiplications between them is longer than the processor can overlap from one pair to the
 * next. Two pairs in one instruction stream halve the instructions per pair and the chains the
 * processor has to overlap.
 *
 * Every lane is computed as the scalar code computes it: the same IEEE operations in the same
 * order, so a function template evaluated on Pack2 gives, lane by lane, the bits it gives on
 * double. The loops use that: which pairs happen to share a pack (block boundaries, odd counts,
 * a halo's partial neighbour lists on MPI) does not change a bit of the result. For this the
 * scalar code must not be contracted into fused multiply-adds either (CMakeLists.txt builds with
 * -ffp-contract=off).
 *
 * The generic functions (max_of, min_of, select_greater, abs_of, sqrt_of, nearbyint_of,
 * all_greater) have a double overload (base/branch_free.h: selects, no branches) and a Pack2 one.
 */
#include <base/branch_free.h>

#include <cmath>

#if defined(__SSE4_1__)
#  include <smmintrin.h>
#endif

/// For the pair functions written for double and Pack2: inlined into their loops, where the
/// compiler keeps the pair's state in registers (as a call, it goes through memory).
#if defined(__GNUC__)
#  define SPHFEM_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#  define SPHFEM_ALWAYS_INLINE inline
#endif

namespace sphfem::base
{
  inline double abs_of(const double a)
  {
    return std::abs(a);
  }
  inline double sqrt_of(const double a)
  {
    return std::sqrt(a);
  }
  /// Rounded to an integer in the current rounding mode (std::nearbyint).
  inline double nearbyint_of(const double a)
  {
    return std::nearbyint(a);
  }
  /// Whether a > b in every lane (a double has one).
  inline bool all_greater(const double a, const double b)
  {
    return a > b;
  }
  /// Lane k of a scalar: the scalar (for code written for both double and Pack2).
  inline double lane(const double a, const unsigned int)
  {
    return a;
  }
  /// A T of the lanes a and b (double: a).
  template <typename T>
  inline T from_lanes(double a, double b);
  template <>
  inline double from_lanes<double>(const double a, const double)
  {
    return a;
  }

#if defined(__SSE4_1__)
  struct Pack2
  {
    __m128d v;

    Pack2() = default;
    Pack2(const __m128d x)
      : v(x)
    {}
    /// Both lanes a.
    Pack2(const double a)
      : v(_mm_set1_pd(a))
    {}
    /// Lane 0 a, lane 1 b.
    Pack2(const double a, const double b)
      : v(_mm_set_pd(b, a))
    {}
    double operator[](const unsigned int k) const
    {
      return k == 0 ? _mm_cvtsd_f64(v) : _mm_cvtsd_f64(_mm_unpackhi_pd(v, v));
    }
    Pack2 &operator+=(const Pack2 &b)
    {
      v = _mm_add_pd(v, b.v);
      return *this;
    }
    Pack2 &operator-=(const Pack2 &b)
    {
      v = _mm_sub_pd(v, b.v);
      return *this;
    }
    Pack2 &operator*=(const Pack2 &b)
    {
      v = _mm_mul_pd(v, b.v);
      return *this;
    }
  };

  inline Pack2 operator+(const Pack2 &a, const Pack2 &b)
  {
    return _mm_add_pd(a.v, b.v);
  }
  inline Pack2 operator-(const Pack2 &a, const Pack2 &b)
  {
    return _mm_sub_pd(a.v, b.v);
  }
  inline Pack2 operator*(const Pack2 &a, const Pack2 &b)
  {
    return _mm_mul_pd(a.v, b.v);
  }
  inline Pack2 operator/(const Pack2 &a, const Pack2 &b)
  {
    return _mm_div_pd(a.v, b.v);
  }
  inline Pack2 operator-(const Pack2 &a)
  {
    return _mm_xor_pd(a.v, _mm_set1_pd(-0.0));
  }
  inline Pack2 operator+(const double a, const Pack2 &b)
  {
    return Pack2(a) + b;
  }
  inline Pack2 operator+(const Pack2 &a, const double b)
  {
    return a + Pack2(b);
  }
  inline Pack2 operator-(const double a, const Pack2 &b)
  {
    return Pack2(a) - b;
  }
  inline Pack2 operator-(const Pack2 &a, const double b)
  {
    return a - Pack2(b);
  }
  inline Pack2 operator*(const double a, const Pack2 &b)
  {
    return Pack2(a) * b;
  }
  inline Pack2 operator*(const Pack2 &a, const double b)
  {
    return a * Pack2(b);
  }
  inline Pack2 operator/(const double a, const Pack2 &b)
  {
    return Pack2(a) / b;
  }

  inline Pack2 max_of(const Pack2 &a, const Pack2 &b)
  {
    return _mm_max_pd(a.v, b.v);
  }
  inline Pack2 min_of(const Pack2 &a, const Pack2 &b)
  {
    return _mm_min_pd(a.v, b.v);
  }
  /// Lane by lane a > b ? x : y.
  inline Pack2 select_greater(const Pack2 &a, const Pack2 &b, const Pack2 &x, const Pack2 &y)
  {
    return _mm_blendv_pd(y.v, x.v, _mm_cmpgt_pd(a.v, b.v));
  }
  inline Pack2 select_less(const Pack2 &a, const Pack2 &b, const Pack2 &x, const Pack2 &y)
  {
    return select_greater(b, a, x, y);
  }
  inline Pack2 abs_of(const Pack2 &a)
  {
    return _mm_andnot_pd(_mm_set1_pd(-0.0), a.v);
  }
  inline Pack2 sqrt_of(const Pack2 &a)
  {
    return _mm_sqrt_pd(a.v);
  }
  inline Pack2 nearbyint_of(const Pack2 &a)
  {
    return _mm_round_pd(a.v, _MM_FROUND_CUR_DIRECTION | _MM_FROUND_NO_EXC);
  }
  inline bool all_greater(const Pack2 &a, const double b)
  {
    return _mm_movemask_pd(_mm_cmpgt_pd(a.v, _mm_set1_pd(b))) == 3;
  }
  inline double lane(const Pack2 &a, const unsigned int k)
  {
    return a[k];
  }
  template <>
  inline Pack2 from_lanes<Pack2>(const double a, const double b)
  {
    return Pack2(a, b);
  }
  /// Whether a lane of a is not zero.
  inline bool any_nonzero(const Pack2 &a)
  {
    return _mm_movemask_pd(_mm_cmpneq_pd(a.v, _mm_setzero_pd())) != 0;
  }
  /// p[0], p[1] as a Pack2 (one unaligned load), and back.
  inline Pack2 load_pair(const double *p)
  {
    return _mm_loadu_pd(p);
  }
  inline void store_pair(double *p, const Pack2 &a)
  {
    _mm_storeu_pd(p, a.v);
  }
  /// Whether the build has Pack2 (SSE4.1); without it the loops run on double.
  constexpr bool have_pack2 = true;
#else
  using Pack2                = double;
  constexpr bool have_pack2  = false;
  // The two-lane loops sit in `if constexpr (have_pack2)` branches, which a function that is not
  // a template still compiles: these let them compile (one lane), and they never run.
  inline double load_pair(const double *p)
  {
    return p[0];
  }
  inline void store_pair(double *p, const double a)
  {
    p[0] = a;
  }
  inline bool any_nonzero(const double a)
  {
    return a != 0.0;
  }
#endif
} // namespace sphfem::base
