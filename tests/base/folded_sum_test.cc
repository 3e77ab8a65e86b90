// base/folded_sum.h: sums that do not depend on the order of their terms, given a bound on the
// terms and on their number. The same bits in any order (shuffled, in blocks joined afterwards,
// split over "ranks", two at a time in the lanes of a Pack2); within the documented error of the
// exact sum (base/exact_sum.h); cancellation that a double sum loses; zero and non-finite
// bounds.
#include <base/exact_sum.h>
#include <base/folded_sum.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "../bit_pattern.h"

using sphfem::base::FoldedSum;
using sphfem::base::FoldGrid;
using sphfem::testing_support::bits;

namespace
{
  /// n terms of both signs over 12 decades, the largest `bound`.
  std::vector<double> terms(const unsigned int n, const double bound, const unsigned int seed)
  {
    std::mt19937                           random(seed);
    std::uniform_real_distribution<double> decade(-12.0, 0.0), sign(-1.0, 1.0);
    std::vector<double>                    x(n);
    for (double &t : x)
      t = (sign(random) < 0.0 ? -1.0 : 1.0) * bound * std::pow(10.0, decade(random));
    x[n / 2] = bound;
    return x;
  }

  double folded(const std::vector<double> &x, const FoldGrid &grid)
  {
    FoldedSum<> s;
    for (const double t : x)
      s.add(grid, t);
    return s.value();
  }

  double exact(const std::vector<double> &x)
  {
    sphfem::base::ExactSum s;
    for (const double t : x)
      s += t;
    return s.value();
  }
} // namespace

TEST(FoldedSum, IsTheSameBitsInAnyOrderAndSplitting)
{
  const unsigned int  n = 100000;
  const double        bound = 3.7e4;
  std::vector<double> x     = terms(n, bound, 11);
  const FoldGrid      grid(bound, n);
  const double        forward = folded(x, grid);

  std::vector<double> reversed(x.rbegin(), x.rend());
  EXPECT_EQ(bits(folded(reversed, grid)), bits(forward));
  std::vector<double> shuffled = x;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(5));
  EXPECT_EQ(bits(folded(shuffled, grid)), bits(forward));

  // Blocks of 4096 summed apart and joined, as base::blocked_reduce does with threads; three
  // "ranks" of uneven size whose folds are added as MPI_SUM adds doubles.
  for (const std::size_t block : {std::size_t(4096), std::size_t(777)})
    {
      FoldedSum<> total;
      for (std::size_t b = 0; b < n; b += block)
        {
          FoldedSum<> part;
          for (std::size_t i = b; i < std::min<std::size_t>(n, b + block); ++i)
            part.add(grid, shuffled[i]);
          total += part;
        }
      EXPECT_EQ(bits(total.value()), bits(forward)) << block;
    }
  FoldedSum<> rank[3];
  for (unsigned int i = 0; i < n; ++i)
    rank[i < 1000 ? 0 : i < 70000 ? 1 : 2].add(grid, x[i]);
  FoldedSum<> joined;
  for (unsigned int k = 0; k < sphfem::base::FoldGrid::n_folds; ++k)
    joined.fold[k] = rank[2].fold[k] + (rank[0].fold[k] + rank[1].fold[k]);
  EXPECT_EQ(bits(joined.value()), bits(forward));

  if constexpr (sphfem::base::have_pack2)
    {
      // Two terms at a time (the FE engine's sum pass), the odd one alone.
      using sphfem::base::Pack2;
      FoldedSum<Pack2> pairs;
      FoldedSum<>      rest;
      for (unsigned int i = 0; i + 1 < n - 1; i += 2)
        pairs.add(grid, sphfem::base::from_lanes<Pack2>(x[i + 1], x[i]));
      rest.add(grid, x[n - 1]);
      if ((n - 1) % 2 == 1)
        rest.add(grid, x[n - 2]);
      FoldedSum<> lanes = sphfem::base::fold_lanes(pairs);
      lanes += rest;
      EXPECT_EQ(bits(lanes.value()), bits(forward));
    }
}

TEST(FoldedSum, IsWithinItsBoundOfTheExactSum)
{
  // m nonzero terms lose at most m n^2 B 2^-106 (base/folded_sum.h), and for terms of one sign
  // (energies) that is a few units of the last place at most.
  for (const unsigned int n : {10u, 1000u, 100000u})
    {
      const double        bound = 2.5;
      std::vector<double> x     = terms(n, bound, n);
      const FoldGrid      grid(bound, n);
      const double        allowed = n * double(n) * double(n) * bound * std::ldexp(1.0, -106);
      EXPECT_NEAR(folded(x, grid), exact(x), allowed) << n;
      for (double &t : x)
        t = std::abs(t);
      const double e = exact(x);
      EXPECT_NEAR(folded(x, grid), e, 4.0 * std::numeric_limits<double>::epsilon() * e) << n;
    }
}

TEST(FoldedSum, KeepsTheCancellationThatADoubleSumLoses)
{
  // 1e16 + 1 - 1e16 + 1 is 2; a double sum in this order gives 1 or 0.
  const FoldGrid grid(1e16, 4);
  FoldedSum<>    s;
  for (const double x : {1e16, 1.0, -1e16, 1.0})
    s.add(grid, x);
  EXPECT_NEAR(s.value(), 2.0, 0.0);
  // A grid for bigger terms than come keeps them exactly too.
  const FoldGrid loose(1e20, 1000);
  FoldedSum<>    t;
  for (const double x : {0.75, -0.25, 0.125})
    t.add(loose, x);
  EXPECT_NEAR(t.value(), 0.625, 0.0);
}

TEST(FoldedSum, ZeroAndNonFiniteBoundsGivePlainSums)
{
  const FoldGrid zero(0.0, 100);
  FoldedSum<>    s;
  for (int k = 0; k < 100; ++k)
    s.add(zero, 0.0);
  EXPECT_NEAR(s.value(), 0.0, 0.0);
  // A state with a NaN or an infinity: the sum says so (the guard stops the run).
  const FoldGrid broken(std::numeric_limits<double>::infinity(), 3);
  FoldedSum<>    t;
  for (const double x : {1.0, std::numeric_limits<double>::infinity(), 2.0})
    t.add(broken, x);
  EXPECT_FALSE(std::isfinite(t.value()));
  const FoldGrid fine(1.0, 3);
  FoldedSum<>    u;
  for (const double x : {0.5, std::nan(""), 0.25})
    u.add(fine, x);
  EXPECT_FALSE(std::isfinite(u.value()));
}
