// Run management end to end, through the command line (label regression):
//  - a run restarted from a mid-run HDF5 checkpoint ends bit for bit as the uninterrupted run
//    (summary.json's state_checksum), history and snapshot index included;
//  - a writer killed half-way through a checkpoint leaves no file under the real name, and the
//    previous checkpoint stays valid (the run continues from it to the same end);
//  - the instability guard fires on an injected NaN: exit status 3, one diagnosis line naming
//    the particle, the quantity and the last good checkpoint, no summary.json;
//  - SIGTERM: a checkpoint is written, exit status 143, and the run continues from it to the
//    same end;
//  - the renderer draws a history plot of the requested size.
// The scene: the paper's penetration case at half its resolution with Johnson-Cook strength and
// fracture (every state array in use), to 1.5 us.
#include <tests/run_sphfem.h>

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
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
  const std::string scene = std::string(SPHFEM_SOURCE_DIR) + "/cases/paper_penetration/sph.prm";
  const std::string settings =
    " --quiet --set 'Bodies/plate/Spacing=2e-5' --set 'Bodies/projectile/Spacing=2e-5'"
    " --set 'Materials/steel/Strength=johnson-cook' --set 'Materials/steel/Failure=johnson-cook'"
    " --set 'Time/End time=1.5e-6' --set 'Output/Picture times=' --set 'Output/Snapshot interval=0.5e-6'"
    " --set 'Output/Checkpoint interval=0.5e-6'";

  using sphfem::testing_support::Result;
  Result run(const std::string &arguments, const std::string &environment = "")
  {
    return sphfem::testing_support::run_sphfem(arguments, environment);
  }

  using sphfem::testing_support::read_file;
  using sphfem::testing_support::state_checksum;

  fs::path fresh(const std::string &name)
  {
    const fs::path dir = fs::path(testing::TempDir()) / ("restart_" + name);
    fs::remove_all(dir);
    return dir;
  }

  /// The uninterrupted run, once per test (ctest runs the tests in parallel processes: each
  /// has a folder of its own).
  const fs::path &reference()
  {
    static const fs::path dir = [] {
      const fs::path d =
        fresh(std::string("reference_") + testing::UnitTest::GetInstance()->current_test_info()->name());
      const Result   r = run(scene + settings + " --output " + d.string());
      EXPECT_EQ(r.status, 0) << r.output;
      return d;
    }();
    return dir;
  }
} // namespace

TEST(Restart, FromAMidRunCheckpointEndsBitForBitIdentical)
{
  const fs::path &ref = reference();
  ASSERT_TRUE(fs::exists(ref / "checkpoint_00001.h5"));
  ASSERT_NE(state_checksum(ref), "none");
  // Continue from the second checkpoint (t = 1 us) in a copy of the output folder.
  const fs::path dir = fresh("continued");
  fs::copy(ref, dir);
  fs::remove(dir / "summary.json");
  const Result r = run(scene + settings + " --output " + dir.string() + " --restart " +
                       (dir / "checkpoint_00001.h5").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(state_checksum(dir), state_checksum(ref));
  EXPECT_EQ(read_file(dir / "history.csv"), read_file(ref / "history.csv"));
  EXPECT_EQ(read_file(dir / "particles.pvd"), read_file(ref / "particles.pvd"));
}

// A finished run continued from its final checkpoint (the end time already reached: no step
// to take) ends at once with the same state and the same figures (it crashed before: the
// summary read the pair geometry of an evaluation that had not been made).
TEST(Restart, FromTheFinalCheckpointEndsAtOnceWithTheSameState)
{
  const fs::path &ref = reference();
  ASSERT_TRUE(fs::exists(ref / "checkpoint_final.h5"));
  const fs::path dir = fresh("from_final");
  const Result   r   = run(scene + settings + " --output " + dir.string() + " --restart " +
                           (ref / "checkpoint_final.h5").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(state_checksum(dir), state_checksum(ref));
  const std::regex residual("\"residual_velocity\": ([-+0-9.eE]+)");
  std::smatch      a, b;
  const std::string text_a = read_file(dir / "summary.json"), text_b = read_file(ref / "summary.json");
  ASSERT_TRUE(std::regex_search(text_a, a, residual));
  ASSERT_TRUE(std::regex_search(text_b, b, residual));
  EXPECT_NEAR(std::stod(a[1]), std::stod(b[1]), 1e-12 * std::abs(std::stod(b[1])));
}

TEST(Restart, ARestartOfAnotherSceneIsRefused)
{
  const fs::path dir = fresh("other_scene");
  const Result   r   = run(scene + settings + " --set 'Bodies/projectile/Velocity=0, -700' --output " +
                           dir.string() + " --restart " + (reference() / "checkpoint_00000.h5").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("the checkpoint was written for another scene"), std::string::npos) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("Velocity *= 0, -700"))) << r.output;
}

TEST(Restart, AKilledWriterLeavesThePreviousCheckpointValid)
{
  const fs::path dir = fresh("killed");
  // The process aborts half-way through writing its second checkpoint.
  const Result r = run(scene + settings + " --output " + dir.string(),
                       "SPHFEM_TEST_ABORT_IN_CHECKPOINT=1");
  EXPECT_NE(r.status, 0);
  EXPECT_TRUE(fs::exists(dir / "checkpoint_00000.h5"));
  EXPECT_FALSE(fs::exists(dir / "checkpoint_00001.h5"));
  EXPECT_TRUE(fs::exists(dir / "checkpoint_00001.h5.tmp"));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  // The previous one is complete: the run continues from it to the uninterrupted end.
  const Result c = run(scene + settings + " --output " + dir.string() + " --restart " +
                       (dir / "checkpoint_00000.h5").string());
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_EQ(state_checksum(dir), state_checksum(reference()));
}

// Damaged checkpoints handed to --restart: exit 2, one line naming the file; nothing written
// as a result.
TEST(Restart, ADamagedCheckpointIsRefusedInOneLine)
{
  const fs::path  dir   = fresh("damaged");
  fs::create_directories(dir);
  const std::string bytes = read_file(reference() / "checkpoint_00000.h5");
  ASSERT_GT(bytes.size(), 10000u);
  // A bit flipped in the middle (the particle arrays), the file cut to half, a snapshot.
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x04;
  std::ofstream(dir / "flipped.h5", std::ios::binary) << flipped;
  std::ofstream(dir / "truncated.h5", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  fs::copy_file(reference() / "particles_00001.vtu", dir / "snapshot.vtu");
  for (const std::string name : {"flipped.h5", "truncated.h5", "snapshot.vtu"})
    {
      const fs::path file = dir / name;
      const Result r = run(scene + settings + " --output " + (dir / "out").string() + " --restart " +
                           file.string());
      EXPECT_EQ(r.status, 2) << name << ": " << r.output;
      EXPECT_TRUE(std::regex_match(r.output, std::regex("^" + file.string() + ": [^\n]+\n$")))
        << name << ": " << r.output;
      EXPECT_FALSE(fs::exists(dir / "out" / "summary.json")) << name;
    }
}

namespace
{
  /// A disk that fills while `file` is written (its temporary name is a link to /dev/full): exit
  /// 4 with the one line `message`, no summary.json, neither `file` nor its temporary left;
  /// the run continues from checkpoint_00000.h5 (written at 0.5 us, before) to the
  /// uninterrupted end.
  void expect_disk_full(const std::string &tag, const std::string &file, const std::string &message)
  {
    const fs::path dir = fresh(tag);
    fs::create_directories(dir);
    fs::create_symlink("/dev/full", dir / (file + ".tmp"));
    const Result r = run(scene + settings + " --output " + dir.string());
    EXPECT_EQ(r.status, 4) << r.output;
    EXPECT_TRUE(std::regex_match(r.output, std::regex(message))) << r.output;
    EXPECT_FALSE(fs::exists(dir / "summary.json"));
    EXPECT_FALSE(fs::exists(dir / file));
    EXPECT_FALSE(fs::is_symlink(dir / (file + ".tmp")));
    const Result c = run(scene + settings + " --output " + dir.string() + " --restart " +
                         (dir / "checkpoint_00000.h5").string());
    ASSERT_EQ(c.status, 0) << c.output;
    EXPECT_EQ(state_checksum(dir), state_checksum(reference()));
  }
} // namespace

// The snapshot at 1 us (the second after t = 0), due before the second checkpoint.
TEST(Restart, ADiskFullDuringASnapshotKeepsThePreviousCheckpoint)
{
  expect_disk_full("disk_full", "particles_00002.vtu",
                   "^sphfem: cannot write \\S+particles_00002\\.vtu \\(No space left on device\\); last "
                   "good checkpoint \\S+checkpoint_00000\\.h5\n$");
}

// The second checkpoint (1 us): the half-written file goes, the previous one stays valid.
TEST(Restart, ADiskFullDuringACheckpointKeepsThePreviousOne)
{
  expect_disk_full("disk_full_checkpoint", "checkpoint_00001.h5",
                   "^sphfem: cannot write checkpoint \\S+checkpoint_00001\\.h5 \\([^\n]+\\); last good "
                   "checkpoint \\S+checkpoint_00000\\.h5\n$");
}

TEST(InstabilityGuard, FiresOnAnInjectedNaN)
{
  const fs::path dir = fresh("nan");
  // Checkpoints every 0.5 us (about 390 steps at this resolution), the NaN after step 900.
  const Result r = run(scene + settings + " --output " + dir.string() + " --inject-nan 900");
  EXPECT_EQ(r.status, 3) << r.output;
  const std::regex line("^sphfem: unstable at step 900, t = [0-9.e-]+: particle [0-9]+ \\(body "
                        "'(plate|projectile)'\\) at x = \\([-0-9.e ]+\\) has a non-finite value "
                        "\\(NaN or Inf\\); failed state in unstable_state.vtu; last good checkpoint "
                        ".*checkpoint_0000[12]\\.h5\n$");
  EXPECT_TRUE(std::regex_match(r.output, line)) << r.output;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "checkpoint_00001.h5"));
  EXPECT_TRUE(fs::exists(dir / "particles_00002.vtu")); // the snapshots so far are kept
}

TEST(Signals, SigtermWritesACheckpointToContinueFrom)
{
  const fs::path dir = fresh("sigterm");
  fs::create_directories(dir);
  // The full-resolution scene (about 6 s to 1.5 us after its set-up); SIGTERM 1 s after it.
  const std::string slow = " --quiet --set 'Time/End time=1.5e-6' --set 'Output/Picture times='"
                           " --set 'Output/Write snapshots=false'";
  const int status = sphfem::testing_support::run_sphfem_and_terminate(
    scene + slow + " --output " + dir.string(), (dir / "log.txt").string(), 1, dir / "used_parameters.prm");
  EXPECT_EQ(status, 143) << read_file(dir / "log.txt");
  EXPECT_NE(read_file(dir / "log.txt").find("stopped by SIGTERM"), std::string::npos) << read_file(dir / "log.txt");
  ASSERT_TRUE(fs::exists(dir / "checkpoint_interrupted.h5"));
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  const Result c = run(scene + slow + " --output " + dir.string() + " --restart " +
                       (dir / "checkpoint_interrupted.h5").string());
  ASSERT_EQ(c.status, 0) << c.output;
  // Against the same run uninterrupted.
  const fs::path whole = fresh("sigterm_reference");
  ASSERT_EQ(run(scene + slow + " --output " + whole.string()).status, 0);
  EXPECT_EQ(state_checksum(dir), state_checksum(whole));
}

TEST(Renderer, HistoryPlotHasTheRequestedSize)
{
  const fs::path &ref     = reference();
  const std::string command = "/usr/bin/python3 " + std::string(SPHFEM_SOURCE_DIR) +
                              "/tools/render.py " + ref.string() + " --history --size 900x700 > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream in(ref / "pictures" / "history.png", std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char *>(h), 24);
  ASSERT_TRUE(in && h[1] == 'P' && h[2] == 'N' && h[3] == 'G');
  const unsigned int width  = (h[16] << 24) | (h[17] << 16) | (h[18] << 8) | h[19];
  const unsigned int height = (h[20] << 24) | (h[21] << 16) | (h[22] << 8) | h[23];
  EXPECT_EQ(width, 900u);
  EXPECT_EQ(height, 700u);
}
