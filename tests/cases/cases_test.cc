// Regression runs of the shipped verification scenes (label: regression).
#include <tests/run_case.h>
#include <app/scene_parameters.h>
#include <app/run_scene.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace sphfem;

namespace
{
  /// The shipped scene with overrides, without snapshots (tests/run_case.h).
  base::Summary run_case(const std::string &scene, const std::vector<std::string> &overrides,
                         const std::string &tag)
  {
    return testing_support::run_case_in("case_", scene, overrides, tag);
  }
} // namespace

TEST(Sod1D, ShippedSceneReachesTheTargetAndErrorFallsWithResolution)
{
  // Issue 24's targets: l1_density <= 0.0035 at 400 per unit length, and no saturation: still
  // falling from 800 to 1600 with an order >= 0.7 (measured 0.0020 at 400, order 0.84; the
  // uncorrected scheme stalled at 0.0034 with the contact and the shock 0.004 behind).
  std::vector<double> errors;
  for (const int n : {100, 200, 400, 800, 1600})
    {
      const std::string dx = std::to_string(1.0 / n);
      const auto        s  = run_case("sod/sod_1d.prm",
                                      {"Bodies/left/Spacing=" + dx, "Bodies/right/Spacing=" + dx,
                                       "Output/Write snapshots=false"},
                                      "sod_" + std::to_string(n));
      errors.push_back(s.number("l1_density"));
      EXPECT_LT(s.number("energy_error"), 1e-10);
      EXPECT_LT(s.number("momentum_error"), 1e-10);
      if (n == 400)
        {
          EXPECT_LE(s.number("l1_density"), 0.0035);
          EXPECT_NEAR(s.number("shock_position"), 0.85043, 0.001);
          EXPECT_NEAR(s.number("contact_position"), 0.68549, 0.003);
        }
    }
  for (unsigned int k = 1; k < errors.size(); ++k)
    EXPECT_LT(errors[k], errors[k - 1]) << "l1_density did not fall from N = " << (100 << (k - 1));
  EXPECT_GE(std::log2(errors[3] / errors[4]), 0.7) << "order from 800 to 1600";
}

TEST(Sod1D, ShippedSceneAsIs)
{
  const auto s = run_case("sod/sod_1d.prm", {}, "sod_shipped");
  EXPECT_NEAR(s.number("n_particles"), 400, 0.5);
  EXPECT_LE(s.number("l1_density"), 0.0035);
  EXPECT_LE(s.number("l1_velocity"), 0.005);
  EXPECT_LE(s.number("l1_pressure"), 0.004);
}

TEST(Sod2D, QuasiOneDimensionalStripAgreesWithTheExactSolution)
{
  // With the kernel correction (issue 24): 0.0047 and 0.8504 measured (0.0069 and 0.8561
  // without).
  const auto s = run_case("sod/sod_2d.prm", {"Output/Write snapshots=false"}, "sod2d");
  EXPECT_LE(s.number("l1_density"), 0.005);
  EXPECT_NEAR(s.number("shock_position"), 0.85043, 0.002);
  EXPECT_LT(s.number("energy_error"), 1e-10);
  EXPECT_LT(s.number("momentum_error"), 1e-10);
}

TEST(Noh1D, PostShockDensityAndShockPosition)
{
  const auto s = run_case("noh/noh_1d.prm", {"Output/Write snapshots=false"}, "noh");
  EXPECT_NEAR(s.number("post_shock_density") / 4.0, 1.0, 0.05);
  EXPECT_NEAR(s.number("shock_position") / 0.2, 1.0, 0.05);
  EXPECT_LT(s.number("energy_error"), 1e-10);
}

TEST(Blast2D, PressureRatio1e5RunsToTheEnd)
{
  // run_scene throws InstabilityError on NaN, negative density or negative energy.
  base::Summary s;
  ASSERT_NO_THROW(s = run_case("blast/blast_2d.prm", {"Output/Write snapshots=false"}, "blast"));
  EXPECT_NEAR(s.number("end_time"), 0.01, 1e-12);
  EXPECT_LT(s.number("energy_error"), 1e-10);
}

// Steel on steel at 720 m/s, hydrodynamic, shock impedance: Hugoniot pressure 14.6 GPa within 3 %
// (DESIGN.md section 8; rho0 U_s u_p = 14.52 GPa with its constants), u_p = 360 m/s.
TEST(PlateImpact, SteelHugoniotWithShockImpedance)
{
  const auto s = run_case("plate_impact/steel_1d.prm", {"Output/Write snapshots=false"}, "steel_1d");
  EXPECT_NEAR(s.number("hugoniot_pressure"), 14.6e9, 0.03 * 14.6e9);
  EXPECT_NEAR(s.number("hugoniot_velocity"), 360.0, 0.02 * 360.0);
  EXPECT_LT(s.number("energy_error"), 1e-10);
}

// Symmetric aluminium impact at 800 m/s with elastic-perfectly-plastic strength: Hugoniot
// particle velocity 400 m/s and pressure 6.53 GPa within 2 %, the elastic precursor's speed
// c_L = 6450 m/s within 2 % and its stress, the HEL 0.630 GPa, within 10 %.
TEST(PlateImpact, AluminiumHugoniotPrecursorAndHel)
{
  const auto s = run_case("plate_impact/aluminium_1d.prm", {"Output/Write snapshots=false"},
                          "aluminium_1d");
  EXPECT_NEAR(s.number("hugoniot_velocity"), 400.0, 0.02 * 400.0);
  EXPECT_NEAR(s.number("hugoniot_pressure"), 6.53e9, 0.02 * 6.53e9);
  EXPECT_NEAR(s.number("precursor_speed"), 6450.0, 0.02 * 6450.0);
  EXPECT_NEAR(s.number("hel"), 0.630e9, 0.10 * 0.630e9);
  EXPECT_LT(s.number("energy_error"), 1e-10);
}

// An elastic wave (aluminium, elastic strength, 20 m/s impact) runs at c_L = sqrt(c0^2 + 4G/(3
// rho0)) = 6450 m/s: within 1 %.
TEST(PlateImpact, ElasticWaveRunsAtTheLongitudinalSpeed)
{
  const auto s = run_case("plate_impact/aluminium_1d.prm",
                          {"Output/Write snapshots=false", "Materials/aluminium/Strength=elastic",
                           "Bodies/flyer/Velocity=20", "SPH/Impedance=acoustic"},
                          "elastic_1d");
  EXPECT_NEAR(s.number("elastic_wave_speed_exact"), 6449.9, 0.5);
  EXPECT_LT(s.number("elastic_wave_speed_error"), 0.01);
}

// cases/tension/sph.prm: the tensile instability shows as clumping (measured minimum pair
// distance 0.79 spacings), the artificial stress keeps the lattice (0.98); energy is conserved.
TEST(Tension, ShippedSceneClumpsAndTheRemedyPreventsIt)
{
  const auto plain  = run_case("tension/sph.prm", {"Output/Write snapshots=false"}, "tension_plain");
  const auto remedy = run_case("tension/sph.prm",
                               {"Output/Write snapshots=false", "SPH/Artificial stress=0.3"},
                               "tension_remedy");
  EXPECT_LT(plain.number("min_pair_distance_per_spacing"), 0.85);
  EXPECT_GT(remedy.number("min_pair_distance_per_spacing"), 0.95);
  EXPECT_LT(plain.number("energy_error"), 1e-10);
  EXPECT_LT(remedy.number("energy_error"), 1e-10);
}

// The copper Taylor bar benchmark (DESIGN.md section 12) in axisymmetric Riemann-SPH at the
// shipped resolution: foot radius within 2 % of 7.16 mm (published 7.11-7.22 mm), the final
// length within 1.5 % of the converged FE solid's 21.42 mm, energy kept to 0.5 %.
TEST(TaylorCopper, SphFootRadiusAndEnergy)
{
  const auto s = run_case("taylor_copper/sph.prm", {}, "taylor_copper");
  EXPECT_LT(s.number("foot_radius_error"), 0.02);
  EXPECT_NEAR(s.number("final_length"), 21.42e-3, 0.015 * 21.42e-3);
  EXPECT_LT(s.number("energy_error"), 0.005);
}

// The OFHC copper Taylor test in SPH (Johnson-Cook with heating over Mie-Gruneisen): energy kept
// to 0.5 %, the bar shortened and spread, heated by its plastic work (the experiment's 16.2 mm
// and 6.8 mm are not reached: see the FE-solid issue's note).
TEST(TaylorOfhc, SphEnergyAndShape)
{
  const auto s = run_case("taylor_ofhc/sph.prm", {}, "taylor_ofhc");
  EXPECT_LT(s.number("energy_error"), 0.005);
  EXPECT_LT(s.number("final_length"), 0.75 * 25.4e-3);
  EXPECT_GT(s.number("foot_radius"), 1.6 * 3.81e-3);
  EXPECT_GT(s.number("max_temperature"), 400.0);
}
