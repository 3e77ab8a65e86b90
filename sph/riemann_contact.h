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
   * A side's shock speed relative to its unshocked state, W(c, du) = c + s du (a linear
   * Us-up law, quadratic = 0) or s du + sqrt(c^2 + (s du)^2) (quadratic = 1: the ideal gas's
   * exact law), as numbers, so that the lanes of a Pack2 may hold different materials
   * (materials::ShockLaw is the same law with a bool).
   */
  template <typename T>
  struct ShockSpeed
  {
    T slope;
    T quadratic; ///< 1: quadratic, 0: linear
  };

  /// W(c, du) of `law`; with any_quadratic false every lane is taken as linear (no square root).
  template <typename T>
  SPHFEM_ALWAYS_INLINE T shock_speed_of(const ShockSpeed<T> &law, const T c, const T du, const bool any_quadratic)
  {
    const T sdu = law.slope * du;
    if (!any_quadratic)
      return c + sdu;
    return base::select_greater(law.quadratic, T(0.5), sdu + base::sqrt_of(c * c + sdu * sdu), c + sdu);
  }

  /**
   * Two-shock approximation: Z_i = rho_i W_i(max(U_i - U*, 0)), Z_j = rho_j W_j(max(U* - U_j, 0)),
   * `passes` fixed-point passes starting from the acoustic impedances; a pass whose new
   * impedances differ from the last by <= 1e-12 of themselves is the last, and where neither
   * side is shocked after the acoustic solution (both jumps 0) the acoustic impedances stand.
   * On base::Pack2 a lane that is done keeps its values while the other goes on (the lanes are
   * the scalar results, bit for bit); z_i, z_j return the impedances of the solution.
   * any_quadratic: whether a lane may hold a quadratic law (false: none computes the root).
   */
  template <typename T>
  SPHFEM_ALWAYS_INLINE Contact<T> shock_contact(const T              u_i,
                                                const T              p_i,
                                                const T              rho_i,
                                                const T              c_i,
                                                const ShockSpeed<T> &law_i,
                                                const T              u_j,
                                                const T              p_j,
                                                const T              rho_j,
                                                const T              c_j,
                                                const ShockSpeed<T> &law_j,
                                                const unsigned int   passes,
                                                const bool           any_quadratic,
                                                T &                  z_i,
                                                T &                  z_j)
  {
    z_i            = rho_i * c_i;
    z_j            = rho_j * c_j;
    Contact<T> sol = acoustic_contact(u_i, p_i, z_i, u_j, p_j, z_j);
    T          done(0.0); // 1 in a lane whose solution stands
    for (unsigned int k = 0; k < passes; ++k)
      {
        const T du_i = base::max_of(u_i - sol.velocity, T(0.0));
        const T du_j = base::max_of(sol.velocity - u_j, T(0.0));
        if (k == 0) // neither side shocked (du >= 0: the sum is 0 where both are)
          done = base::select_greater(du_i + du_j, T(0.0), T(0.0), T(1.0));
        if (base::all_greater(done, 0.5))
          break;
        const T zi_new = rho_i * shock_speed_of(law_i, c_i, du_i, any_quadratic);
        const T zj_new = rho_j * shock_speed_of(law_j, c_j, du_j, any_quadratic);
        // 1 where |z_new - z| <= 1e-12 z_new on both sides.
        const T converged = base::select_greater(base::abs_of(zi_new - z_i), 1e-12 * zi_new, T(0.0), T(1.0)) *
                            base::select_greater(base::abs_of(zj_new - z_j), 1e-12 * zj_new, T(0.0), T(1.0));
        z_i                   = base::select_greater(done, T(0.5), z_i, zi_new);
        z_j                   = base::select_greater(done, T(0.5), z_j, zj_new);
        const Contact<T> next = acoustic_contact(u_i, p_i, z_i, u_j, p_j, z_j);
        sol.velocity          = base::select_greater(done, T(0.5), sol.velocity, next.velocity);
        sol.pressure          = base::select_greater(done, T(0.5), sol.pressure, next.pressure);
        done                  = base::max_of(done, converged);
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
