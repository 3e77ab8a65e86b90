// cases/borvik_blunt/hybrid.prm and adaptive.prm (label: regression): the blunt projectile of
// Borvik, Hopperstad, Berstad & Langseth (2002) at 300 m/s against a clamped 12 mm Weldox 460 E
// plate (coupled damage, D_C = 0.3, as they fitted it), in the hybrid mode (particles in the
// impact zone, elastic FE beyond; 0.5 mm) and in the adaptive hybrid (graded elements that
// become particles where they fail). The experiment's ballistic limit is 184.5 m/s, so 300 m/s
// perforates and shears a plug out of about the projectile's diameter. The ballistic limit
// itself is a study (tools/ballistic_limit.py), not a test.
#include <tests/run_case.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace sphfem;

// Perforation with a plug: the plug is the disc under the projectile, pi (10 mm)^2 12 mm 7850
// kg/m^3 = 29.6 g, within 15 % (measured 28.4 g); it leaves ahead of the projectile, which keeps
// less than its momentum share m_p / (m_p + m_plug) of the impact velocity (a plug taking its
// momentum and the plate's work): 0 < v_r < 300 m_p / (m_p + m_plug) (measured 135.9 m/s: below
// the 205.8 m/s a Recht-Ipson curve through the experiment's limit gives, see the README). Energy
// within 1 %; no particle has strayed into the FE region.
TEST(BorvikBlunt, HybridAt300MetresPerSecondShearsOutAPlug)
{
  const auto s = testing_support::run_case_in("borvik_", "borvik_blunt/hybrid.prm",
                                              {"Output/Picture times="}, "hybrid_300");
  const double plug       = M_PI * 0.01 * 0.01 * 0.012 * 7850.0;
  const double projectile = M_PI * 0.01 * 0.01 * 0.08 * 7850.0;
  EXPECT_NEAR(s.number("end_time"), 150e-6, 1e-12);
  EXPECT_NEAR(s.number("perforated"), 1.0, 1e-12);
  EXPECT_NEAR(s.number("plug_mass"), plug, 0.15 * plug);
  EXPECT_GT(s.number("residual_velocity"), 0.0);
  EXPECT_LT(s.number("residual_velocity"), 300.0 * projectile / (projectile + plug));
  EXPECT_GT(s.number("plug_velocity"), s.number("residual_velocity"));
  // The hole is the plug's: the projectile's radius, plus what the shear band took.
  EXPECT_GT(s.number("hole_radius"), 0.01);
  EXPECT_LT(s.number("hole_radius"), 0.012);
  EXPECT_LT(s.number("energy_error"), 0.01);
  EXPECT_NEAR(s.number("n_particles_in_fem_region"), 0.0, 0.5);
}

// The adaptive hybrid as shipped (all-FE start, graded 0.5 mm, 150 us): perforation; the plug is
// the disc under the projectile less the rim that its shear band turned into particles, 0.8 to
// 1.0 of 29.6 g (measured 25.6 g); the residual velocity within 20 % of the 205.8 m/s that the
// Recht-Ipson curve through the experiment's limit gives at 300 m/s (a = m_p / (m_p + m_plug) =
// 0.87, p = 2; measured 174.9 m/s, -15 %, at this spacing; 193.5 m/s at 0.25 mm, README); the
// plug ahead of the projectile; elements converted, their mass now the particles'; energy within
// 1e-3 and momentum (the axial impulse of the walls and the clamp booked) within 1e-6.
TEST(BorvikBlunt, AdaptiveAt300MetresPerSecondShearsOutAPlug)
{
  const auto s = testing_support::run_case_in("borvik_", "borvik_blunt/adaptive.prm",
                                              {"Output/Picture times="}, "adaptive_300");
  const double plug       = M_PI * 0.01 * 0.01 * 0.012 * 7850.0;
  const double projectile = M_PI * 0.01 * 0.01 * 0.08 * 7850.0;
  const double recht_ipson =
    projectile / (projectile + plug) * std::sqrt(300.0 * 300.0 - 184.5 * 184.5);
  EXPECT_NEAR(s.number("end_time"), 150e-6, 1e-12);
  EXPECT_NEAR(s.number("perforated"), 1.0, 1e-12);
  EXPECT_GT(s.number("plug_mass"), 0.8 * plug);
  EXPECT_LT(s.number("plug_mass"), 1.0 * plug);
  EXPECT_NEAR(s.number("residual_velocity"), recht_ipson, 0.2 * recht_ipson);
  EXPECT_GT(s.number("plug_velocity"), s.number("residual_velocity"));
  EXPECT_GT(s.number("n_converted_elements"), 0.0);
  EXPECT_NEAR(s.number("sph_mass"), s.number("converted_mass"), 1e-12 * s.number("converted_mass"));
  EXPECT_LT(s.number("energy_error"), 1e-3);
  EXPECT_LT(s.number("momentum_error"), 1e-6);
}
