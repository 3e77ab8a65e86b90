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
    ShockSpeed<T>            shock_i, shock_j;   ///< the shock laws (with FluidFluxOptions::shock)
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
    bool         minmod, low_dissipation, rz;
    double       shock_switch;
    bool         shock = false;         ///< the two-shock impedances (shock_contact()), else acoustic
    unsigned int shock_passes  = 3;     ///< with shock
    bool         any_quadratic = false; ///< with shock: a lane may hold a quadratic law
  };

  /**
   * The contact solution of a fluid pair (no strength, acoustic or two-shock impedances, no
   * remedy, plain forces and continuity: RiemannHydro::compute_pair_fluxes() has the general
   * case and the documentation), written once for double and for base::Pack2: every branch of
   * the scalar form is a select here.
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
    T          z_i, z_j;
    Contact<T> star;
    if (options.shock)
      star = shock_contact(ul, pl, q.rho_i, q.c_i, q.shock_i, ur, pr, q.rho_j, q.c_j, q.shock_j,
                           options.shock_passes, options.any_quadratic, z_i, z_j);
    else
      {
        z_i  = q.rho_i * q.c_i;
        z_j  = q.rho_j * q.c_j;
        star = acoustic_contact(ul, pl, z_i, ur, pr, z_j);
      }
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

namespace sphfem::sph
{
  /// What the solid pair flux reads (plane or r-z, dim = 2): the fluid pair's data and each
  /// side's deviator (xx, yy, xy), its gradients and its shear impedance Z_s = sqrt(rho G)
  /// (0 where fluid or failed).
  template <typename T>
  struct SolidPair : FluidPair<2, T>
  {
    std::array<T, 3>    s_i, s_j;   ///< the deviators' xx, yy, xy
    std::array<T, 6>    gs_i, gs_j; ///< their gradients: [2 m + c] = d s_m / d x_c (m: xx, yy, xy)
    T                   zs_i, zs_j; ///< shear impedances
  };

  /// The fluxes of a solid pair: the fluid ones and the contact velocity v*.
  template <typename T>
  struct SolidFlux : FluidFlux<2, T>
  {
    std::array<T, 2> v_star;
  };

  /**
   * The contact solution of a solid pair in 2D (strength, acoustic or two-shock impedances, no
   * remedy, plain forces and continuity; RiemannHydro::compute_pair_fluxes() documents the
   * equations and has the general case): second order reconstructs p, U, the deviator and the
   * velocity vector to the contact (unless the shock switch holds the pair at first order);
   * the normal problem takes p - e.S.e as its pressure, the tangential one the shear
   * impedances (a bonded pair of which one side has shear strength), else the mean tangential
   * velocity. Written once for double and base::Pack2, every branch a select.
   */
  template <bool second_order, typename T>
  SPHFEM_ALWAYS_INLINE SolidFlux<T> solid_pair_flux(const SolidPair<T> &q, const FluidFluxOptions &options)
  {
    const auto &e  = q.e;
    const T     ui = q.v_i[0] * e[0] + q.v_i[1] * e[1], uj = q.v_j[0] * e[0] + q.v_j[1] * e[1];
    T           ul = ui, ur = uj, pl = q.p_i, pr = q.p_j;
    std::array<T, 3> dl = q.s_i, dr = q.s_j;
    std::array<T, 2> vel_l = q.v_i, vel_r = q.v_j;
    if constexpr (second_order)
      {
        const T r[2] = {q.d * e[0], q.d * e[1]};
        const auto limit = [&](const T a, const T b) { return options.minmod ? minmod(a, b) : van_leer(a, b); };
        // Held at first order by the shock switch (a strong compression): where keep > 0.5.
        T keep = T(0.0);
        if (options.shock_switch > 0.0)
          keep = base::select_greater(ui - uj, options.shock_switch * base::min_of(q.c_i, q.c_j), T(1.0), T(0.0));
        const auto take = [&](T &value, const T reconstructed) {
          value = base::select_greater(keep, T(0.5), value, reconstructed);
        };
        for (unsigned int m = 0; m < 3; ++m)
          {
            const T d  = q.s_j[m] - q.s_i[m];
            const T si = q.gs_i[2 * m] * r[0] + q.gs_i[2 * m + 1] * r[1];
            const T sj = q.gs_j[2 * m] * r[0] + q.gs_j[2 * m + 1] * r[1];
            take(dl[m], q.s_i[m] + 0.5 * limit(si, d));
            take(dr[m], q.s_j[m] - 0.5 * limit(sj, d));
          }
        T gvi[2], gvj[2];
        for (unsigned int a = 0; a < 2; ++a)
          {
            gvi[a] = q.grad_v_i[2 * a] * r[0] + q.grad_v_i[2 * a + 1] * r[1];
            gvj[a] = q.grad_v_j[2 * a] * r[0] + q.grad_v_j[2 * a + 1] * r[1];
            const T d = q.v_j[a] - q.v_i[a];
            take(vel_l[a], q.v_i[a] + 0.5 * limit(gvi[a], d));
            take(vel_r[a], q.v_j[a] - 0.5 * limit(gvj[a], d));
          }
        const T dp = q.p_j - q.p_i, du = uj - ui;
        const T spi = q.grad_p_i[0] * r[0] + q.grad_p_i[1] * r[1];
        const T spj = q.grad_p_j[0] * r[0] + q.grad_p_j[1] * r[1];
        const T sui = e[0] * gvi[0] + e[1] * gvi[1], suj = e[0] * gvj[0] + e[1] * gvj[1];
        take(pl, q.p_i + 0.5 * limit(spi, dp));
        take(pr, q.p_j - 0.5 * limit(spj, dp));
        take(ul, ui + 0.5 * limit(sui, du));
        take(ur, uj - 0.5 * limit(suj, du));
      }
    // The normal stress -p + e.S.e meets at the contact; tau = S e - (e.S.e) e.
    const T se_i[2] = {dl[0] * e[0] + dl[2] * e[1], dl[2] * e[0] + dl[1] * e[1]};
    const T se_j[2] = {dr[0] * e[0] + dr[2] * e[1], dr[2] * e[0] + dr[1] * e[1]};
    const T sn_i = se_i[0] * e[0] + se_i[1] * e[1], sn_j = se_j[0] * e[0] + se_j[1] * e[1];
    pl = pl - sn_i;
    pr = pr - sn_j;
    const T tau_i[2] = {se_i[0] - sn_i * e[0], se_i[1] - sn_i * e[1]};
    const T tau_j[2] = {se_j[0] - sn_j * e[0], se_j[1] - sn_j * e[1]};

    T          z_i, z_j;
    Contact<T> star;
    if (options.shock)
      star = shock_contact(ul, pl, q.rho_i, q.c_i, q.shock_i, ur, pr, q.rho_j, q.c_j, q.shock_j,
                           options.shock_passes, options.any_quadratic, z_i, z_j);
    else
      {
        z_i  = q.rho_i * q.c_i;
        z_j  = q.rho_j * q.c_j;
        star = acoustic_contact(ul, pl, z_i, ur, pr, z_j);
      }
    if (options.low_dissipation)
      star.pressure = low_dissipation_pressure(ul, pl, z_i, ur, pr, z_j, 0.5 * (q.c_i + q.c_j));
    // Unbonded: compression only, no shear.
    star.pressure = base::select_greater(q.unbonded, T(0.5),
                                         base::select_less(star.pressure, T(0.0), T(0.0), star.pressure),
                                         star.pressure);

    T traction[2], v_star[2];
    const T dot_l = vel_l[0] * e[0] + vel_l[1] * e[1], dot_r = vel_r[0] * e[0] + vel_r[1] * e[1];
    const T zs    = q.zs_i + q.zs_j;
    const T inv   = 1.0 / zs; // used only where zs > 0
    // The shear contact where the pair is bonded and has shear strength (shear > 0.5).
    const T shear = base::select_greater(q.unbonded, T(0.5), T(0.0), base::select_greater(zs, T(0.0), T(1.0), T(0.0)));
    for (unsigned int c = 0; c < 2; ++c)
      {
        traction[c]  = -star.pressure * e[c];
        v_star[c]    = star.velocity * e[c];
        const T wi   = vel_l[c] - dot_l * e[c], wj = vel_r[c] - dot_r * e[c];
        const T v_sh = v_star[c] + (q.zs_i * wi + q.zs_j * wj + tau_j[c] - tau_i[c]) * inv;
        const T t_sh = traction[c] + (q.zs_j * tau_i[c] + q.zs_i * tau_j[c] + q.zs_i * q.zs_j * (wj - wi)) * inv;
        v_star[c]    = base::select_greater(shear, T(0.5), v_sh, v_star[c] + 0.5 * (wi + wj));
        traction[c]  = base::select_greater(shear, T(0.5), t_sh, traction[c]);
      }

    T weight = 2.0 * q.vol_i * q.vol_j * q.g;
    if (options.rz)
      weight = weight * q.contact_radius;
    SolidFlux<T> out;
    for (unsigned int c = 0; c < 2; ++c)
      out.force[c] = weight * traction[c];
    out.power          = out.force[0] * v_star[0] + out.force[1] * v_star[1];
    out.v_star         = {v_star[0], v_star[1]};
    out.density_rate_i = 2.0 * q.rho_i * q.vol_j * (ui - star.velocity) * q.g;
    out.density_rate_j = 2.0 * q.rho_j * q.vol_i * (star.velocity - uj) * q.g;
    return out;
  }
} // namespace sphfem::sph
