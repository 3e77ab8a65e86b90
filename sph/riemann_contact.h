#pragma once
/**
 * @file sph/riemann_contact.h
 * The pairwise Riemann problem of Parshikov & Medin (2002) as a pure function: two states (normal
 * velocity U^R along e = (r_j - r_i)/|r_j - r_i|, pressure p, impedance Z = rho C) meet at the
 * contact point; the acoustic (linearised) solution is
 *
 *   U* = (Z_i U_i + Z_j U_j + p_i - p_j) / (Z_i + Z_j),
 *   p* = (Z_j p_i + Z_i p_j - Z_i Z_j (U_j - U_i)) / (Z_i + Z_j),
 *
 * (the paper's eq. 12 with its typo corrected, DESIGN.md §1). With the shock-impedance option
 * each side's Z is rho W(du), W the shock speed of that side's EOS for its velocity jump du, found
 * by a few fixed-point passes (two-shock approximation). The low-dissipation variant (Zhang, Hu &
 * Adams 2017) keeps the pressure average and scales the dissipative term by
 * beta = min(3 max(dU / c_mean, 0), 1), so expansion and smooth flow carry no dissipation.
 */
#include <algorithm>
#include <cmath>

namespace sphfem::sph
{
  struct ContactSolution
  {
    double velocity; ///< U*, along e
    double pressure; ///< p*
  };

  inline ContactSolution acoustic_contact(const double u_i,
                                          const double p_i,
                                          const double z_i,
                                          const double u_j,
                                          const double p_j,
                                          const double z_j)
  {
    const double inv = 1.0 / (z_i + z_j);
    return {(z_i * u_i + z_j * u_j + p_i - p_j) * inv,
            (z_j * p_i + z_i * p_j - z_i * z_j * (u_j - u_i)) * inv};
  }

  /**
   * Two-shock approximation: Z_i = rho_i W_i(max(U_i - U*, 0)), Z_j = rho_j W_j(max(U* - U_j, 0)),
   * `passes` fixed-point passes starting from the acoustic impedances. `shock_speed_i(c, du)` is
   * the EOS's shock speed relative to the unshocked side.
   */
  template <typename ShockSpeedI, typename ShockSpeedJ>
  ContactSolution shock_contact(const double        u_i,
                                const double        p_i,
                                const double        rho_i,
                                const double        c_i,
                                const ShockSpeedI & shock_speed_i,
                                const double        u_j,
                                const double        p_j,
                                const double        rho_j,
                                const double        c_j,
                                const ShockSpeedJ & shock_speed_j,
                                const unsigned int  passes,
                                double &            z_i,
                                double &            z_j)
  {
    z_i                 = rho_i * c_i;
    z_j                 = rho_j * c_j;
    ContactSolution sol = acoustic_contact(u_i, p_i, z_i, u_j, p_j, z_j);
    for (unsigned int k = 0; k < passes; ++k)
      {
        const double du_i = std::max(u_i - sol.velocity, 0.0);
        const double du_j = std::max(sol.velocity - u_j, 0.0);
        if (du_i == 0.0 && du_j == 0.0 && k == 0)
          break; // neither side is shocked: the acoustic impedances stand
        const double zi_new = rho_i * shock_speed_i(c_i, du_i);
        const double zj_new = rho_j * shock_speed_j(c_j, du_j);
        const bool   converged =
          std::abs(zi_new - z_i) <= 1e-12 * zi_new && std::abs(zj_new - z_j) <= 1e-12 * zj_new;
        z_i = zi_new;
        z_j = zj_new;
        sol = acoustic_contact(u_i, p_i, z_i, u_j, p_j, z_j);
        if (converged)
          break;
      }
    return sol;
  }

  /// The low-dissipation pressure of Zhang, Hu & Adams (2017).
  inline double low_dissipation_pressure(const double u_i,
                                         const double p_i,
                                         const double z_i,
                                         const double u_j,
                                         const double p_j,
                                         const double z_j,
                                         const double c_mean)
  {
    const double du   = u_i - u_j; // > 0: compression
    const double beta = std::min(3.0 * std::max(du / c_mean, 0.0), 1.0);
    return (z_j * p_i + z_i * p_j + beta * z_i * z_j * du) / (z_i + z_j);
  }

  /// Slope limiters on a particle slope a and the pair difference b (both across the pair).
  inline double minmod(const double a, const double b)
  {
    if (a * b <= 0.0)
      return 0.0;
    return a > 0.0 ? std::min(a, b) : std::max(a, b);
  }

  inline double van_leer(const double a, const double b)
  {
    const double ab = a * b;
    return ab > 0.0 ? 2.0 * ab / (a + b) : 0.0;
  }
} // namespace sphfem::sph
