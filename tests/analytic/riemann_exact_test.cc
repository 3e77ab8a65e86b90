// The exact Riemann solver against DESIGN.md's Sod values (to 1e-4).
#include <analytic/riemann_exact.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace sphfem::analytic;

TEST(ExactRiemannSolver, SodStarStateAndWaves)
{
  const ExactRiemannSolver s({1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, 1.4, 0.5);
  const double             t = 0.2;
  EXPECT_NEAR(s.star_pressure(), 0.30313, 1e-4);
  EXPECT_NEAR(s.star_velocity(), 0.92745, 1e-4);
  EXPECT_NEAR(s.star_density_left(), 0.42632, 1e-4);
  EXPECT_NEAR(s.star_density_right(), 0.26557, 1e-4);
  EXPECT_NEAR(s.left_wave_position(t), 0.26336, 1e-4);
  EXPECT_NEAR(s.left_wave_tail_position(t), 0.48595, 1e-4);
  EXPECT_NEAR(s.contact_position(t), 0.68549, 1e-4);
  EXPECT_NEAR(s.right_wave_position(t), 0.85043, 1e-4);
  EXPECT_NEAR((s.right_wave_position(t) - 0.5) / t, 1.75216, 1e-4);
}

TEST(ExactRiemannSolver, SampledProfileIsContinuousInTheFanAndJumpsAtTheShock)
{
  const ExactRiemannSolver s({1.0, 0.0, 1.0}, {0.125, 0.0, 0.1}, 1.4, 0.5);
  const double             t = 0.2;
  EXPECT_NEAR(s.sample(0.1, t).density, 1.0, 1e-14);
  EXPECT_NEAR(s.sample(0.9, t).density, 0.125, 1e-14);
  EXPECT_NEAR(s.sample(s.left_wave_position(t) + 1e-9, t).density, 1.0, 1e-6); // fan head
  EXPECT_NEAR(s.sample(s.left_wave_tail_position(t) - 1e-9, t).density, 0.42632, 1e-4); // fan tail
  EXPECT_NEAR(s.sample(0.6, t).pressure, 0.30313, 1e-4);
  EXPECT_NEAR(s.sample(0.8, t).density, 0.26557, 1e-4);
  // Riemann invariant u + 2c/(gamma - 1) is constant through the fan.
  for (double x = 0.27; x < 0.48; x += 0.02)
    {
      const auto st = s.sample(x, t);
      EXPECT_NEAR(st.velocity + 5.0 * std::sqrt(1.4 * st.pressure / st.density), 5.0 * std::sqrt(1.4), 1e-10);
    }
}

TEST(ExactRiemannSolver, TwoShocksAndVacuumDetection)
{
  // Colliding streams: symmetric, U* = 0, both waves are shocks.
  const ExactRiemannSolver s({1.0, 1.0, 1.0}, {1.0, -1.0, 1.0}, 1.4);
  EXPECT_NEAR(s.star_velocity(), 0.0, 1e-12);
  EXPECT_TRUE(s.left_is_shock() && s.right_is_shock());
  EXPECT_THROW(ExactRiemannSolver({1.0, -10.0, 1.0}, {1.0, 10.0, 1.0}, 1.4), std::invalid_argument);
}
