// The pairwise contact solution (DESIGN.md §3) and its shock-impedance option.
#include <materials/eos.h>
#include <sph/riemann_contact.h>

#include <gtest/gtest.h>

#include "../bit_pattern.h"

#include <random>

using namespace sphfem;

using testing_support::bits;

TEST(AcousticContact, SatisfiesBothCharacteristicRelations)
{
  // p* - p_i = Z_i (U_i - U*) and p* - p_j = Z_j (U* - U_j): the corrected eq. (12).
  const double ui = 3.0, pi = 2.0, zi = 5.0, uj = -1.0, pj = 7.0, zj = 11.0;
  const auto   s  = sph::acoustic_contact(ui, pi, zi, uj, pj, zj);
  EXPECT_NEAR(s.pressure - pi, zi * (ui - s.velocity), 1e-12);
  EXPECT_NEAR(s.pressure - pj, zj * (s.velocity - uj), 1e-12);
}

TEST(AcousticContact, SymmetricUnderExchange)
{
  // Seen from j (e reversed), U* changes sign and p* is the same.
  const auto a = sph::acoustic_contact(0.3, 1.0, 2.0, -0.2, 0.5, 3.0);
  const auto b = sph::acoustic_contact(0.2, 0.5, 3.0, -0.3, 1.0, 2.0);
  EXPECT_NEAR(a.velocity, -b.velocity, 1e-14);
  EXPECT_NEAR(a.pressure, b.pressure, 1e-14);
}

TEST(AcousticContact, UniformStateIsUnchanged)
{
  const auto s = sph::acoustic_contact(0.7, 4.0, 2.0, 0.7, 4.0, 9.0);
  EXPECT_NEAR(s.velocity, 0.7, 1e-14);
  EXPECT_NEAR(s.pressure, 4.0, 1e-14);
}

TEST(ShockContact, SteelOnSteelAt720MetresPerSecondGivesTheHugoniotPressure)
{
  // Symmetric impact: each side is shocked by u_p = 360 m/s. Acoustic: rho0 c0 u_p = 13.0 GPa;
  // Hugoniot: rho0 (c0 + s u_p) u_p = 14.5 GPa (Spheral steel) / 14.6 GPa (Howell & Ball).
  // The published figures have three digits: +-0.05 GPa.
  for (const auto &[steel, published] :
       {std::pair{materials::MieGruneisen{7900, 4570, 1.49, 1.93}, 14.5e9},
        std::pair{materials::MieGruneisen{7900, 4600, 1.49, 2.17}, 14.6e9}})
    {
      const double up       = 360.0;
      const double hugoniot = steel.rho0 * (steel.c0 + steel.s * up) * up;
      const auto   acoustic = sph::acoustic_contact(up, 0.0, steel.rho0 * steel.c0, -up, 0.0,
                                                    steel.rho0 * steel.c0);
      EXPECT_NEAR(acoustic.pressure, steel.rho0 * steel.c0 * up, 1.0);
      const auto w = steel.shock_law();
      const sph::ShockSpeed<double> law{w.slope, w.quadratic ? 1.0 : 0.0};
      double zi, zj;
      const auto s = sph::shock_contact(up, 0.0, steel.rho0, steel.c0, law, -up, 0.0, steel.rho0,
                                        steel.c0, law, 3, w.quadratic, zi, zj);
      EXPECT_NEAR(s.velocity, 0.0, 1e-9);
      EXPECT_NEAR(s.pressure / hugoniot, 1.0, 1e-12);
      EXPECT_NEAR(s.pressure, published, 0.05e9);
    }
}

TEST(ShockContact, StrongGasShockMatchesRankineHugoniot)
{
  // Noh: cold gamma = 5/3 gas hitting its mirror image at 1: p* = rho (gamma + 1)/2 u^2 = 4/3.
  const materials::IdealGas gas{5.0 / 3.0};
  const auto w = gas.shock_law();
  const sph::ShockSpeed<double> law{w.slope, w.quadratic ? 1.0 : 0.0};
  double zi, zj;
  const auto s = sph::shock_contact(1.0, 0.0, 1.0, 1e-8, law, -1.0, 0.0, 1.0, 1e-8, law, 3, true, zi, zj);
  EXPECT_NEAR(s.pressure, 4.0 / 3.0, 1e-6);
}

namespace
{
  /// The two-shock passes as a loop with early exits (the algorithm's definition; the library's
  /// form replaces the exits by per-lane masks).
  sph::ContactSolution shock_contact_with_branches(const double u_i, const double p_i, const double rho_i,
                                                   const double c_i, const materials::ShockLaw &w_i,
                                                   const double u_j, const double p_j, const double rho_j,
                                                   const double c_j, const materials::ShockLaw &w_j,
                                                   const unsigned int passes, double &z_i, double &z_j)
  {
    z_i      = rho_i * c_i;
    z_j      = rho_j * c_j;
    auto sol = sph::acoustic_contact(u_i, p_i, z_i, u_j, p_j, z_j);
    for (unsigned int k = 0; k < passes; ++k)
      {
        const double du_i = std::max(u_i - sol.velocity, 0.0);
        const double du_j = std::max(sol.velocity - u_j, 0.0);
        if (du_i == 0.0 && du_j == 0.0 && k == 0)
          break;
        const double zi_new = rho_i * w_i(c_i, du_i);
        const double zj_new = rho_j * w_j(c_j, du_j);
        const bool   converged =
          std::abs(zi_new - z_i) <= 1e-12 * zi_new && std::abs(zj_new - z_j) <= 1e-12 * zj_new;
        z_i = zi_new;
        z_j = zj_new;
        sol = sph::acoustic_contact(u_i, p_i, z_i, u_j, p_j, z_j);
        if (converged)
          break;
      }
    return sol;
  }
} // namespace

TEST(ShockContact, MaskedPassesGiveTheBitsOfTheLoopWithExits)
{
  // Random states of steel-like and gas-like sides, compressing and separating (no shock),
  // equal states (converged at once), 1 to 8 passes: the same bits, impedances included.
  std::mt19937                           rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.5, 2.0);
  unsigned int                           n_unshocked = 0;
  for (unsigned int n = 0; n < 4000; ++n)
    {
      const materials::ShockLaw w_i{1.0 + 0.5 * pos(rng), u(rng) > 0.0}, w_j{1.0 + 0.5 * pos(rng), u(rng) > 0.0};
      const sph::ShockSpeed<double> l_i{w_i.slope, w_i.quadratic ? 1.0 : 0.0}, l_j{w_j.slope, w_j.quadratic ? 1.0 : 0.0};
      const double u_i = u(rng), u_j = n % 7 == 0 ? u_i : u(rng), p_i = pos(rng), p_j = n % 7 == 0 ? p_i : pos(rng);
      const double rho_i = pos(rng), rho_j = pos(rng), c_i = 3.0 * pos(rng), c_j = 3.0 * pos(rng);
      const unsigned int passes = 1 + n % 8;
      double             zi_a, zj_a, zi_b, zj_b;
      const auto a = shock_contact_with_branches(u_i, p_i, rho_i, c_i, w_i, u_j, p_j, rho_j, c_j, w_j, passes, zi_a, zj_a);
      const auto b = sph::shock_contact(u_i, p_i, rho_i, c_i, l_i, u_j, p_j, rho_j, c_j, l_j, passes,
                                        w_i.quadratic || w_j.quadratic, zi_b, zj_b);
      EXPECT_EQ(bits(a.velocity), bits(b.velocity));
      EXPECT_EQ(bits(a.pressure), bits(b.pressure));
      EXPECT_EQ(bits(zi_a), bits(zi_b));
      EXPECT_EQ(bits(zj_a), bits(zj_b));
      n_unshocked += zi_a == rho_i * c_i && zj_a == rho_j * c_j;
    }
  // Both exits were taken: some pairs kept the acoustic impedances.
  EXPECT_GT(n_unshocked, 100u);
  EXPECT_LT(n_unshocked, 3900u);
}

TEST(LowDissipation, NoDissipationInExpansion)
{
  // Separating states: beta = 0, p* is the impedance-weighted average.
  EXPECT_NEAR(sph::low_dissipation_pressure(-1.0, 2.0, 1.0, 1.0, 4.0, 3.0, 1.0), (3 * 2 + 1 * 4) / 4.0, 1e-14);
  // Strong compression: beta = 1, the full acoustic value.
  const auto full = sph::acoustic_contact(1.0, 2.0, 1.0, -1.0, 4.0, 3.0);
  EXPECT_NEAR(sph::low_dissipation_pressure(1.0, 2.0, 1.0, -1.0, 4.0, 3.0, 1.0), full.pressure, 1e-14);
}

TEST(Limiters, BoundedAndSymmetric)
{
  EXPECT_NEAR(sph::minmod(1.0, 2.0), 1.0, 1e-15);
  EXPECT_NEAR(sph::minmod(-1.0, 2.0), 0.0, 1e-15);
  EXPECT_NEAR(sph::van_leer(1.0, 3.0), 1.5, 1e-15);
  EXPECT_NEAR(sph::van_leer(3.0, -1.0), 0.0, 1e-15);
  for (double a = -2; a <= 2; a += 0.25)
    for (double b = -2; b <= 2; b += 0.25)
      {
        EXPECT_LE(std::abs(sph::van_leer(a, b)), 2.0 * std::min(std::abs(a), std::abs(b)) + 1e-15);
        EXPECT_LE(std::abs(sph::minmod(a, b)), std::min(std::abs(a), std::abs(b)) + 1e-15);
      }
}
