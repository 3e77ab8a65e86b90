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
    std::array<T, dim * dim> b_i, b_j; ///< the kernel corrections B = M^-1 (corrected forces or continuity)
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
    bool         corrected_forces     = false; ///< (second order) forces on (B_i + B_j) e / 2
    bool         corrected_continuity = false; ///< (second order) continuity with B e g
  };

  /**
   * The corrected forces' traction (second order, a bonded pair): the pair's stress sigma_bar
   * (the mean of the reconstructed stresses) acting on e~ = (B_i + B_j) e / 2, its traction on
   * the contact face e replaced by the contact solution's t*:
   * t = sigma_bar e~ + (e.e~) dt + (dt.e~) e - (dt.e)(e.e~) e, dt = t* - sigma_bar e.
   * sigma_bar and B are [a * dim + b]; the operations are those of the tensor expression in
   * RiemannHydro::compute_pair_fluxes(), in its order.
   */
  template <int dim, typename T>
  SPHFEM_ALWAYS_INLINE std::array<T, dim> corrected_traction(const std::array<T, dim * dim> &sigma_bar,
                                                             const std::array<T, dim> &      e,
                                                             const std::array<T, dim * dim> &b_i,
                                                             const std::array<T, dim * dim> &b_j,
                                                             const std::array<T, dim> &      traction)
  {
    const auto row_times = [](const std::array<T, dim * dim> &m, const unsigned int a, const std::array<T, dim> &x) {
      T y = m[a * dim] * x[0];
      for (unsigned int b = 1; b < dim; ++b)
        y = y + m[a * dim + b] * x[b];
      return y;
    };
    const auto dot = [](const std::array<T, dim> &x, const std::array<T, dim> &y) {
      T z = x[0] * y[0];
      for (unsigned int c = 1; c < dim; ++c)
        z = z + x[c] * y[c];
      return z;
    };
    std::array<T, dim * dim> b_sum;
    for (unsigned int k = 0; k < dim * dim; ++k)
      b_sum[k] = b_i[k] + b_j[k];
    std::array<T, dim> et, dt;
    for (unsigned int a = 0; a < dim; ++a)
      {
        et[a] = 0.5 * row_times(b_sum, a, e);
        dt[a] = traction[a] - row_times(sigma_bar, a, e);
      }
    const T ee = dot(e, et), dt_et = dot(dt, et), dt_e = dot(dt, e);
    std::array<T, dim> t;
    for (unsigned int a = 0; a < dim; ++a)
      t[a] = row_times(sigma_bar, a, et) + ee * dt[a] + dt_et * e[a] - (dt_e * ee) * e[a];
    return t;
  }

  /// The corrected continuity terms (second order): drho_s/dt's pair term
  /// -/+ 2 rho_s V_other g (v* - v_s) . (B_s e) for s = i (-) and s = j (+).
  template <int dim, typename T>
  SPHFEM_ALWAYS_INLINE T corrected_density_rate(const T sign_two_rho, const T vol_other, const T g,
                                                const std::array<T, dim> &v_star, const std::array<T, dim> &v,
                                                const std::array<T, dim * dim> &b, const std::array<T, dim> &e)
  {
    std::array<T, dim> be; // B e
    for (unsigned int a = 0; a < dim; ++a)
      {
        be[a] = b[a * dim] * e[0];
        for (unsigned int c = 1; c < dim; ++c)
          be[a] = be[a] + b[a * dim + c] * e[c];
      }
    T dot = (v_star[0] - v[0]) * be[0];
    for (unsigned int a = 1; a < dim; ++a)
      dot = dot + (v_star[a] - v[a]) * be[a];
    return sign_two_rho * vol_other * g * dot;
  }

  /**
   * The normal contact of a pair whose reconstructed states are (ul, pl) and (ur, pr): acoustic
   * or two-shock impedances, the low-dissipation pressure if chosen, and for an unbonded pair
   * (different bodies or a failed particle) compression only (a NaN stays, for the
   * instability checks).
   */
  template <int dim, typename T>
  SPHFEM_ALWAYS_INLINE Contact<T> normal_contact(const FluidPair<dim, T> &q, const T ul, const T pl, const T ur,
                                                 const T pr, const FluidFluxOptions &options)
  {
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
    star.pressure = base::select_greater(q.unbonded, T(0.5),
                                         base::select_less(star.pressure, T(0.0), T(0.0), star.pressure),
                                         star.pressure);
    return star;
  }

  /**
   * The contact solution of a fluid pair (no strength, acoustic or two-shock impedances, no
   * remedy; plain or kernel-corrected forces and continuity: RiemannHydro::compute_pair_fluxes()
   * has the general case and the documentation), written once for double and for base::Pack2:
   * every branch of the scalar form is a select here.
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
    const Contact<T> star = normal_contact(q, ul, pl, ur, pr, options);

    std::array<T, dim> traction;
    for (unsigned int c = 0; c < dim; ++c)
      traction[c] = -star.pressure * q.e[c];
    if constexpr (second_order)
      if (options.corrected_forces)
        {
          // A fluid's sigma_bar: -(p_l + p_r) / 2 on the diagonal.
          std::array<T, dim * dim> sigma_bar;
          for (unsigned int a = 0; a < dim; ++a)
            for (unsigned int b = 0; b < dim; ++b)
              sigma_bar[a * dim + b] = a == b ? -0.5 * (pl + pr) : T(0.0);
          const auto t = corrected_traction<dim>(sigma_bar, q.e, q.b_i, q.b_j, traction);
          for (unsigned int c = 0; c < dim; ++c)
            traction[c] = base::select_greater(q.unbonded, T(0.5), traction[c], t[c]);
        }

    T weight = 2.0 * q.vol_i * q.vol_j * q.g;
    if (options.rz)
      weight = weight * q.contact_radius;
    FluidFlux<dim, T> out;
    out.power = T(0.0);
    for (unsigned int c = 0; c < dim; ++c)
      {
        out.force[c] = weight * traction[c];
        out.power    = out.power + out.force[c] * (star.velocity * q.e[c]);
      }
    if (second_order && options.corrected_continuity)
      {
        // v*: the contact solution's normal velocity and the mean tangential velocity.
        T sum_e = (q.v_i[0] + q.v_j[0]) * q.e[0];
        for (unsigned int c = 1; c < dim; ++c)
          sum_e = sum_e + (q.v_i[c] + q.v_j[c]) * q.e[c];
        std::array<T, dim> vs;
        for (unsigned int c = 0; c < dim; ++c)
          vs[c] = star.velocity * q.e[c] + 0.5 * ((q.v_i[c] + q.v_j[c]) - sum_e * q.e[c]);
        out.density_rate_i = corrected_density_rate<dim>(-2.0 * q.rho_i, q.vol_j, q.g, vs, q.v_i, q.b_i, q.e);
        out.density_rate_j = corrected_density_rate<dim>(2.0 * q.rho_j, q.vol_i, q.g, vs, q.v_j, q.b_j, q.e);
      }
    else
      {
        out.density_rate_i = 2.0 * q.rho_i * q.vol_j * (u_i - star.velocity) * q.g;
        out.density_rate_j = 2.0 * q.rho_j * q.vol_i * (star.velocity - u_j) * q.g;
      }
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
   * remedy; plain or corrected forces and continuity; RiemannHydro::compute_pair_fluxes() documents the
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
    // Corrected forces: the pair's stress sigma_bar, the mean of the reconstructed stresses.
    std::array<T, 4> sigma_bar;
    if (second_order && options.corrected_forces)
      {
        const T mean_p = -0.5 * (pl + pr);
        sigma_bar[0]   = mean_p + 0.5 * (dl[0] + dr[0]);
        sigma_bar[3]   = mean_p + 0.5 * (dl[1] + dr[1]);
        sigma_bar[1]   = T(0.0) + 0.5 * (dl[2] + dr[2]);
        sigma_bar[2]   = sigma_bar[1];
      }
    // The normal stress -p + e.S.e meets at the contact; tau = S e - (e.S.e) e.
    const T se_i[2] = {dl[0] * e[0] + dl[2] * e[1], dl[2] * e[0] + dl[1] * e[1]};
    const T se_j[2] = {dr[0] * e[0] + dr[2] * e[1], dr[2] * e[0] + dr[1] * e[1]};
    const T sn_i = se_i[0] * e[0] + se_i[1] * e[1], sn_j = se_j[0] * e[0] + se_j[1] * e[1];
    pl = pl - sn_i;
    pr = pr - sn_j;
    const T tau_i[2] = {se_i[0] - sn_i * e[0], se_i[1] - sn_i * e[1]};
    const T tau_j[2] = {se_j[0] - sn_j * e[0], se_j[1] - sn_j * e[1]};

    // (Unbonded: no shear either, below.)
    const Contact<T> star = normal_contact(q, ul, pl, ur, pr, options);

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

    if (second_order && options.corrected_forces)
      {
        const auto t = corrected_traction<2>(sigma_bar, e, q.b_i, q.b_j, {traction[0], traction[1]});
        for (unsigned int c = 0; c < 2; ++c)
          traction[c] = base::select_greater(q.unbonded, T(0.5), traction[c], t[c]);
      }

    T weight = 2.0 * q.vol_i * q.vol_j * q.g;
    if (options.rz)
      weight = weight * q.contact_radius;
    SolidFlux<T> out;
    for (unsigned int c = 0; c < 2; ++c)
      out.force[c] = weight * traction[c];
    out.power  = out.force[0] * v_star[0] + out.force[1] * v_star[1];
    out.v_star = {v_star[0], v_star[1]};
    if (second_order && options.corrected_continuity)
      {
        out.density_rate_i = corrected_density_rate<2>(-2.0 * q.rho_i, q.vol_j, q.g, out.v_star, q.v_i, q.b_i, e);
        out.density_rate_j = corrected_density_rate<2>(2.0 * q.rho_j, q.vol_i, q.g, out.v_star, q.v_j, q.b_j, e);
      }
    else
      {
        out.density_rate_i = 2.0 * q.rho_i * q.vol_j * (ui - star.velocity) * q.g;
        out.density_rate_j = 2.0 * q.rho_j * q.vol_i * (star.velocity - uj) * q.g;
      }
    return out;
  }
} // namespace sphfem::sph
