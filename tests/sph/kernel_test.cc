// The cubic B-spline of the paper (eq. 4): normalisation, derivative, compact support.
#include <sph/kernel.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace sphfem::sph;

namespace
{
  // Integral of W over space by the radial rule: 1D 2 int W dr, 2D 2 pi int W r dr, 3D 4 pi int W r^2 dr.
  template <int dim>
  double radial_integral(const double h, const bool derivative_moment = false)
  {
    const unsigned int n  = 200000;
    const double       dr = 2.0 * h / n;
    double             s  = 0.0;
    for (unsigned int k = 0; k < n; ++k)
      {
        const double r = (k + 0.5) * dr;
        const double f = derivative_moment ? -r * CubicSpline<dim>::derivative(r, h) :
                                             CubicSpline<dim>::value(r, h);
        const double w = dim == 1 ? 2.0 : (dim == 2 ? 2.0 * M_PI * r : 4.0 * M_PI * r * r);
        s += f * w * dr;
      }
    return s;
  }
} // namespace

TEST(CubicSpline, NormalisedInEachDimension)
{
  // The paper's beta constants normalise W to 1 (to the quadrature's accuracy).
  for (const double h : {0.01, 1.0, 3.0})
    {
      EXPECT_NEAR(radial_integral<1>(h), 1.0, 1e-8);
      EXPECT_NEAR(radial_integral<2>(h), 1.0, 1e-8);
      EXPECT_NEAR(radial_integral<3>(h), 1.0, 1e-8);
    }
}

TEST(CubicSpline, GradientConsistency)
{
  // First moment of the gradient: -int r dW/dr dV = dim (integration by parts of int x . grad W).
  EXPECT_NEAR(radial_integral<1>(0.7, true), 1.0, 1e-8);
  EXPECT_NEAR(radial_integral<2>(0.7, true), 2.0, 1e-8);
  EXPECT_NEAR(radial_integral<3>(0.7, true), 3.0, 1e-8);
}

TEST(CubicSpline, DerivativeMatchesFiniteDifference)
{
  const double h = 0.37;
  for (double q = 0.05; q < 2.0; q += 0.1)
    {
      const double r  = q * h, eps = 1e-7 * h;
      const double fd = (CubicSpline<2>::value(r + eps, h) - CubicSpline<2>::value(r - eps, h)) / (2 * eps);
      EXPECT_NEAR(CubicSpline<2>::derivative(r, h), fd, 1e-6 * std::abs(fd) + 1e-9);
    }
}

TEST(CubicSpline, CompactSupportAndContinuity)
{
  const double h = 1.3;
  EXPECT_NEAR(CubicSpline<3>::value(2.0 * h, h), 0.0, 1e-15);
  EXPECT_NEAR(CubicSpline<3>::value(2.5 * h, h), 0.0, 1e-15);
  EXPECT_NEAR(CubicSpline<3>::derivative(2.0 * h, h), 0.0, 1e-15);
  // Value and slope are continuous at q = 1.
  EXPECT_NEAR(CubicSpline<1>::value(h * (1 - 1e-12), h), CubicSpline<1>::value(h * (1 + 1e-12), h), 1e-10);
  EXPECT_NEAR(CubicSpline<1>::derivative(h * (1 - 1e-12), h),
              CubicSpline<1>::derivative(h * (1 + 1e-12), h), 1e-10);
  // W(0) = 1/beta.
  EXPECT_NEAR(CubicSpline<2>::value(0.0, h), 1.0 / (0.7 * M_PI * h * h), 1e-14);
}

TEST(CubicSpline, LatticeSumIsNearOne)
{
  // On a square lattice of spacing dx with h = 1.2 dx, sum_j dx^2 W_ij approximates 1.
  const double dx = 0.1, h = 1.2 * dx;
  double       s  = 0.0;
  for (int a = -5; a <= 5; ++a)
    for (int b = -5; b <= 5; ++b)
      s += dx * dx * CubicSpline<2>::value(dx * std::hypot(a, b), h);
  EXPECT_NEAR(s, 1.0, 0.02);
}
