// Particles on MPI (sph/distribution.h), whole runs under mpirun: the same state (checksum) and
// the same summary figures on 1, 2 and 3 ranks, bit for bit (compared to 1e-12 relative; only
// the timings, the rank count, the halo's counts and this process's searches may differ), on the
// paper's case (hydrodynamic and Johnson-Cook with fracture: r-z, axis images, contact between
// bodies, failed particles), walls with a periodic direction (Sod 2D), a clamped face, a fully
// periodic box; a checkpoint written on 2 ranks continued on 1 and 3 and one written on 1
// continued on 2 end with the uninterrupted run's figures; more ranks than particles are refused
// in one line before anything is written.
#include "../mpi_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <sys/wait.h>

namespace
{
  using namespace sphfem::testing_support;

  /// The scene on 1, 2 and 3 ranks: the same figures; returns the one-rank summary.
  Summary expect_rank_independent(const std::string &scene, const std::string &tag, const std::string &extra)
  {
    // Every figure to 1e-12 relative (in fact equal) and the same state.
    return sphfem::testing_support::expect_rank_independent(
      scene, "/tmp/sphfem_distribution_test_" + tag + "_", extra,
      [](const Summary &a, const Summary &b, const std::string &what) { expect_same_figures(a, b, what); });
  }
} // namespace

TEST(Distribution, PaperCaseIsIndependentOfTheRankCount)
{
  // The impact's first 0.3 us: the shock in the plate, the projectile's contact.
  const Summary s = expect_rank_independent("paper_penetration/sph.prm", "paper", "--set 'Time/End time=0.3e-6'");
  EXPECT_NEAR(s.numbers.at("n_particles"), 1800, 0.5);
  EXPECT_LT(s.numbers.at("energy_error"), 0.01);
}

TEST(Distribution, JohnsonCookFractureIsIndependentOfTheRankCount)
{
  // Past the first failures (about 200 particles have failed by 0.3 us).
  const Summary s = expect_rank_independent(
    "paper_penetration/sph.prm", "johnson_cook",
    "--set 'Time/End time=0.3e-6' --set 'Materials/steel/Strength=johnson-cook' "
    "--set 'Materials/steel/Failure=johnson-cook'");
  EXPECT_GT(s.numbers.at("n_failed"), 100.0);
}

// 3D (issue 22, check 3): the paper's case as a quarter model inside two symmetry planes at
// 20 um, with Johnson-Cook strength and fracture (all six deviator components, failed
// particles, contact between the bodies).
TEST(Distribution, ThreeDimensionalQuarterModelIsIndependentOfTheRankCount)
{
  const Summary s = expect_rank_independent(
    "paper_penetration/sph_3d.prm", "three_d",
    "--set 'Time/End time=0.3e-6' --set 'Bodies/plate/Spacing=2e-5' "
    "--set 'Bodies/projectile/Spacing=2e-5' --set 'Materials/steel/Strength=johnson-cook' "
    "--set 'Materials/steel/Failure=johnson-cook'");
  EXPECT_NEAR(s.numbers.at("n_particles"), 11405, 0.5);
  EXPECT_GT(s.numbers.at("n_failed"), 10.0);
  EXPECT_LT(s.numbers.at("energy_error"), 0.01);
}

TEST(Distribution, WallsPeriodicAndClampedFacesAreIndependentOfTheRankCount)
{
  expect_rank_independent("sod/sod_2d.prm", "sod_2d", "--set 'Time/End time=0.01'");    // walls, periodic
  expect_rank_independent("oscillating_plate/sph.prm", "plate", "--set 'Time/End time=0.002'"); // clamped
  expect_rank_independent("tension/sph.prm", "tension", "--set 'Time/End time=5e-8'");   // all periodic
}

TEST(Distribution, CheckpointsContinueOnAnotherRankCount)
{
  const std::string scene = "paper_penetration/sph.prm";
  const std::string extra = "--set 'Time/End time=0.3e-6' --set 'Materials/steel/Strength=johnson-cook' "
                            "--set 'Materials/steel/Failure=johnson-cook' --set 'Output/Checkpoint interval=0.12e-6'";
  const std::string base  = "/tmp/sphfem_distribution_test_checkpoint_";
  ASSERT_EQ(run_on(1, scene, base + "whole", extra), 0) << read(base + "whole.log");
  const Summary whole = summary_of(base + "whole");
  ASSERT_EQ(run_on(2, scene, base + "on_2", extra), 0) << read(base + "on_2.log");
  expect_same_figures(whole, summary_of(base + "on_2"), "uninterrupted on 2 ranks");
  // Written on 2 ranks at 0.12 us, continued on 1 and on 3.
  for (const unsigned int n : {1u, 3u})
    {
      const std::string dir = base + "2_to_" + std::to_string(n);
      ASSERT_EQ(run_on(n, scene, dir, extra + " --restart " + base + "on_2/checkpoint_00000.h5"), 0)
        << read(dir + ".log");
      expect_same_figures(whole, summary_of(dir), "checkpoint of 2 ranks continued on " + std::to_string(n));
    }
  // Written on 1 rank at 0.24 us, continued on 2.
  const std::string dir = base + "1_to_2";
  ASSERT_EQ(run_on(2, scene, dir, extra + " --restart " + base + "whole/checkpoint_00001.h5"), 0) << read(dir + ".log");
  expect_same_figures(whole, summary_of(dir), "checkpoint of 1 rank continued on 2");
}

TEST(Distribution, MoreRanksThanParticlesAreRefusedBeforeAnythingIsWritten)
{
  // Sod in 1D with a spacing of 0.3: 3 particles, lattice boxes of 8 points. On 5 ranks the
  // partition finds too few particles, on 9 the scene check the too few lattice points.
  const std::string dir  = "/tmp/sphfem_distribution_test_refused";
  const std::string coarse = "--set 'Bodies/left/Spacing=0.3' --set 'Bodies/right/Spacing=0.3'";
  const std::vector<std::pair<unsigned int, std::string>> cases{
    {5, "^\\S+/sod_1d\\.prm: Mode: Mode = sph on 5 MPI ranks: the particles cannot be partitioned: "
        "3 particles for 5 ranks \\(every rank needs particles: use fewer ranks\\)\n$"},
    {9, "^\\S+/sod_1d\\.prm:[0-9]+: Mode: Mode = sph on 9 MPI ranks: the scene has at most 8 particles, "
        "and every rank needs some: use fewer ranks\n$"}};
  for (const auto &[n, message] : cases)
    {
      EXPECT_EQ(run_on(n, "sod/sod_1d.prm", dir, coarse), 2);
      const std::string log   = read(dir + ".log");
      const std::string first = log.substr(0, log.find('\n') + 1);
      EXPECT_TRUE(std::regex_match(first, std::regex(message))) << log;
      EXPECT_EQ(log.find("Mode = sph", first.size()), std::string::npos) << "one line: " << log;
      EXPECT_FALSE(std::filesystem::exists(dir)) << "nothing may be written";
    }
}
