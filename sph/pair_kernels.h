#pragma once
/**
 * @file sph/pair_kernels.h
 * The arithmetic of one particle pair as pure functions, written once for double and for
 * base::Pack2 (two pairs in one instruction stream, the same bits a lane as on double; see
 * base/simd.h): the pair's geometry, and the contact solution and fluxes of a fluid pair.
 * RiemannHydro (sph/riemann_hydro.h) runs them over its pair lists two pairs at a time; the
 * equations are documented there.
 */
#include <base/simd.h>
#include <sph/kernel.h>
#include <sph/neighbour_search.h>
#include <sph/riemann_contact.h>

#include <array>

namespace sphfem::sph
{
  /**
   * A pair's geometry from r = x_j - x_i (before the periodic wrap) and h_i + h_j: the
   * minimum-image r, d = |r|, e = r / d and g = -dW/dr(d, h_ij), with 1/d and 1/h_ij from one
   * division and no branch. d = 0 gives e = 0 and g = 0 (q = 0, where dW/dr vanishes). T is
   * double or base::Pack2 (two pairs, the same bits a lane).
   */
  template <int dim, typename T>
  SPHFEM_ALWAYS_INLINE void pair_geometry(std::array<T, dim> &r, const T hs, const Periodicity<dim> &periodicity,
                            std::array<T, dim> &e, T &d, T &g)
  {
    // Where a direction is not periodic, period and inverse_period are 0: no correction.
    for (unsigned int c = 0; c < dim; ++c)
      r[c] = r[c] - periodicity.period[c] * base::nearbyint_of(r[c] * periodicity.inverse_period[c]);
    T d2 = r[0] * r[0];
    for (unsigned int c = 1; c < dim; ++c)
      d2 = d2 + r[c] * r[c];
    d             = base::sqrt_of(d2);
    const T inv   = 1.0 / base::max_of(d * hs, T(1e-300));
    const T inv_d = hs * inv;
    g             = -CubicSpline<dim>::template derivative_from_inverse<T>(d, 2.0 * d * inv);
    for (unsigned int c = 0; c < dim; ++c)
      e[c] = inv_d * r[c];
  }

  /// What the fluid pair flux reads of a pair: its geometry and its two particles' states.
  template <int dim, typename T>
  struct FluidPair
  {
    std::array<T, dim>       e;
    T                        d, g;
    std::array<T, dim>       v_i, v_j;
    T                        p_i, p_j, c_i, c_j, rho_i, rho_j, vol_i, vol_j;
    std::array<T, dim>       grad_p_i, grad_p_j;
    std::array<T, dim * dim> grad_v_i, grad_v_j; ///< [a * dim + b] = d v_a / d x_b
    T                        contact_radius;     ///< r-z: (r_i + r_j) / 2; else 1
    T                        unbonded; ///< 1: different bonds or a failed particle (no tension); else 0
  };

  /// The fluxes of a fluid pair: the force on i, the contact power and the continuity terms.
  template <int dim, typename T>
  struct FluidFlux
  {
    std::array<T, dim> force;
    T                  power, density_rate_i, density_rate_j;
  };

  /// The scheme's choices the fluid pair flux takes (the same for every pair).
  struct FluidFluxOptions
  {
    bool   minmod, low_dissipation, rz;
    double shock_switch;
  };

  /**
   * The contact solution of a fluid pair (no strength, acoustic impedances, no remedy, plain
   * forces and continuity: RiemannHydro::compute_pair_fluxes() has the general case and the
   * documentation), written once for double and for base::Pack2: every branch of the scalar
   * form is a select here.
   */
  template <bool second_order, int dim, typename T>
  SPHFEM_ALWAYS_INLINE FluidFlux<dim, T> fluid_pair_flux(const FluidPair<dim, T> &q, const FluidFluxOptions &options)
  {
    T u_i = q.v_i[0] * q.e[0], u_j = q.v_j[0] * q.e[0];
    for (unsigned int c = 1; c < dim; ++c)
      {
        u_i = u_i + q.v_i[c] * q.e[c];
        u_j = u_j + q.v_j[c] * q.e[c];
      }
    T ul = u_i, ur = u_j, pl = q.p_i, pr = q.p_j;
    if constexpr (second_order)
      {
        // The slopes across the pair, r = d e: grad p . r and e . (grad v r).
        std::array<T, dim> r;
        for (unsigned int c = 0; c < dim; ++c)
          r[c] = q.d * q.e[c];
        T sp_i = q.grad_p_i[0] * r[0], sp_j = q.grad_p_j[0] * r[0];
        for (unsigned int c = 1; c < dim; ++c)
          {
            sp_i = sp_i + q.grad_p_i[c] * r[c];
            sp_j = sp_j + q.grad_p_j[c] * r[c];
          }
        T su_i = T(0.0), su_j = T(0.0);
        for (unsigned int a = 0; a < dim; ++a)
          {
            T gi = q.grad_v_i[a * dim] * r[0], gj = q.grad_v_j[a * dim] * r[0];
            for (unsigned int b = 1; b < dim; ++b)
              {
                gi = gi + q.grad_v_i[a * dim + b] * r[b];
                gj = gj + q.grad_v_j[a * dim + b] * r[b];
              }
            su_i = su_i + q.e[a] * gi;
            su_j = su_j + q.e[a] * gj;
          }
        const T    dp    = q.p_j - q.p_i, du = u_j - u_i;
        const auto limit = [&](const T a, const T b) { return options.minmod ? minmod(a, b) : van_leer(a, b); };
        T          rpl   = pl + 0.5 * limit(sp_i, dp);
        T          rpr   = pr - 0.5 * limit(sp_j, dp);
        T          rul   = ul + 0.5 * limit(su_i, du);
        T          rur   = ur - 0.5 * limit(su_j, du);
        if (options.shock_switch > 0.0)
          {
            // A strong compression stays first order.
            const T limit_du = options.shock_switch * base::min_of(q.c_i, q.c_j);
            rpl              = base::select_greater(u_i - u_j, limit_du, pl, rpl);
            rpr              = base::select_greater(u_i - u_j, limit_du, pr, rpr);
            rul              = base::select_greater(u_i - u_j, limit_du, ul, rul);
            rur              = base::select_greater(u_i - u_j, limit_du, ur, rur);
          }
        pl = rpl;
        pr = rpr;
        ul = rul;
        ur = rur;
      }
    const T    z_i  = q.rho_i * q.c_i, z_j = q.rho_j * q.c_j;
    Contact<T> star = acoustic_contact(ul, pl, z_i, ur, pr, z_j);
    if (options.low_dissipation)
      star.pressure = low_dissipation_pressure(ul, pl, z_i, ur, pr, z_j, 0.5 * (q.c_i + q.c_j));
    // Unbonded: compression only (a NaN stays, for the instability checks).
    star.pressure = base::select_greater(q.unbonded, T(0.5),
                                         base::select_less(star.pressure, T(0.0), T(0.0), star.pressure),
                                         star.pressure);

    T weight = 2.0 * q.vol_i * q.vol_j * q.g;
    if (options.rz)
      weight = weight * q.contact_radius;
    FluidFlux<dim, T> out;
    out.power = T(0.0);
    for (unsigned int c = 0; c < dim; ++c)
      {
        out.force[c] = weight * (-star.pressure * q.e[c]);
        out.power    = out.power + out.force[c] * (star.velocity * q.e[c]);
      }
    out.density_rate_i = 2.0 * q.rho_i * q.vol_j * (u_i - star.velocity) * q.g;
    out.density_rate_j = 2.0 * q.rho_j * q.vol_i * (star.velocity - u_j) * q.g;
    return out;
  }
} // namespace sphfem::sph
