#pragma once
/**
 * @file base/folded_sum.h
 * Sums of doubles whose value does not depend on the order of the terms, at a few flops a term,
 * for the FE engine's per-step sums over its DoFs (energies, momenta, forces): p4est gives every
 * rank count another partition, and a plain sum over each rank's DoFs then rounds differently.
 *
 * With a bound B on every |term| and a bound n on the number of terms, both known before the
 * sum, every term x is split on two quanta q_0 > q_1 that depend on B and n alone
 * (pre-rounding; J. Demmel, H. D. Nguyen, "Fast reproducible floating-point summation", ARITH
 * 2013): t_0 = (x + s_0) - s_0 is x rounded to a multiple of q_0 (s_0 = 1.5 2^52 q_0; the rest
 * x - t_0 is exact by Fast2Sum), t_1 the rest rounded to a multiple of q_1. The quanta are set
 * so that the t_k of all n terms add up without rounding (n B < 2^53 q_0, n q_0 / 2 < 2^53 q_1),
 * so each fold sum_i t_k(x_i) is the same bits in any order: any blocking, any number of threads,
 * two terms at a time in the lanes of a SIMD pack, and the folds of the ranks added in MPI_SUM in
 * any order (every partial sum is a multiple of q_k below 2^53 q_k). What is left below q_1 / 2
 * is dropped: q_1 / 2 is about n^2 B 2^-106, so m nonzero terms lose at most m n^2 B 2^-106
 * (1e-17 B for m = n = 10^5, 1e-14 B for 10^6: below the rounding error of a plain double sum
 * of as many terms, which grows like n eps sum |x|).
 *
 * Two folds, not three: the third made the FE engine's sum pass 1.4x slower (its accumulators no
 * longer fit the registers).
 *
 * A zero bound (every term 0) or a non-finite one (a broken state, which the guard reports)
 * gives a plain sum; a non-finite term makes the sum non-finite.
 */
#include <base/simd.h>

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace sphfem::base
{
  /// The splitting constants of the sums of at most `n_terms` terms of magnitude <= `bound`.
  class FoldGrid
  {
  public:
    static constexpr unsigned int n_folds = 2;

    FoldGrid() = default;
    FoldGrid(const double bound, const double n_terms)
    {
      if (!(bound > 0.0) || !std::isfinite(bound))
        return; // all terms zero (or a broken state): a plain sum
      const double n = std::max(n_terms, 2.0);
      // Fold k: 2^e_k > (what its terms add up to at most), q_k = 2^(e_k - 52), s_k = 1.5 2^e_k;
      // every term of fold k is below 2^(e_k - 1), so x + s_k stays in s_k's binade.
      int e = std::ilogb(n * bound) + 1;
      for (unsigned int k = 0; k < n_folds; ++k)
        {
          shift[k] = std::ldexp(1.5, e);
          // The rests are at most q_k / 2 = 2^(e_k - 53) each, n of them.
          e = std::ilogb(n) + 1 + e - 53;
        }
    }

    double shift[n_folds] = {0.0, 0.0};
  };

  /// One sum on a FoldGrid: its folds add like doubles (threads, blocks, MPI_SUM), exactly.
  /// On base::Pack2 (base/simd.h) the lanes are two sums of their own; fold_lanes() joins them.
  template <typename T = double>
  struct FoldedSum
  {
    void add(const FoldGrid &grid, const T x)
    {
      T rest = x;
      for (unsigned int k = 0; k < FoldGrid::n_folds; ++k)
        {
          const T shift(grid.shift[k]);
          const T t = (rest + shift) - shift;
          fold[k] += t;
          rest -= t;
        }
    }
    FoldedSum &operator+=(const FoldedSum &other)
    {
      for (unsigned int k = 0; k < FoldGrid::n_folds; ++k)
        fold[k] += other.fold[k];
      return *this;
    }
    /// The sum: a function of the folds, hence of the terms alone.
    double value() const
    {
      static_assert(FoldGrid::n_folds == 2);
      return fold[0] + fold[1];
    }

    T fold[FoldGrid::n_folds] = {T(0.0), T(0.0)};
  };

  /// The two lanes' sums as one (exact: the folds of both are on the same grid).
  template <typename Pack>
  FoldedSum<double> fold_lanes(const FoldedSum<Pack> &s)
  {
    if constexpr (std::is_same_v<Pack, double>)
      return s;
    FoldedSum<double> out;
    for (unsigned int k = 0; k < FoldGrid::n_folds; ++k)
      out.fold[k] = lane(s.fold[k], 0) + lane(s.fold[k], 1);
    return out;
  }
} // namespace sphfem::base
