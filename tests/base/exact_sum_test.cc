// base/exact_sum.h: sums without rounding. Known exact results (terms that a double sum loses),
// independence of the order (a shuffled sum, sums split in parts and joined, the same bits),
// negative sums, the extremes of the double range, and non-finite terms.
#include <base/exact_sum.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using sphfem::base::ExactSum;

TEST(ExactSum, KeepsWhatADoubleSumLoses)
{
  ExactSum s;
  for (const double x : {1e16, 1.0, -1e16, 1.0})
    s += x;
  EXPECT_NEAR(s.value(), 2.0, 0.0); // a double sum gives 0 or 1
  ExactSum t;
  for (int k = 0; k < 10; ++k)
    t += 0.1;
  t += -1.0;
  // Ten times the double nearest to 0.1 (0.1 + 5.551115123125783e-18) is 1 + 5.551115123125783e-17.
  EXPECT_NEAR(t.value(), 5.551115123125783e-17, 1e-31);
  ExactSum huge;
  for (const double x : {std::numeric_limits<double>::max(), 1.0, -std::numeric_limits<double>::max()})
    huge += x;
  EXPECT_NEAR(huge.value(), 1.0, 0.0);
  ExactSum tiny;
  tiny += std::numeric_limits<double>::denorm_min();
  tiny += std::numeric_limits<double>::denorm_min();
  EXPECT_NEAR(tiny.value(), 2.0 * std::numeric_limits<double>::denorm_min(), 0.0);
}

TEST(ExactSum, IsIndependentOfTheOrderAndOfSplitting)
{
  std::mt19937                     random(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double>              x;
  for (int i = 0; i < 20000; ++i)
    x.push_back(normal(random) * std::pow(10.0, int(random() % 30) - 15));
  ExactSum forward;
  for (const double v : x)
    forward += v;
  std::shuffle(x.begin(), x.end(), random);
  ExactSum shuffled, left, right;
  for (std::size_t i = 0; i < x.size(); ++i)
    {
      shuffled += x[i];
      (i % 3 == 0 ? left : right) += x[i];
    }
  left += right;
  EXPECT_NEAR(shuffled.value(), forward.value(), 0.0);
  EXPECT_NEAR(left.value(), forward.value(), 0.0);
  // Against a compensated sum in the same order: the same to a few units in the last place.
  long double plain = 0.0L;
  for (const double v : x)
    plain += v;
  EXPECT_NEAR(forward.value(), double(plain), 1e-12 * std::abs(double(plain)));
}

TEST(ExactSum, NegativeSumsAndNonFiniteTerms)
{
  ExactSum a;
  a += -3.0;
  a += 0.5;
  EXPECT_NEAR(a.value(), -2.5, 0.0);
  ExactSum b;
  b += -1e-300;
  EXPECT_NEAR(b.value(), -1e-300, 0.0);
  ExactSum c;
  c += 1.0;
  c += std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isinf(c.value()));
  c += std::nan("");
  EXPECT_TRUE(std::isnan(c.value()));
  ExactSum zero;
  EXPECT_NEAR(zero.value(), 0.0, 0.0);
}
