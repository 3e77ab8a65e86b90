#pragma once
/**
 * @file base/branch_free.h
 * Maximum, minimum and select of doubles that compile to selects, never to branches.
 *
 * In the pair loops the operands are random from pair to pair (distances against the kernel's
 * pieces, the signs of slopes in a noisy field): a branch there is mispredicted about as often as
 * not, and each misprediction costs the pipeline ~15 cycles and exposes the latency of the
 * divisions and square roots around it. GCC turns std::max and `c ? a : b` on doubles into
 * branches where it judges them cheap; these functions use the SSE2 instructions directly (x86),
 * and std::max / ?: elsewhere. The values are those of the plain expressions.
 */
#include <algorithm>

#if defined(__SSE2__)
#  include <emmintrin.h>
#endif

namespace sphfem::base
{
  /// a > b ? a : b (for numbers: std::max up to the sign of a zero).
  inline double max_of(const double a, const double b)
  {
#if defined(__SSE2__)
    return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(a), _mm_set_sd(b)));
#else
    return a > b ? a : b;
#endif
  }

  /// a < b ? a : b.
  inline double min_of(const double a, const double b)
  {
#if defined(__SSE2__)
    return _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(a), _mm_set_sd(b)));
#else
    return a < b ? a : b;
#endif
  }

  /// a > b ? x : y.
  inline double select_greater(const double a, const double b, const double x, const double y)
  {
#if defined(__SSE2__)
    const __m128d mask = _mm_cmpgt_sd(_mm_set_sd(a), _mm_set_sd(b));
    return _mm_cvtsd_f64(_mm_or_pd(_mm_and_pd(mask, _mm_set_sd(x)), _mm_andnot_pd(mask, _mm_set_sd(y))));
#else
    return a > b ? x : y;
#endif
  }

  /// a < b ? x : y.
  inline double select_less(const double a, const double b, const double x, const double y)
  {
    return select_greater(b, a, x, y);
  }
} // namespace sphfem::base
