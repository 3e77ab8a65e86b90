// The pairwise contact solution (DESIGN.md §3) and its shock-impedance option.
#include <materials/eos.h>
#include <sph/riemann_contact.h>

#include <gtest/gtest.h>

using namespace sphfem;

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
      double zi, zj;
      const auto s = sph::shock_contact(up, 0.0, steel.rho0, steel.c0, w, -up, 0.0, steel.rho0,
                                        steel.c0, w, 3, zi, zj);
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
  double zi, zj;
  const auto s = sph::shock_contact(1.0, 0.0, 1.0, 1e-8, w, -1.0, 0.0, 1.0, 1e-8, w, 3, zi, zj);
  EXPECT_NEAR(s.pressure, 4.0 / 3.0, 1e-6);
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
