// Run management of FEM and hybrid runs, end to end through the command line (label
// regression; the SPH side is tests/app/restart_test.cc, the FEM restart on 2 ranks is in
// tests/fem/mpi_test.cc):
//  - a FEM run (the plane wave, 513 steps) and a hybrid run (the SPH-FE plane wave at 0.2 mm)
//    restarted from a mid-run HDF5 checkpoint end bit for bit as the uninterrupted run
//    (summary.json's state_checksum; gauges.csv and the snapshot indices identical);
//  - a restart from another scene's checkpoint or a file that is no checkpoint is refused
//    (exit 2, one line naming the file);
//  - the instability guard: a steel bar driven at 5000 m/s into a rigid wall (0.86 c_L: the
//    central-difference step overshoots and the cell at the wall folds over in step 5) stops
//    with exit 3 naming the inverted cell, its body and place, and the last good checkpoint;
//    an injected NaN is named with its node;
//  - a killed writer leaves the previous checkpoint valid (the hybrid run continues from it);
//  - SIGTERM: a hybrid run writes a checkpoint, exits 143, and continues from it to the same end;
//  - the FEM run's pictures: PNG frames of the deformed mesh of the requested size; the time
//    histories of FEM and hybrid runs (gauges.csv, history.csv) drawn by the same tool.
#include <tests/run_sphfem.h>

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace
{
  const std::string cases = std::string(SPHFEM_SOURCE_DIR) + "/cases/";
  const std::string fem_scene =
    cases + "plane_wave/fem.prm --quiet --set 'Output/Checkpoint interval=4e-6'";
  const std::string hybrid_scene =
    cases + "plane_wave/hybrid.prm --quiet --set 'Bodies/strip/Spacing=0.0002' --set 'Time/End "
            "time=6e-6' --set 'Output/Checkpoint interval=2e-6'";

  using sphfem::testing_support::Result;
  Result run(const std::string &arguments, const std::string &environment = "")
  {
    return sphfem::testing_support::run_sphfem(arguments, environment);
  }

  using sphfem::testing_support::read_file;
  using sphfem::testing_support::state_checksum;
  /// A deal.II .pvd without its line of the writing date.
  std::string read_pvd(const fs::path &file)
  {
    return std::regex_replace(read_file(file), std::regex("#This file was generated[^\n]*\n"), "");
  }

  /// The run continued from `checkpoint` in `dir` ends as the same scene run whole.
  void expect_continues_to_the_end(const std::string &scene, const fs::path &dir,
                                   const std::string &checkpoint, const fs::path &whole)
  {
    const Result c = run(scene + " --output " + dir.string() + " --restart " + (dir / checkpoint).string());
    ASSERT_EQ(c.status, 0) << c.output;
    ASSERT_EQ(run(scene + " --output " + whole.string()).status, 0);
    EXPECT_EQ(state_checksum(dir), state_checksum(whole));
  }

  fs::path fresh(const std::string &name)
  {
    const fs::path dir = fs::path(testing::TempDir()) / ("solver_restart_" + name);
    fs::remove_all(dir);
    return dir;
  }

  /// Runs `scene` whole into `name`_reference, then from checkpoint_00001.h5 in a copy.
  void expect_restart_identical(const std::string &scene, const std::string &name,
                                const std::vector<std::string> &same_files)
  {
    const fs::path ref = fresh(name + "_reference");
    const Result   r   = run(scene + " --output " + ref.string());
    ASSERT_EQ(r.status, 0) << r.output;
    ASSERT_TRUE(fs::exists(ref / "checkpoint_00001.h5"));
    ASSERT_NE(state_checksum(ref), "none");
    const fs::path dir = fresh(name + "_continued");
    fs::copy(ref, dir);
    fs::remove(dir / "summary.json");
    const Result c = run(scene + " --output " + dir.string() + " --restart " +
                         (dir / "checkpoint_00001.h5").string());
    ASSERT_EQ(c.status, 0) << c.output;
    EXPECT_EQ(state_checksum(dir), state_checksum(ref));
    for (const auto &f : same_files)
      EXPECT_EQ(read_pvd(dir / f), read_pvd(ref / f)) << f;
    EXPECT_NE(read_file(dir / "summary.json").find("\"restarted_from\": \"" + (dir / "checkpoint_00001.h5").string()),
              std::string::npos);
  }
} // namespace

TEST(FemRestart, FromAMidRunCheckpointEndsBitForBitIdentical)
{
  expect_restart_identical(fem_scene, "fem", {"gauges.csv", "fem.pvd"});
}

TEST(HybridRestart, FromAMidRunCheckpointEndsBitForBitIdentical)
{
  expect_restart_identical(hybrid_scene, "hybrid",
                           {"gauges.csv", "gauge_velocity.csv", "history.csv", "hybrid.pvd", "particles.pvd",
                            "fem.pvd", "mesh.pvd"});
}

// The interface particles' own stress (and its rates) travels with the checkpoint: without it
// the continued run would start the layer from the FE stress and end elsewhere.
TEST(HybridRestart, WithOwnInterfaceStressEndsBitForBitIdentical)
{
  expect_restart_identical(hybrid_scene + " --set 'Hybrid/Force return=layer' --set 'Hybrid/Interface stress=sph'",
                           "hybrid_own", {"gauges.csv", "history.csv"});
}

// The adaptive hybrid (cases/paper_penetration/adaptive.prm, 0.4 us, a checkpoint every
// 0.15 us, with ties): elements convert before the checkpoint and after it; the continued run
// has the particles made before it (more than the scene's, which are none), their rates, the
// contact's allowances, ties and last forces, and the accounts, and ends bit for bit as the
// uninterrupted run.
TEST(AdaptiveRestart, AcrossConversionsEndsBitForBitIdentical)
{
  const std::string scene = cases + "paper_penetration/adaptive.prm --quiet --set 'Time/End time=4e-7' "
                                    "--set 'Output/Checkpoint interval=1.5e-7' --set 'Output/Picture times=' "
                                    "--set 'Hybrid/Tie converted particles=true'";
  expect_restart_identical(scene, "adaptive", {"history.csv", "particles.pvd", "mesh.pvd"});
  // Conversions on both sides of the checkpoint (history.csv: time, ..., n_converted, error).
  const fs::path        ref = fs::path(testing::TempDir()) / "solver_restart_adaptive_reference";
  std::istringstream    csv(read_file(ref / "history.csv"));
  std::string           line;
  double                before = -1.0, last = -1.0;
  std::getline(csv, line);
  while (std::getline(csv, line))
    {
      std::vector<double> row;
      std::stringstream   cells(line);
      for (std::string c; std::getline(cells, c, ',');)
        row.push_back(std::stod(c));
      ASSERT_EQ(row.size(), 8u) << line;
      if (row[0] <= 1.5e-7)
        before = row[6];
      last = row[6];
    }
  EXPECT_GT(before, 0.0);
  EXPECT_GT(last, before);
}

// The adaptive wide plate with subcycling (cases/wide_plate/adaptive.prm, FEM/Subcycles = 8,
// 1.2 us, a checkpoint every 0.5 us): the checkpoints fall between subcycled steps (the fast
// cells, their forces and the substep limit in the state); the continued run ends bit for bit
// as the uninterrupted one.
TEST(AdaptiveRestart, SubcycledEndsBitForBitIdentical)
{
  const std::string scene = cases + "wide_plate/adaptive.prm --quiet --set 'Time/End time=1.2e-6' "
                                    "--set 'Output/Checkpoint interval=5e-7' --set 'Output/Picture times='";
  expect_restart_identical(scene, "adaptive_subcycled", {"history.csv", "mesh.pvd"});
}

TEST(FemRestart, AnotherScenesCheckpointIsRefused)
{
  const fs::path ref = fresh("refused_reference");
  ASSERT_EQ(run(fem_scene + " --output " + ref.string()).status, 0);
  const fs::path dir = fresh("refused");
  Result         r   = run(cases + "bar_wall/fem.prm --quiet --output " + dir.string() + " --restart " +
                           (ref / "checkpoint_00000.h5").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("checkpoint_00000.h5: the checkpoint was written for another scene"),
            std::string::npos)
    << r.output;
  // A hybrid scene does not take a FEM checkpoint, nor any scene a file that is no checkpoint.
  r = run(hybrid_scene + " --output " + dir.string() + " --restart " + (ref / "checkpoint_00000.h5").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("not a 'sphfem hybrid checkpoint 3' file (it is a 'sphfem FEM checkpoint 2')"),
            std::string::npos)
    << r.output;
  r = run(fem_scene + " --output " + dir.string() + " --restart " + (ref / "gauges.csv").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("gauges.csv: not a 'sphfem FEM checkpoint 2' file (or unreadable)"),
            std::string::npos)
    << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST(InstabilityGuard, FiresOnAnInvertedElement)
{
  const fs::path dir = fresh("inverted");
  // A checkpoint after every step (dt = 3.4e-8 s).
  const Result r = run(cases + "bar_wall/fem.prm --quiet --set 'Bodies/bar/Velocity=-5000, 0' "
                               "--set 'Output/Checkpoint interval=1e-8' --output " + dir.string());
  EXPECT_EQ(r.status, 3) << r.output;
  const std::regex line("^sphfem: unstable at step ([0-9]+), t = [0-9.e-]+: cell [0-9]+ \\(body "
                        "'bar'\\) at x = \\([-0-9.e]+, [-0-9.e]+\\) is inverted \\(its deformed "
                        "corner Jacobian is -[0-9.e]+ % of the undeformed\\); failed state in "
                        "unstable_state.vtu; last good checkpoint .*checkpoint_([0-9]+)\\.h5\n$");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(r.output, m, line)) << r.output;
  // The last good checkpoint is the step before.
  EXPECT_EQ(std::stoi(m[2]) + 2, std::stoi(m[1]));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "unstable_state.vtu"));
  EXPECT_GT(fs::file_size(dir / ("checkpoint_" + std::string(m[2]) + ".h5")), 1000u);
  // At 2500 m/s (0.43 c_L) the bar rebounds: no cell inverts.
  const Result ok = run(cases + "bar_wall/fem.prm --quiet --set 'Bodies/bar/Velocity=-2500, 0' "
                                "--set 'Output/Write snapshots=false' --output " + dir.string() + "_ok");
  EXPECT_EQ(ok.status, 0) << ok.output;
}

TEST(InstabilityGuard, FemFiresOnAnInjectedNaN)
{
  const fs::path dir = fresh("fem_nan");
  const Result   r   = run(cases + "bar_wall/fem.prm --quiet --inject-nan 50 "
                                   "--set 'Output/Checkpoint interval=1e-6' --output " + dir.string());
  EXPECT_EQ(r.status, 3) << r.output;
  const std::regex line("^sphfem: unstable at step 50, t = [0-9.e-]+: node \\(body 'bar'\\) at x = "
                        "\\([-0-9.e]+, [-0-9.e]+\\) has a non-finite displacement \\(NaN or Inf\\); "
                        "failed state in unstable_state.vtu; last good checkpoint "
                        ".*checkpoint_00000\\.h5\n$");
  EXPECT_TRUE(std::regex_match(r.output, line)) << r.output;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
}

TEST(HybridRestart, AKilledWriterLeavesThePreviousCheckpointValid)
{
  const fs::path dir = fresh("killed");
  const Result   r   = run(hybrid_scene + " --output " + dir.string(), "SPHFEM_TEST_ABORT_IN_CHECKPOINT=1");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(fs::exists(dir / "checkpoint_00000.h5"));
  EXPECT_FALSE(fs::exists(dir / "checkpoint_00001.h5"));
  EXPECT_TRUE(fs::exists(dir / "checkpoint_00001.h5.tmp"));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  expect_continues_to_the_end(hybrid_scene, dir, "checkpoint_00000.h5", fresh("killed_reference"));
}

TEST(Signals, SigtermStopsAHybridRunWithACheckpointToContinueFrom)
{
  const fs::path dir = fresh("sigterm");
  fs::create_directories(dir);
  // The shipped resolution (0.1 mm, about 6 s to 12 us after its set-up); SIGTERM 1 s after it.
  const std::string scene = cases + "plane_wave/hybrid.prm --quiet --set 'Output/Write snapshots=false'";
  const int status = sphfem::testing_support::run_sphfem_and_terminate(
    scene + " --output " + dir.string(), (dir / "log.txt").string(), 1, dir / "used_parameters.prm");
  EXPECT_EQ(status, 143) << read_file(dir / "log.txt");
  EXPECT_NE(read_file(dir / "log.txt").find("stopped by SIGTERM"), std::string::npos) << read_file(dir / "log.txt");
  ASSERT_TRUE(fs::exists(dir / "checkpoint_interrupted.h5"));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  expect_continues_to_the_end(scene, dir, "checkpoint_interrupted.h5", fresh("sigterm_reference"));
}

TEST(Renderer, FemPicturesShowTheDeformedMesh)
{
  const fs::path dir = fresh("fem_pictures");
  const Result   r   = run(cases + "bar_wall/fem.prm --quiet --set 'Output/Picture times=0, 5e-6, 10e-6' "
                                   "--set 'Output/Picture field=speed' --output " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "mesh.pvd"));
  for (const std::string name : {"speed_000.png", "speed_002.png", "speed_sequence.png"})
    EXPECT_TRUE(fs::exists(dir / "pictures" / name)) << name;
  // A frame of the requested size.
  const std::string command = "/usr/bin/python3 " + std::string(SPHFEM_SOURCE_DIR) + "/tools/render.py " +
                              dir.string() + " --field von_mises --times 5e-6 --size 640x480 > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream in(dir / "pictures" / "von_mises_000.png", std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char *>(h), 24);
  ASSERT_TRUE(in && h[1] == 'P' && h[2] == 'N' && h[3] == 'G');
  EXPECT_EQ((h[16] << 24) | (h[17] << 16) | (h[18] << 8) | h[19], 640);
  EXPECT_EQ((h[20] << 24) | (h[21] << 16) | (h[22] << 8) | h[23], 480);
  // The time history of the wall force from gauges.csv.
  const std::string history = "/usr/bin/python3 " + std::string(SPHFEM_SOURCE_DIR) + "/tools/render.py " +
                              dir.string() + " --history > /dev/null";
  ASSERT_EQ(std::system(history.c_str()), 0);
  EXPECT_GT(fs::file_size(dir / "pictures" / "gauges.png"), 1000u);
}

TEST(Renderer, HybridHistoryHoldsBothPartsEnergies)
{
  const fs::path dir = fresh("hybrid_history");
  const Result   r   = run(hybrid_scene + " --set 'Output/History every=10' --output " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::istringstream rows(read_file(dir / "history.csv"));
  std::string        header, first, line, last;
  std::getline(rows, header);
  std::getline(rows, first);
  while (std::getline(rows, line))
    last = line;
  EXPECT_EQ(header, "time,sph_energy,fe_kinetic_energy,fe_strain_energy,traction_work,total_energy,energy_error");
  // The last row's energy error is within the run's worst (summary.json's energy_error).
  const double error = std::stod(last.substr(last.rfind(',') + 1));
  std::smatch  m;
  const std::string summary = read_file(dir / "summary.json");
  ASSERT_TRUE(std::regex_search(summary, m, std::regex("\"energy_error\": ([-+0-9.eE]+)")));
  EXPECT_LE(std::abs(error), std::stod(m[1]) * (1.0 + 1e-9));
  for (const std::string csv : {"history.csv", "gauges.csv"})
    {
      const std::string command = "/usr/bin/python3 " + std::string(SPHFEM_SOURCE_DIR) + "/tools/render.py " +
                                  dir.string() + " --history --csv " + csv + " > /dev/null";
      EXPECT_EQ(std::system(command.c_str()), 0) << csv;
    }
  EXPECT_TRUE(fs::exists(dir / "pictures" / "history.png"));
  EXPECT_TRUE(fs::exists(dir / "pictures" / "gauges.png"));
}
