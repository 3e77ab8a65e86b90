// The one run loop (run/loop.h) behaves the same in all three modes (label regression): each
// test runs a small SPH scene (the paper's penetration at half resolution, r-z, Johnson-Cook),
// a FEM scene (the bar on its rigid wall) and a hybrid scene (the plane pulse FE -> SPH -> FE)
// through the command line and expects the same of each:
//  - a run continued from a mid-run checkpoint ends bit for bit as the uninterrupted run, its
//    records (history.csv / gauges.csv) included;
//  - SIGTERM: a checkpoint, exit 143, the progress line ended on a terminal before the message
//    (it used to be left open in SPH runs), and the run continues from the checkpoint to the
//    uninterrupted end;
//  - the guard: an injected NaN and 'Time/Max steps' stop the run with exit 3 and one line
//    naming the step, the place and the last good checkpoint; the failed state and the records
//    so far are written, no summary.json;
//  - pictures: PNG frames and the sequence at the picture times, named in the summary;
//  - progress: plain lines in a log, one line refreshed in place on a terminal, ended before
//    the summary.
#include <tests/run_sphfem.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{
  using namespace sphfem::testing_support;
  const std::string cases = std::string(SPHFEM_SOURCE_DIR) + "/cases/";

  struct Mode
  {
    std::string name;
    std::string scene;         ///< scene file and settings of a run of a few seconds at most
    std::string slow_scene;    ///< one that runs long enough to be stopped by a signal
    std::string picture_times;       ///< two times within the run
    std::string checkpoint_interval; ///< two checkpoints or more within the run
    std::string failed_state;        ///< the guard's files, as its message names them
  };

  const std::vector<Mode> modes = {
    {"sph",
     cases + "paper_penetration/sph.prm --set 'Bodies/plate/Spacing=2e-5' --set "
             "'Bodies/projectile/Spacing=2e-5' --set 'Materials/steel/Strength=johnson-cook' --set "
             "'Materials/steel/Failure=johnson-cook' --set 'Time/End time=1e-6' --set 'Output/Picture times='",
     // about 10 s after its set-up here (2 cores), long enough for SIGTERM 1 s after it on a
     // machine several times faster
     cases + "paper_penetration/sph.prm --set 'Time/End time=2e-6' --set 'Output/Picture times='",
     "0.2e-6, 0.5e-6", "0.3e-6", "unstable_state.vtu"},
    {"fem", cases + "bar_wall/fem.prm",
     cases + "plane_wave/fem.prm --set 'Bodies/strip/Spacing=0.000025'", // about 9 s
     "0, 5e-6", "8e-6", "unstable_state.vtu"},
    {"hybrid",
     cases + "plane_wave/hybrid.prm --set 'Bodies/strip/Spacing=0.0002' --set 'Time/End time=6e-6'",
     cases + "plane_wave/hybrid.prm --set 'Bodies/strip/Spacing=0.00008'", // about 10 s
     "2e-6, 4e-6", "2e-6", "unstable_state.vtu and unstable_mesh.vtu"},
    {"fem-solid",
     cases + "taylor_copper/fem.prm --set 'Bodies/bar/Spacing=0.0004' --set 'Time/End time=10e-6'",
     // half of the bar's impact: about 9 s after its set-up here (the 20 us of before ran
     // out before the signal on a faster CI machine)
     cases + "taylor_copper/fem.prm --set 'Time/End time=40e-6'", "2e-6, 6e-6", "3e-6",
     "unstable_state.vtu"},
  };

  fs::path fresh(const std::string &name)
  {
    const fs::path dir = fs::path(testing::TempDir()) / ("loop_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
  }

  /// The records a mode writes every step or every few steps.
  std::vector<std::string> records(const std::string &mode)
  {
    if (mode == "sph")
      return {"history.csv"};
    if (mode == "fem" || mode == "fem-solid")
      return {"gauges.csv"};
    return {"history.csv", "gauges.csv"};
  }

  /// Runs `arguments` on a pseudo-terminal (util-linux script), stdout and stderr together;
  /// with `seconds` > 0 the run gets SIGTERM that many seconds after it has written its
  /// parameters (the end of its set-up, whose length varies between machines far more than a
  /// step's), so that the signal meets the step loop on a fast machine as on a slow one.
  Result run_on_terminal(const std::string &arguments, const fs::path &dir, const int seconds = 0)
  {
    const std::string started = (dir / "used_parameters.prm").string();
    std::ofstream(dir / "run.sh")
      << std::string(SPHFEM_BINARY) << " " << arguments
      << (seconds > 0 ? " &\npid=$!\nn=0\nwhile [ ! -e '" + started +
                          "' ] && [ $n -lt 1200 ]; do sleep 0.05; n=$((n+1)); done\nsleep " +
                          std::to_string(seconds) + "\nkill -TERM $pid\nwait $pid\n" :
                        "\n");
    return run_command("script -qfec 'sh " + (dir / "run.sh").string() + "' /dev/null");
  }
} // namespace

TEST(RunLoop, RestartEndsBitForBitIdenticalInEveryMode)
{
  for (const auto &mode : modes)
    {
      const std::string scene =
        mode.scene + " --quiet --set 'Output/Checkpoint interval=" + mode.checkpoint_interval + "'";
      const fs::path whole = fresh(mode.name + "_whole");
      const Result   r     = run_sphfem(scene + " --output " + whole.string());
      ASSERT_EQ(r.status, 0) << mode.name << ": " << r.output;
      ASSERT_TRUE(fs::exists(whole / "checkpoint_00001.h5")) << mode.name;
      const fs::path continued = fresh(mode.name + "_continued");
      fs::remove_all(continued);
      fs::copy(whole, continued);
      fs::remove(continued / "summary.json");
      const Result c = run_sphfem(scene + " --output " + continued.string() + " --restart " +
                                  (continued / "checkpoint_00001.h5").string());
      ASSERT_EQ(c.status, 0) << mode.name << ": " << c.output;
      EXPECT_NE(state_checksum(whole), "none") << mode.name;
      EXPECT_EQ(state_checksum(continued), state_checksum(whole)) << mode.name;
      for (const auto &file : records(mode.name))
        EXPECT_EQ(read_file(continued / file), read_file(whole / file)) << mode.name << ": " << file;
    }
}

TEST(RunLoop, SigtermStopsWithACheckpointInEveryMode)
{
  for (const auto &mode : modes)
    {
      const std::string scene =
        mode.slow_scene + " --set 'Output/Write snapshots=false' --set 'Output/Progress interval=0.01'";
      const fs::path dir = fresh(mode.name + "_sigterm");
      const Result   r   = run_on_terminal(scene + " --output " + dir.string(), dir, 1);
      EXPECT_EQ(r.status, 143) << mode.name << ": " << r.output;
      // The progress line (refreshed in place) was ended before the message.
      EXPECT_NE(r.output.find("\033[K"), std::string::npos) << mode.name << ": no progress line";
      EXPECT_TRUE(std::regex_search(r.output, std::regex("\n(\r\n)?sphfem: stopped by SIGTERM at t = ")))
        << mode.name << ": " << r.output;
      ASSERT_TRUE(fs::exists(dir / "checkpoint_interrupted.h5")) << mode.name;
      EXPECT_FALSE(fs::exists(dir / "summary.json")) << mode.name;
      const Result c = run_sphfem(scene + " --quiet --output " + dir.string() + " --restart " +
                                  (dir / "checkpoint_interrupted.h5").string());
      ASSERT_EQ(c.status, 0) << mode.name << ": " << c.output;
      const fs::path whole = fresh(mode.name + "_sigterm_whole");
      ASSERT_EQ(run_sphfem(scene + " --quiet --output " + whole.string()).status, 0) << mode.name;
      EXPECT_EQ(state_checksum(dir), state_checksum(whole)) << mode.name;
    }
}

TEST(RunLoop, GuardStopsWithADiagnosisInEveryMode)
{
  for (const auto &mode : modes)
    {
      const fs::path dir = fresh(mode.name + "_nan");
      // A checkpoint after every step (the first after step 1 is number 0), the NaN after step 40.
      const Result r = run_sphfem(mode.scene + " --quiet --inject-nan 40 --set 'Output/Checkpoint "
                                               "interval=1e-12' --output " + dir.string());
      EXPECT_EQ(r.status, 3) << mode.name << ": " << r.output;
      const std::regex line("^sphfem: unstable at step 40, t = [0-9.e-]+: (FE )?(particle [0-9]+|node|cell "
                            "[0-9]+) \\(body '[a-z]+'\\) at x = \\([-0-9.e, ]+\\) has a non-finite [a-z ]*"
                            "\\(NaN or Inf\\); failed state in " + mode.failed_state +
                            "; last good checkpoint .*checkpoint_00038\\.h5\n$");
      EXPECT_TRUE(std::regex_match(r.output, line)) << mode.name << ": " << r.output;
      EXPECT_FALSE(fs::exists(dir / "summary.json")) << mode.name;
      EXPECT_TRUE(fs::exists(dir / "unstable_state.vtu")) << mode.name;
      for (const auto &file : records(mode.name))
        EXPECT_TRUE(fs::exists(dir / file)) << mode.name << ": " << file;

      const fs::path steps = fresh(mode.name + "_max_steps");
      const Result   m = run_sphfem(mode.scene + " --quiet --set 'Time/Max steps=5' --output " + steps.string());
      EXPECT_EQ(m.status, 3) << mode.name << ": " << m.output;
      EXPECT_TRUE(std::regex_match(m.output, std::regex("^sphfem: stopped at step 5, t = [0-9.e-]+: 'Time/Max "
                                                        "steps' reached \\(dt = [0-9.e-]+, set by [^)]+.*\\); "
                                                        "failed state in .*; no checkpoint was written\n$")))
        << mode.name << ": " << m.output;

    }
}

TEST(RunLoop, CollapsedStepStopsTheRun)
{
  // A stable step that falls below 'Time/Minimum step ratio' of the first stops the run as an
  // instability. With the ratio near 1, the first step in which the impact has shortened it
  // (compression, a faster sound speed, a distorted element) stops the run, and the line gives
  // both steps (the fallen one below the ratio times the first) and what set it. The modes
  // whose step changes with the state: particles, the large-deformation FE solid, the adaptive
  // hybrid (the linear FE's step is fixed).
  const std::vector<std::pair<std::string, std::string>> scenes = {
    {"sph", modes[0].scene},
    {"fem_solid", cases + "paper_penetration/fem.prm --set 'Time/End time=0.3e-6' --set 'Output/Picture times='"},
    {"adaptive", cases + "paper_penetration/adaptive.prm --set 'Time/End time=0.3e-6' --set 'Output/Picture times='"}};
  for (const auto &[name, scene] : scenes)
    {
      const fs::path collapse = fresh(name + "_min_step");
      const Result   s = run_sphfem(scene + " --quiet --set 'Time/Minimum step ratio=0.999' --output " +
                                  collapse.string());
      EXPECT_EQ(s.status, 3) << name << ": " << s.output;
      std::smatch      match;
      const std::regex fell("^sphfem: unstable at step [0-9]+, t = [0-9.e-]+: the stable step fell to ([0-9.e-]+) "
                            "s, below 'Time/Minimum step ratio' = 0.999 times the first step \\(([0-9.e-]+) s\\); "
                            "set by [^;]+; failed state in .*; no checkpoint was written\n$");
      ASSERT_TRUE(std::regex_match(s.output, match, fell)) << name << ": " << s.output;
      EXPECT_LT(std::stod(match[1]), 0.999 * std::stod(match[2])) << name;
      EXPECT_GT(std::stod(match[1]), 0.5 * std::stod(match[2])) << name; // the first such step
      EXPECT_FALSE(fs::exists(collapse / "summary.json")) << name;
      EXPECT_TRUE(fs::exists(collapse / "unstable_state.vtu")) << name;
    }
}

TEST(RunLoop, PicturesInEveryMode)
{
  for (const auto &mode : modes)
    {
      const fs::path dir = fresh(mode.name + "_pictures");
      const Result   r   = run_sphfem(mode.scene + " --quiet --set 'Output/Write snapshots=false' --set "
                                                   "'Output/Picture times=" + mode.picture_times +
                                      "' --set 'Output/Picture field=speed' --output " + dir.string());
      ASSERT_EQ(r.status, 0) << mode.name << ": " << r.output;
      for (const std::string name : {"speed_000.png", "speed_001.png", "speed_sequence.png"})
        EXPECT_GT(fs::exists(dir / "pictures" / name) ? fs::file_size(dir / "pictures" / name) : 0u, 1000u)
          << mode.name << ": " << name;
      EXPECT_NE(read_file(dir / "summary.json").find("\"pictures\": \"" + (dir / "pictures").string() + "\""),
                std::string::npos)
        << mode.name;
    }
}

TEST(RunLoop, ProgressLinesInEveryMode)
{
  const std::regex plain("\n  t = [0-9.e+-]+ s \\([0-9.]+ %\\)  step [0-9]+  dt = [0-9.e+-]+ \\([^)]+.*\\)  "
                         "wall [0-9.hms]+  ETA [0-9.hms?]+  energy error [0-9.e+-]+\n");
  for (const auto &mode : modes)
    {
      const std::string scene = mode.scene + " --set 'Output/Write snapshots=false' --set "
                                             "'Output/Progress interval=0.01'";
      const fs::path    log   = fresh(mode.name + "_progress_log");
      const Result      r     = run_sphfem(scene + " --output " + log.string());
      ASSERT_EQ(r.status, 0) << mode.name << ": " << r.output;
      EXPECT_TRUE(std::regex_search(r.output, plain)) << mode.name << ": " << r.output;
      // On a terminal: one line rewritten in place, ended before the summary is printed.
      const fs::path terminal = fresh(mode.name + "_progress_terminal");
      const Result   t        = run_on_terminal(scene + " --output " + terminal.string(), terminal);
      ASSERT_EQ(t.status, 0) << mode.name << ": " << t.output;
      EXPECT_TRUE(std::regex_search(t.output, std::regex("\r\033\\[Kt = [^\n]*energy error [0-9.e+-]+\r?\n\\{")))
        << mode.name << ": " << t.output;
    }
}
