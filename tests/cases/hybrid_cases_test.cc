// Regression runs of the hybrid (SPH zone + FE far field through the interface particle layer,
// DESIGN.md section 7) against exact references: a pulse crossing the interface in one
// material (no reflection, full transmission), steel into aluminium (the acoustic R and T),
// conservation, and particles driven hard against the interface (label: regression).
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
    return testing_support::run_case_in("hybrid_case_", scene, overrides, tag);
  }
} // namespace

// FE -> SPH -> FE in one steel strip (58 particles per pulse width): the interfaces reflect at
// most 1 % and the pulse arrives with at least 98 % of its stress after both of them and 12 mm
// of SPH. Momentum (x; the tractions' impulse accounted) to round-off, energy within 0.1 %.
TEST(HybridPlaneWave, NoReflectionFullTransmission)
{
  const auto s = run_case("plane_wave/hybrid.prm", {}, "plane_wave");
  EXPECT_NEAR(s.number("incident_stress"), -1e8, 0.01e8); // the traction's amplitude
  EXPECT_LE(std::abs(s.number("reflection")), 0.01);
  EXPECT_GE(std::abs(s.number("transmission")), 0.98);
  EXPECT_LE(std::abs(s.number("transmission")), 1.01);
  EXPECT_LT(s.number("momentum_error"), 1e-9);
  EXPECT_LT(s.number("energy_error"), 1e-3);
  EXPECT_NEAR(s.number("n_particles_in_fem_region"), 0.0, 0.5);
}

// Steel (FE) into aluminium (SPH, welded): R = -0.466 and T = 0.534 (acoustic impedances),
// within 2 %.
TEST(HybridPlaneWave, SteelIntoAluminium)
{
  const auto s = run_case("plane_wave/steel_aluminium.prm", {}, "steel_aluminium");
  EXPECT_NEAR(s.number("reflection"), -0.466, 0.02 * 0.466);
  EXPECT_NEAR(s.number("transmission"), 0.534, 0.02 * 0.534);
  EXPECT_LT(s.number("momentum_error"), 1e-9);
  EXPECT_LT(s.number("energy_error"), 1e-3);
}

// The same two passes with the interface particles keeping their own stress (forces returned
// in the layer): the same targets.
TEST(HybridPlaneWave, OwnInterfaceStress)
{
  const std::vector<std::string> own = {"Hybrid/Force return=layer", "Hybrid/Interface stress=sph"};
  const auto s = run_case("plane_wave/hybrid.prm", own, "plane_wave_own");
  EXPECT_LE(std::abs(s.number("reflection")), 0.01);
  EXPECT_GE(std::abs(s.number("transmission")), 0.98);
  EXPECT_LE(std::abs(s.number("transmission")), 1.01);
  EXPECT_LT(s.number("momentum_error"), 1e-9);
  EXPECT_LT(s.number("energy_error"), 1e-3);
  const auto t = run_case("plane_wave/steel_aluminium.prm", own, "steel_aluminium_own");
  EXPECT_NEAR(t.number("reflection"), -0.466, 0.02 * 0.466);
  EXPECT_NEAR(t.number("transmission"), 0.534, 0.02 * 0.534);
  EXPECT_LT(t.number("momentum_error"), 1e-9);
  EXPECT_LT(t.number("energy_error"), 1e-3);
}

// The aluminium strip (not welded) driven at 500 m/s against the steel FE region (about
// 6.1 GPa at the contact): no particle passes the interface particles' first row, the run stays
// stable and conserves momentum.
TEST(HybridPlaneWave, ParticlesDrivenAgainstTheInterfaceStayOut)
{
  const auto s = run_case("plane_wave/steel_aluminium.prm",
                          {"Bodies/aluminium_strip/Welded to=", "Bodies/aluminium_strip/Velocity=-500,0",
                           "Bodies/steel_strip/Traction=0;0", "Time/End time=3e-6",
                           "Analysis/Reference=none"},
                          "driven");
  EXPECT_NEAR(s.number("n_particles_in_fem_region"), 0.0, 0.5);
  // The steel face is pushed back by about 0.4 mm (133 m/s for 3 us), and the particles follow
  // it: they leave the zone box, but none passes the first row of interface particles.
  EXPECT_GT(s.number("max_particle_distance_outside_zone"), 0.2e-3);
  EXPECT_LT(s.number("momentum_error"), 1e-9);
  EXPECT_LT(s.number("energy_error"), 1e-2);
}

// The founding paper's case with the plate's far field in finite elements
// (cases/paper_penetration/hybrid.prm) against the pure-SPH run of the same scene: the
// projectile perforates, its residual velocity within 2 % and the hole radius within 5 % of
// pure SPH's; axial momentum and energy as pure SPH's (1e-3); no particle in the FE region.
TEST(HybridPenetration, PaperCaseAgreesWithPureSph)
{
  const auto sph    = run_case("paper_penetration/sph.prm", {"Output/Picture times="}, "paper_sph");
  const auto hybrid = run_case("paper_penetration/hybrid.prm", {"Output/Picture times="}, "paper_hybrid");
  EXPECT_NEAR(hybrid.number("perforated"), 1.0, 0.5);
  EXPECT_NEAR(hybrid.number("residual_velocity"), sph.number("residual_velocity"),
              0.02 * sph.number("residual_velocity"));
  EXPECT_NEAR(hybrid.number("hole_radius"), sph.number("hole_radius"), 0.05 * sph.number("hole_radius"));
  EXPECT_LT(hybrid.number("energy_error"), 1e-3);
  EXPECT_LT(hybrid.number("momentum_error"), 1e-3);
  EXPECT_NEAR(hybrid.number("n_particles_in_fem_region"), 0.0, 0.5);
}

// The wide plate (4 mm radius, Johnson-Cook steel): hybrid against pure SPH, residual velocity
// within 2 %, hole radius within 5 %. (The wall times and the gauge histories are compared in
// the issue notes and the speed report, not here: a test does not time.)
// And the adaptive hybrid with a fixed SPH zone, r < 0.3 mm (the projectile and the plate's
// centre; outside it the plate graded as adaptive.prm has it: uniform at the spacing to r =
// 0.6 mm, then 10 % a column, 66 columns of 10 cells), whose particles next to the elements are
// tied to their faces at the start (Hybrid/Tie converted particles): residual velocity within
// 2 % and hole radius within 3 % of pure SPH's (measured -0.8 % and -1.8 %; with the plate
// uniform outside the zone, 3,700 cells, the same to 0.01 %; the same within 0.02 % at FEM/CFL
// number 0.7-0.8, SPH/CFL number 0.25 and without subcycling). Untied, the zone came apart
// from the elements at its edge: the hole 0.305 mm (the zone), 462 m/s.
TEST(HybridPenetration, WidePlateAgreesWithPureSph)
{
  const auto sph    = run_case("wide_plate/sph.prm", {}, "wide_sph");
  const auto hybrid = run_case("wide_plate/hybrid.prm", {}, "wide_hybrid");
  const auto zoned  = run_case("wide_plate/adaptive.prm",
                               {"Output/Picture times=", "Hybrid/SPH zone lower corner=0,-1",
                                "Hybrid/SPH zone upper corner=3e-4,1", "Hybrid/Tie converted particles=true"},
                               "wide_adaptive_zone");
  EXPECT_NEAR(zoned.number("n_cells"), 66.0 * 10.0, 0.5);
  EXPECT_NEAR(zoned.number("n_scene_particles"), 20.0 * 40.0 + 30.0 * 10.0, 0.5);
  EXPECT_NEAR(zoned.number("perforated"), 1.0, 0.5);
  EXPECT_GT(zoned.number("n_ties_made"), 0.0);
  EXPECT_NEAR(zoned.number("residual_velocity"), sph.number("residual_velocity"),
              0.02 * sph.number("residual_velocity"));
  EXPECT_NEAR(zoned.number("hole_radius"), sph.number("hole_radius"), 0.03 * sph.number("hole_radius"));
  EXPECT_LT(zoned.number("energy_error"), 3e-3);
  EXPECT_LT(zoned.number("momentum_error"), 1e-3);
  // Both perforate (two zero hole radii would agree too): the hole at least half the
  // projectile's 0.2 mm radius, the projectile through with speed (measured: SPH 0.252 mm and
  // 402 m/s, hybrid 0.253 mm and 402 m/s).
  for (const auto *s : {&sph, &hybrid})
    {
      EXPECT_NEAR(s->number("perforated"), 1.0, 0.5);
      EXPECT_GT(s->number("hole_radius"), 0.5 * 0.2e-3);
      EXPECT_GT(s->number("residual_velocity"), 100.0);
    }
  EXPECT_NEAR(hybrid.number("residual_velocity"), sph.number("residual_velocity"),
              0.02 * sph.number("residual_velocity"));
  EXPECT_NEAR(hybrid.number("hole_radius"), sph.number("hole_radius"), 0.05 * sph.number("hole_radius"));
  EXPECT_LT(hybrid.number("energy_error"), 1e-2);
  EXPECT_NEAR(hybrid.number("n_particles_in_fem_region"), 0.0, 0.5);
}

// The adaptive hybrid (cases/paper_penetration/adaptive.prm): the paper's case with
// Johnson-Cook strength and fracture, started all-FE; the elements that fail or collapse
// become particles, with their live neighbours within 0.1 mm (Hybrid/Conversion buffer), tied
// to the faces of the elements that remain. Both perforate; the mass that converted is the
// particles' to round-off; energy (the FE solid's contact at impact: 1.6e-3, as FEM-only) and
// momentum within 2e-3 and 1e-3. The check 1 at 10 um: against pure SPH at the same
// spacing (sph.prm with the same material), residual velocity and hole radius within 5 %
// (measured +1.7 % and -0.7 %; +3.0 % and +4.9 % at FEM/CFL number 0.75 and 0.7; without the
// buffer and the ties +8.3 % and -7.7 %, the FE's erosion of the same elements). About half
// the elements convert (measured 976 of 1,800).
TEST(AdaptivePenetration, PaperCaseStartedAllFe)
{
  const auto sph = run_case("paper_penetration/sph.prm",
                            {"Output/Picture times=", "Materials/steel/Strength=johnson-cook",
                             "Materials/steel/Failure=johnson-cook"},
                            "paper_sph_jc");
  const auto adaptive = run_case("paper_penetration/adaptive.prm", {"Output/Picture times="}, "paper_adaptive");
  EXPECT_NEAR(sph.number("perforated"), 1.0, 0.5);
  EXPECT_NEAR(adaptive.number("perforated"), 1.0, 0.5);
  EXPECT_NEAR(adaptive.number("n_scene_particles"), 0.0, 0.5);
  EXPECT_GT(adaptive.number("n_converted_elements"), 100.0);
  EXPECT_LT(adaptive.number("n_converted_elements"), 0.7 * adaptive.number("n_cells"));
  EXPECT_GT(adaptive.number("n_ties_made"), 0.0);
  EXPECT_NEAR(adaptive.number("n_particles"), adaptive.number("n_converted_elements"), 0.5);
  EXPECT_NEAR(adaptive.number("sph_mass"), adaptive.number("converted_mass"), 1e-12 * adaptive.number("converted_mass"));
  EXPECT_LT(adaptive.number("energy_error"), 2e-3);
  EXPECT_LT(adaptive.number("momentum_error"), 1e-3);
  EXPECT_NEAR(adaptive.number("hole_radius"), sph.number("hole_radius"), 0.05 * sph.number("hole_radius"));
  EXPECT_NEAR(adaptive.number("residual_velocity"), sph.number("residual_velocity"),
              0.05 * sph.number("residual_velocity"));
}

// The wide plate in the adaptive hybrid (cases/wide_plate/adaptive.prm): the plate graded
// (uniform to r = 0.6 mm, then 10 % a column: 96 columns for 400), all-FE, conversion where
// the mesh collapses. It perforates; the penetration analysis takes the graded cells for one
// plate (their reach is their own size), so the plug is the disc under the projectile,
// rho pi R^2 t = 9.93e-8 kg (measured 1.004e-7; 7.9e-6 when the coarse columns came apart),
// and the plate keeps all but the plug (measured 0.3 % ejected); energy and momentum as in
// the paper's case. The elements the impact shears or crushes take substeps (FEM/Subcycles =
// 8): against the run without (Subcycles = 1), residual velocity within 3 % and hole radius
// within 2 % (measured 426.3 against 423.1 m/s, 0.2509 against 0.2508 mm; the adaptive run's
// own scatter with the time step is of this size: 404-423 m/s for CFL 0.7-0.8), with fewer
// than half the steps (measured 4,819 against 14,293). (Against pure SPH: README.)
TEST(AdaptivePenetration, WidePlateGradedFarField)
{
  const auto s = run_case("wide_plate/adaptive.prm", {"Output/Picture times="}, "wide_adaptive");
  const auto single =
    run_case("wide_plate/adaptive.prm", {"Output/Picture times=", "FEM/Subcycles=1"}, "wide_adaptive_single");
  EXPECT_GT(s.number("fe_extra_substeps"), 0.0);
  EXPECT_NEAR(single.number("fe_extra_substeps"), 0.0, 0.5);
  EXPECT_LT(s.number("n_steps"), 0.5 * single.number("n_steps"));
  EXPECT_NEAR(s.number("residual_velocity"), single.number("residual_velocity"),
              0.03 * single.number("residual_velocity"));
  EXPECT_NEAR(s.number("hole_radius"), single.number("hole_radius"), 0.02 * single.number("hole_radius"));
  EXPECT_NEAR(s.number("perforated"), 1.0, 0.5);
  EXPECT_NEAR(s.number("n_cells"), 96.0 * 10.0 + 20.0 * 40.0, 0.5);
  const double disc = 7900.0 * M_PI * 2e-4 * 2e-4 * 1e-4;
  EXPECT_NEAR(s.number("plug_mass"), disc, 0.2 * disc);
  EXPECT_LT(s.number("plate_mass_ejected_fraction"), 0.01);
  // The hole: wider than the projectile (0.2 mm), by less than half its radius (measured 0.251 mm).
  EXPECT_GT(s.number("hole_radius"), 2e-4);
  EXPECT_LT(s.number("hole_radius"), 3e-4);
  EXPECT_LT(s.number("energy_error"), 2e-3);
  EXPECT_LT(s.number("momentum_error"), 1e-3);
}

