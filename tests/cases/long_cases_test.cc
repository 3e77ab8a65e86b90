// Long regression runs (label long: about 12 CPU minutes; not in the README's test command, which
// must fit CI's 30 minutes on 2 cores): ctest --test-dir build -L long.
#include <tests/run_case.h>

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

using namespace sphfem;

namespace
{
  base::Summary run_case(const std::string &scene, const std::vector<std::string> &overrides,
                         const std::string &tag)
  {
    return testing_support::run_case_in("long_", scene, overrides, tag);
  }
} // namespace

// The clamped plate of Gray, Monaghan & Swift (cases/oscillating_plate/) in pure SPH (built in
// by a clamped face, 16 rows) and FEM (Q2): each period within 2 % of thin-plate theory
// (0.2541 s) and the two within 2 % of each other. The SPH run conserves energy (the clamp does
// no work) and keeps its motion: the tip's last peak (after 1.5 periods) at least 90 % of the
// first. (The hybrid's period is within 2 % too, but its motion grows by 6 % every half
// period: not asserted here, see cases/oscillating_plate/hybrid.prm.)
TEST(OscillatingPlate, PeriodInAllThreeModes)
{
  const auto sph    = run_case("oscillating_plate/sph.prm", {}, "plate_sph");
  const auto fem    = run_case("oscillating_plate/fem.prm", {}, "plate_fem");
  const auto hybrid = run_case("oscillating_plate/hybrid.prm", {}, "plate_hybrid");
  const std::vector<std::pair<std::string, const base::Summary *>> runs = {
    {"sph", &sph}, {"fem", &fem}, {"hybrid", &hybrid}};
  for (const auto &[name, s] : runs)
    {
      EXPECT_NEAR(s->number("period_exact"), 0.2541, 0.0001) << name;
      EXPECT_NEAR(s->number("period"), s->number("period_exact"), 0.02 * s->number("period_exact"))
        << name;
      for (const auto &[other, t] : runs)
        EXPECT_NEAR(s->number("period"), t->number("period"), 0.02 * t->number("period"))
          << name << " against " << other;
    }
  EXPECT_LT(sph.number("energy_error"), 1e-10);
  EXPECT_GT(sph.number("tip_last_peak_velocity"), 0.9 * sph.number("tip_peak_velocity"));
  // The hybrid (its interface particles with their own stress) conserves energy and keeps its
  // motion as pure SPH does (measured: energy 2e-6, last peak 97 % of the first); no particle
  // in the FE region.
  EXPECT_LT(hybrid.number("energy_error"), 1e-4);
  EXPECT_LT(hybrid.number("momentum_error"), 1e-9);
  EXPECT_GT(hybrid.number("tip_last_peak_velocity"), 0.9 * hybrid.number("tip_peak_velocity"));
  EXPECT_LT(hybrid.number("tip_peak_velocity"), 1.02 * 0.01);
  EXPECT_NEAR(hybrid.number("n_particles_in_fem_region"), 0.0, 0.5);
}

// The check 1 (issue 20) at 5 um, where pure SPH has come most of the way it moves
// (10 -> 5 um: residual velocity 408.7 -> 430.8 m/s, hole radius 0.269 -> 0.242 mm): the
// adaptive hybrid started all-FE (cases/paper_penetration/adaptive.prm) within 5 % of pure SPH
// (sph.prm with the same material) at the same spacing, on the residual velocity and the hole
// radius (measured -0.1 % and +1.2 %, 430.55 m/s and 0.2448 mm against 430.8 m/s and 0.242 mm;
// at 10 um: tests/cases/hybrid_cases_test.cc).
TEST(AdaptivePenetration, PaperCaseAtFiveMicronsAgreesWithSph)
{
  const std::vector<std::string> fine = {"Output/Picture times=", "Bodies/plate/Spacing=5e-6",
                                         "Bodies/projectile/Spacing=5e-6"};
  std::vector<std::string> sph_overrides = fine;
  sph_overrides.insert(sph_overrides.end(),
                       {"Materials/steel/Strength=johnson-cook", "Materials/steel/Failure=johnson-cook"});
  const auto sph      = run_case("paper_penetration/sph.prm", sph_overrides, "paper_sph_5um");
  const auto adaptive = run_case("paper_penetration/adaptive.prm", fine, "paper_adaptive_5um");
  EXPECT_NEAR(adaptive.number("perforated"), 1.0, 0.5);
  EXPECT_NEAR(adaptive.number("residual_velocity"), sph.number("residual_velocity"),
              0.05 * sph.number("residual_velocity"));
  EXPECT_NEAR(adaptive.number("hole_radius"), sph.number("hole_radius"), 0.05 * sph.number("hole_radius"));
  EXPECT_LT(adaptive.number("energy_error"), 2e-3);
  EXPECT_LT(adaptive.number("momentum_error"), 1e-3);
}


// Oblique impact (cases/oblique_impact/sph.prm, SPH, half model, 20 um) at 30 and 60 degrees
// from the normal, to 3 us (about 6 CPU minutes each): both perforate; the longer path through
// the plate at 60 degrees (twice the thickness along the path) costs more speed than at 30
// (and 30 more than the normal impact's 3D quarter model at 20 um, 515.8 m/s measured), and
// the more grazing impact turns the projectile further. Energy is conserved to 1e-10.
// Measured: 30 degrees 492.6 m/s, 0.48 degrees, hole 1.05 x 0.99 mm; 60 degrees 420.8 m/s,
// 17.2 degrees, the hole torn open to the plate's rim (1 mm: the paper's plate is too small
// for it). (Issue 22's check 2 compares the three modes: the FE and the hybrid are 2D so far.)
TEST(ObliqueImpact, ThirtyAndSixtyDegreesInSph)
{
  const auto a = run_case("oblique_impact/sph.prm", {"Output/Picture times="}, "oblique_30");
  const auto b = run_case("oblique_impact/sph.prm", {"Output/Picture times=", "Bodies/projectile/Obliquity=60"},
                          "oblique_60");
  for (const auto *s : {&a, &b})
    {
      EXPECT_NEAR(s->number("perforated"), 1.0, 1e-12);
      EXPECT_LT(s->number("energy_error"), 1e-10);
      EXPECT_LT(s->number("momentum_error"), 1e-10);
      EXPECT_GT(s->number("closest_approach"), 0.25);
      EXPECT_GT(s->number("hole_major_axis"), 0.0);
      EXPECT_GE(s->number("hole_major_axis"), s->number("hole_minor_axis"));
    }
  EXPECT_LT(a.number("residual_speed"), 515.8);
  EXPECT_LT(b.number("residual_speed"), a.number("residual_speed"));
  EXPECT_GT(b.number("deflection_angle"), a.number("deflection_angle"));
}
