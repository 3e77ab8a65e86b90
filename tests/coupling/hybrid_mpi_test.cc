// The hybrid on MPI (coupling/hybrid_solver.h): whole runs under mpirun on 1, 2 and 3 ranks,
// the particles of the SPH zone distributed (sph/distribution.h) and the FE region partitioned
// by p4est, independently; the interface layer on every rank. The same state bit for bit (its
// checksum) and every summary figure to 1e-12 relative, the conservation errors (energy_error,
// momentum_error, interface_energy: round-off measures) included: the particles' sums are
// exact, the FE's folded (base/folded_sum.h), so both are the same bits on any partition. On
// the plane wave (elastic FE region, force returned at the zone's face), the paper's case with
// Johnson-Cook strength and fracture in the zone (r-z, contact, failed particles) and the
// oscillating plate (the layer's own stress: the pairs of two interface particles, the
// kernel-corrected velocity gradient of the layer). Checkpoints continue on another rank count
// (2 to 1, 2, 3; 1 to 2). More ranks than the zone has particles are refused in one line before
// anything is written.
#include "../mpi_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace
{
  using namespace sphfem::testing_support;

  /// Every figure of b as in a, and the same state (see above).
  void expect_same_hybrid_figures(const Summary &a, const Summary &b, const std::string &what)
  {
    sphfem::testing_support::expect_same_figures(a, b, what);
  }

  /// The scene on 1, 2 and 3 ranks: the same figures; returns the one-rank summary.
  Summary expect_rank_independent(const std::string &scene, const std::string &tag, const std::string &extra)
  {
    return sphfem::testing_support::expect_rank_independent(scene, "/tmp/sphfem_hybrid_mpi_test_" + tag + "_",
                                                            extra, expect_same_hybrid_figures);
  }
} // namespace

TEST(HybridMpi, PlaneWaveIsIndependentOfTheRankCount)
{
  // The shipped scene: the pulse through the SPH zone and its reflection from the interfaces.
  const Summary s = expect_rank_independent("plane_wave/hybrid.prm", "plane_wave", "");
  EXPECT_LT(std::abs(s.numbers.at("reflection")), 0.01); // the coupling's own reflection
  EXPECT_GT(s.numbers.at("n_interface_pairs"), 0.0);
}

TEST(HybridMpi, PaperCaseWithFractureIsIndependentOfTheRankCount)
{
  // The first 0.5 us of the impact, Johnson-Cook strength and fracture in the zone.
  const Summary s = expect_rank_independent(
    "paper_penetration/hybrid.prm", "paper",
    "--set 'Time/End time=0.5e-6' --set 'Materials/steel/Strength=johnson-cook' "
    "--set 'Materials/steel/Failure=johnson-cook'");
  EXPECT_NEAR(s.numbers.at("n_particles"), 1400, 0.5);
  EXPECT_LT(s.numbers.at("energy_error"), 0.01);
}

TEST(HybridMpi, OwnInterfaceStressIsIndependentOfTheRankCount)
{
  // The hybrid plate's first 0.02 s (the layer's particles keep a stress of their own).
  const Summary s = expect_rank_independent("oscillating_plate/hybrid.prm", "plate", "--set 'Time/End time=0.02'");
  EXPECT_GT(s.numbers.at("interface_energy"), 0.0);
}

TEST(HybridMpi, CheckpointsContinueOnAnotherRankCount)
{
  // The particles' checkpoint is in id order, the FE's in a canonical DoF order: a run written
  // on 2 ranks continues on 2 (the same state), on 1 and on 3, and one of 1 rank on 2.
  const std::string scene = "plane_wave/hybrid.prm";
  const std::string extra = "--set 'Time/End time=6e-6' --set 'Output/Checkpoint interval=2.5e-6'";
  const std::string base  = "/tmp/sphfem_hybrid_mpi_test_checkpoint_";
  ASSERT_EQ(run_on(2, scene, base + "whole_2", extra), 0) << read(base + "whole_2.log");
  ASSERT_EQ(run_on(1, scene, base + "whole_1", extra), 0) << read(base + "whole_1.log");
  const Summary whole = summary_of(base + "whole_2");
  expect_same_hybrid_figures(whole, summary_of(base + "whole_1"), "uninterrupted on 1 rank");
  for (const unsigned int n : {2u, 1u, 3u})
    {
      const std::string dir = base + "2_to_" + std::to_string(n);
      ASSERT_EQ(run_on(n, scene, dir, extra + " --restart " + base + "whole_2/checkpoint_00000.h5"), 0)
        << read(dir + ".log");
      const Summary continued = summary_of(dir);
      expect_same_hybrid_figures(whole, continued, "checkpoint of 2 ranks continued on " + std::to_string(n));
      if (n == 2)
        {
          EXPECT_EQ(continued.strings.at("state_checksum"), whole.strings.at("state_checksum"));
        }
    }
  const std::string dir = base + "1_to_2";
  ASSERT_EQ(run_on(2, scene, dir, extra + " --restart " + base + "whole_1/checkpoint_00001.h5"), 0)
    << read(dir + ".log");
  expect_same_hybrid_figures(whole, summary_of(dir), "checkpoint of 1 rank continued on 2");
}

TEST(HybridMpi, MoreRanksThanZoneParticlesAreRefusedBeforeAnythingIsWritten)
{
  // A zone one column wide across the strip (8 particles at 0.2 mm) on 9 ranks: the body has
  // lattice points enough, the zone not.
  const std::string dir = "/tmp/sphfem_hybrid_mpi_test_refused";
  EXPECT_EQ(run_on(9, "plane_wave/hybrid.prm", dir,
                   "--set 'Bodies/strip/Spacing=0.0002' --set 'Hybrid/SPH zone lower corner=0.016, -1' "
                   "--set 'Hybrid/SPH zone upper corner=0.0162, 1'"),
            2);
  const std::string log   = read(dir + ".log");
  const std::string first = log.substr(0, log.find('\n') + 1);
  EXPECT_TRUE(std::regex_match(first, std::regex("^\\S+/hybrid\\.prm: Mode: Mode = hybrid on 9 MPI ranks: the "
                                                 "particles cannot be partitioned: 8 particles for 9 ranks "
                                                 "\\(every rank needs particles: use fewer ranks\\)\n$")))
    << log;
  EXPECT_EQ(log.find("Mode = hybrid", first.size()), std::string::npos) << "one line: " << log;
  EXPECT_FALSE(std::filesystem::exists(dir)) << "nothing may be written";
}
