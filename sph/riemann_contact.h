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
#include <base/simd.h>

#include <algorithm>
#include <cmath>

namespace sphfem::sph
{
  /// The contact state; T is double, or base::Pack2 for two pairs at once (base/simd.h).
  template <typename T>
  struct Contact
  {
    T velocity; ///< U*, along e
    T pressure; ///< p*
  };
  using ContactSolution = Contact<double>;

  template <typename T>
  inline Contact<T> acoustic_contact(const T u_i, const T p_i, const T z_i, const T u_j, const T p_j, const T z_j)
  {
    const T inv = 1.0 / (z_i + z_j);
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
  template <typename T>
  inline T low_dissipation_pressure(const T u_i, const T p_i, const T z_i, const T u_j, const T p_j,
                                    const T z_j, const T c_mean)
  {
    const T du   = u_i - u_j; // > 0: compression
    const T beta = base::min_of(3.0 * base::max_of(du / c_mean, T(0.0)), T(1.0));
    return (z_j * p_i + z_i * p_j + beta * z_i * z_j * du) / (z_i + z_j);
  }

  /// Slope limiters on a particle slope a and the pair difference b (both across the pair).
  /// Written as selects, without a branch: the signs of the slopes are random from pair to
  /// pair in a noisy field, and a mispredicted branch costs more than the select.
  /// T is double or base::Pack2.
  template <typename T>
  inline T minmod(const T a, const T b)
  {
    // Of two numbers of one sign, the one nearer zero.
    const T nearer = base::select_less(base::abs_of(a), base::abs_of(b), a, b);
    return base::select_greater(a * b, T(0.0), nearer, T(0.0));
  }

  template <typename T>
  inline T van_leer(const T a, const T b)
  {
    const T ab = a * b;
    return base::select_greater(ab, T(0.0), 2.0 * ab, T(0.0)) / base::select_greater(ab, T(0.0), a + b, T(1.0));
  }
} // namespace sphfem::sph
