// Regression runs of the shipped FEM verification scenes (label: regression), against the
// analytic references of DESIGN.md section 8, with the tolerances of issue 4.
#include <tests/run_case.h>
#include <app/scene_parameters.h>
#include <app/run_scene.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace sphfem;

namespace
{
  /// The shipped scene with overrides, without snapshots (tests/run_case.h).
  base::Summary run_case(const std::string &scene, const std::vector<std::string> &overrides,
                         const std::string &tag)
  {
    return testing_support::run_case_in("fem_case_", scene, overrides, tag);
  }
} // namespace

// A smooth pulse in a roller-sided strip travels at c_L and keeps its amplitude over ten pulse
// widths: speed within 0.5 %, amplitude loss within 2 % (Q1 shipped scene, and Q2 at twice the
// element size).
TEST(PlaneWave, SpeedAndAmplitudeOverTenPulseWidths)
{
  for (const auto &[degree, spacing] : {std::pair<int, double>{1, 0.0002}, {2, 0.0004}})
    {
      const auto s = run_case("plane_wave/fem.prm",
                              {"FEM/Degree=" + std::to_string(degree),
                               "Bodies/strip/Spacing=" + std::to_string(spacing)},
                              "plane_wave_q" + std::to_string(degree));
      EXPECT_NEAR(s.number("gauge_distance"), 0.0586, 1e-6);
      EXPECT_LT(s.number("wave_speed_error"), 0.005) << "Q" << degree;
      EXPECT_LT(std::abs(s.number("amplitude_loss")), 0.02) << "Q" << degree;
      // The pulse carries p / (rho c_L) = 1e8 / (7850 * 5856.4) = 2.175 m/s.
      EXPECT_NEAR(s.number("peak_velocity_gauge_1"), 2.1752, 0.02 * 2.1752) << "Q" << degree;
    }
}

// A bar striking a rigid wall: contact stress rho c_L v0 within 2 %, and it leaves the wall
// after 2 L / c_L (within 2 %) with its kinetic energy back (the velocities are reversed).
TEST(BarWall, ContactStressAndReboundTime)
{
  const auto s = run_case("bar_wall/fem.prm", {}, "bar_wall");
  // The reference from the scene's E, nu and rho here, not from the solver: the bar is held in
  // uniaxial strain (rollers), c_L = sqrt(E (1 - nu) / ((1 + nu) (1 - 2 nu) rho)) = 5856.4 m/s.
  const double young = 200e9, nu = 0.3, rho = 7850.0, v0 = 10.0, length = 0.05;
  const double c_l   = std::sqrt(young * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu) * rho));
  EXPECT_NEAR(s.number("contact_stress"), rho * c_l * v0, 0.02 * rho * c_l * v0);
  EXPECT_NEAR(s.number("contact_time"), 2.0 * length / c_l, 0.02 * 2.0 * length / c_l);
  EXPECT_NEAR(s.number("contact_stress_exact"), rho * c_l * v0, 1e-9 * rho * c_l * v0);
  const double kinetic0 = 0.5 * 7850.0 * 0.05 * 0.001 * 100.0;
  EXPECT_NEAR(s.number("kinetic_energy") + s.number("strain_energy"), kinetic0, 0.02 * kinetic0);
  EXPECT_GT(s.number("kinetic_energy"), 0.95 * kinetic0);
}

// The clamped plate of Gray, Monaghan & Swift: period within 2 % of 0.254 s and energy drift
// below 1e-3 over ten periods; the same with Q2 elements at twice the size.
TEST(OscillatingPlate, PeriodAndEnergyOverTenPeriods)
{
  for (const auto &[degree, spacing] : {std::pair<int, double>{1, 0.0025}, {2, 0.005}})
    {
      const auto s = run_case("oscillating_plate/fem.prm",
                              {"FEM/Degree=" + std::to_string(degree),
                               "Bodies/plate/Spacing=" + std::to_string(spacing)},
                              "plate_q" + std::to_string(degree));
      EXPECT_NEAR(s.number("period_exact"), 0.254, 0.0005);
      EXPECT_LT(s.number("period_error"), 0.02) << "Q" << degree;
      EXPECT_LT(s.number("energy_error"), 1e-3) << "Q" << degree;
      EXPECT_GT(s.number("end_time"), 10.0 * s.number("period"));
    }
}

// r-z: the pressurised thick cylinder relaxes to Lame's solution, u_r within 1 % at the inner
// face, mid-wall and outer face, on a uniform and on a graded mesh, with Q1 and Q2.
TEST(Lame, AxisymmetricThickCylinderMatchesLame)
{
  const std::vector<std::pair<std::string, std::vector<std::string>>> variants = {
    {"q1", {}},
    {"q1_graded", {"Bodies/cylinder/Grading=1.03, 1", "Bodies/cylinder/Spacing=0.00025"}},
    {"q2", {"FEM/Degree=2", "Bodies/cylinder/Spacing=0.001"}}};
  for (const auto &[tag, overrides] : variants)
    {
      const auto s = run_case("lame/fem.prm", overrides, "lame_" + tag);
      EXPECT_LT(s.number("lame_displacement_error"), 0.01) << tag;
      EXPECT_NEAR(s.number("lame_inner_displacement_exact"), 4.7667e-5, 1e-9);
    }
}

// The copper Taylor bar benchmark (DESIGN.md section 12) with the large-deformation solid at the
// shipped resolution: foot radius within 2 % of 7.16 mm (published 7.11-7.22 mm); energy
// (kinetic + internal + hourglass work + wall loss) kept to 0.5 % over the run; the axial
// momentum changes by the wall's impulse alone (1e-10 of sum m |v|).
TEST(TaylorCopper, FootRadiusEnergyAndMomentum)
{
  const auto s = run_case("taylor_copper/fem.prm", {}, "taylor_copper");
  EXPECT_LT(s.number("foot_radius_error"), 0.02);
  EXPECT_NEAR(s.number("final_length"), 21.43e-3, 0.01 * 21.43e-3);
  EXPECT_LT(s.number("energy_error"), 0.005);
  EXPECT_LT(s.number("momentum_error"), 1e-10);
  EXPECT_GT(s.number("max_plastic_strain"), 1.0);
}

// Element technology: with one quadrature point and hourglass control the coarse bar (0.4 mm
// elements) reaches the published foot; the naive fully integrated Q1 locks under the isochoric
// plastic flow and stays more than 10 % short (measured: 5.91 mm against 7.16 mm).
TEST(TaylorCopper, FullIntegrationLocksOnePointDoesNot)
{
  const auto one  = run_case("taylor_copper/fem.prm", {"Bodies/bar/Spacing=0.0004"}, "taylor_one_point");
  const auto full = run_case("taylor_copper/fem.prm",
                             {"Bodies/bar/Spacing=0.0004", "FEM/Integration=full"}, "taylor_full");
  EXPECT_LT(one.number("foot_radius_error"), 0.02);
  EXPECT_GT(full.number("foot_radius_error"), 0.10);
  EXPECT_LT(full.number("foot_radius"), one.number("foot_radius"));
  EXPECT_LT(full.number("energy_error"), 0.005);
}

// The OFHC copper Taylor test (Johnson-Cook with heating, Mie-Gruneisen, the unilateral wall):
// energy kept to 0.5 % with the wall's loss booked, the axial momentum changed by the wall's
// impulse alone, the bar shortened and spread (the experiment's 16.2 mm and 6.8 mm are not
// reached: see the note).
TEST(TaylorOfhc, EnergyMomentumAndShape)
{
  const auto s = run_case("taylor_ofhc/fem.prm", {}, "taylor_ofhc");
  EXPECT_LT(s.number("energy_error"), 0.005);
  EXPECT_LT(s.number("momentum_error"), 1e-10);
  EXPECT_GT(s.number("wall_loss"), 0.0);
  EXPECT_LT(s.number("final_length"), 0.75 * 25.4e-3);
  EXPECT_GT(s.number("foot_radius"), 1.6 * 3.81e-3);
}
