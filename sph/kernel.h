#pragma once
/**
 * @file sph/kernel.h
 * The cubic B-spline kernel of the founding paper (eq. 4),
 *
 *   W(r, h) = (1 - 1.5 q^2 + 0.75 q^3) / beta      for 0 <= q < 1,
 *             0.25 (2 - q)^3 / beta                for 1 <= q < 2,
 *             0                                    otherwise,      q = r / h,
 *
 * with beta = 1.5 h (1D), 0.7 pi h^2 (2D), pi h^3 (3D). Support radius 2h.
 */
#include <base/simd.h>

#include <algorithm>
#include <cmath>

namespace sphfem::sph
{
  template <int dim>
  struct CubicSpline
  {
    static constexpr double support = 2.0; ///< support radius in units of h

    /// The normalisation beta(h) of eq. (4).
    static double beta(const double h)
    {
      if constexpr (dim == 1)
        return 1.5 * h;
      else if constexpr (dim == 2)
        return 0.7 * M_PI * h * h;
      else
        return M_PI * h * h * h;
    }

    /// W(r, h).
    static double value(const double r, const double h)
    {
      const double q = r / h;
      double       f = 0.0;
      if (q < 1.0)
        f = 1.0 - 1.5 * q * q + 0.75 * q * q * q;
      else if (q < 2.0)
        {
          const double t = 2.0 - q;
          f              = 0.25 * t * t * t;
        }
      return f / beta(h);
    }

    /// dW/dr (<= 0) from r and 1/h (the pair loop's form: one division fewer than
    /// derivative()); T is double or base::Pack2 (two pairs at once, the same bits a lane).
    template <typename T>
    static T derivative_from_inverse(const T r, const T inv_h)
    {
      // -0.75 (2 - q)^2 + 3 (1 - q)^2 = -3 q + 2.25 q^2 for q < 1: the two pieces without a
      // select (which the compiler turns into a branch, mispredicted for random distances).
      const T q     = r * inv_h;
      const T t     = base::max_of(2.0 - q, T(0.0));
      const T u     = base::max_of(1.0 - q, T(0.0));
      T       scale = inv_h * inv_h; // 1 / (beta(h) h) = inv_h^(dim + 1) / beta(1)
      if constexpr (dim >= 2)
        scale *= inv_h;
      if constexpr (dim == 3)
        scale *= inv_h;
      return (3.0 * u * u - 0.75 * t * t) * scale * (1.0 / beta(1.0));
    }

    /// dW/dr (<= 0). The gradient with respect to r_i is dW/dr (r_i - r_j)/r.
    static double derivative(const double r, const double h)
    {
      // Both pieces and a select (no branch: pair distances are random against q = 1).
      const double q     = r / h;
      const double inner = -3.0 * q + 2.25 * q * q;
      const double t     = std::max(2.0 - q, 0.0);
      const double outer = -0.75 * t * t;
      return (q < 1.0 ? inner : outer) / (beta(h) * h);
    }
  };
} // namespace sphfem::sph
