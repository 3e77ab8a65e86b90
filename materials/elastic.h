#pragma once
/**
 * @file materials/elastic.h
 * Isotropic linear elasticity as pure functions, shared by the FEM engine and (later) the SPH
 * strength models. A state is described in the 2D solver's strain components
 *
 *   (eps_xx, eps_yy, gamma_xy, eps_zz)
 *
 * where gamma_xy = 2 eps_xy is the engineering shear strain and eps_zz is the out-of-plane strain:
 * zero in plane strain, the hoop strain u_r / r in axisymmetric (x = r, y = z) geometry.
 */
#include <array>
#include <cmath>

namespace sphfem::materials
{
  /// Strain or stress in the order (xx, yy, xy, zz); strains carry gamma_xy = 2 eps_xy.
  using PlaneComponents = std::array<double, 4>;

  struct LinearElastic
  {
    double lambda = 0.0; ///< first Lame parameter (Pa)
    double mu     = 0.0; ///< shear modulus G (Pa)

    static LinearElastic from_young_poisson(const double young, const double poisson)
    {
      return {young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson)),
              young / (2.0 * (1.0 + poisson))};
    }
    static LinearElastic from_bulk_shear(const double bulk, const double shear)
    {
      return {bulk - 2.0 * shear / 3.0, shear};
    }

    double young() const
    {
      return mu * (3.0 * lambda + 2.0 * mu) / (lambda + mu);
    }
    double poisson() const
    {
      return lambda / (2.0 * (lambda + mu));
    }
    double bulk_modulus() const
    {
      return lambda + 2.0 * mu / 3.0;
    }
    /// The P-wave (constrained) modulus lambda + 2 G.
    double longitudinal_modulus() const
    {
      return lambda + 2.0 * mu;
    }
    /// Dilatational wave speed c_L = sqrt((lambda + 2G) / rho).
    double longitudinal_speed(const double density) const
    {
      return std::sqrt(longitudinal_modulus() / density);
    }
    double shear_speed(const double density) const
    {
      return std::sqrt(mu / density);
    }

    /// Cauchy stress (xx, yy, xy, zz) of a strain (xx, yy, gamma_xy, zz).
    PlaneComponents stress(const PlaneComponents &strain) const
    {
      const double trace = strain[0] + strain[1] + strain[3];
      return {lambda * trace + 2.0 * mu * strain[0], lambda * trace + 2.0 * mu * strain[1],
              mu * strain[2], lambda * trace + 2.0 * mu * strain[3]};
    }

    /// Strain energy density 1/2 sigma : eps.
    double energy_density(const PlaneComponents &strain) const
    {
      const auto s = stress(strain);
      return 0.5 * (s[0] * strain[0] + s[1] * strain[1] + s[2] * strain[2] + s[3] * strain[3]);
    }

    /// Von Mises equivalent stress of a (xx, yy, xy, zz) stress.
    static double von_mises(const PlaneComponents &s)
    {
      const double a = s[0] - s[1], b = s[1] - s[3], c = s[3] - s[0];
      return std::sqrt(0.5 * (a * a + b * b + c * c) + 3.0 * s[2] * s[2]);
    }
  };
} // namespace sphfem::materials
