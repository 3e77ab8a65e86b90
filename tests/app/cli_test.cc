// The command line end to end: bad input gives one line FILE:LINE: ENTRY: reason, exit status 2
// and no summary.json; a good scene writes every output file.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace
{
  struct Result
  {
    int         status;
    std::string output;
  };

  Result run(const std::string &arguments)
  {
    const std::string command = std::string(SPHFEM_BINARY) + " " + arguments + " 2>&1";
    Result            r{-1, ""};
    FILE *            pipe = popen(command.c_str(), "r");
    char              buffer[4096];
    while (fgets(buffer, sizeof(buffer), pipe))
      r.output += buffer;
    const int raw = pclose(pipe);
    r.status      = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    return r;
  }

  const std::string good_scene = R"(set Dimension = 1
subsection Time
  set End time = 0.01
end
subsection Domain
  set Lower boundary = wall
  set Upper boundary = wall
end
subsection Materials
  subsection gas
    set Equation of state = ideal-gas
    set Gamma = 1.4
  end
end
subsection Bodies
  subsection left
    set Material     = gas
    set Lower corner = 0
    set Upper corner = 0.5
    set Spacing      = 0.01
    set Density      = 1
    set Pressure     = 1
  end
  subsection right
    set Material     = gas
    set Lower corner = 0.5
    set Upper corner = 1
    set Spacing      = 0.01
    set Density      = 0.125
    set Pressure     = 0.1
  end
end
)";

  /// Writes the good scene with `from` replaced by `to` and runs it; returns the result.
  Result run_edited(const std::string &from, const std::string &to, const std::string &name)
  {
    std::string text = good_scene;
    const auto  k    = text.find(from);
    EXPECT_NE(k, std::string::npos) << from;
    text.replace(k, from.size(), to);
    const fs::path dir = fs::path(testing::TempDir()) / ("cli_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "scene.prm") << text;
    Result r = run((dir / "scene.prm").string() + " --quiet --output " + (dir / "out").string());
    EXPECT_FALSE(fs::exists(dir / "out" / "summary.json")) << name << ": a summary was written";
    return r;
  }

  void expect_input_error(const std::string &from, const std::string &to, const std::string &name,
                          const std::string &entry, const std::string &reason_regex)
  {
    const Result r = run_edited(from, to, name);
    EXPECT_EQ(r.status, 2) << name << ": " << r.output;
    // Exactly one line: FILE:LINE: ENTRY: reason.
    const std::regex line("^\\S+scene\\.prm:[0-9]+: " + entry + ": " + reason_regex + "\n$");
    EXPECT_TRUE(std::regex_match(r.output, line)) << name << ": " << r.output;
  }
} // namespace

TEST(CommandLine, GoodSceneWritesEveryOutput)
{
  const fs::path dir = fs::path(testing::TempDir()) / "cli_good";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "scene.prm") << good_scene;
  const Result r = run((dir / "scene.prm").string() + " --quiet --output " + (dir / "out").string() +
                       " --set \"Time/End time=0.02\"");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char *f : {"summary.json", "used_parameters.prm", "git_revision.txt", "particles.pvd",
                        "particles_00000.vtu", "particles_00001.vtu"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  std::ifstream     in(dir / "out" / "summary.json");
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char *key : {"wall_time_s", "n_steps", "n_particles", "particle_steps_per_s",
                          "momentum_error", "energy_error"})
    EXPECT_NE(json.find(std::string("\"") + key + "\""), std::string::npos) << key;
  // --set took effect and is recorded in the parameters used.
  EXPECT_NE(json.find("\"end_time\": 0.02"), std::string::npos) << json;
  std::ifstream     used(dir / "out" / "used_parameters.prm");
  const std::string prm((std::istreambuf_iterator<char>(used)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(std::regex_search(prm, std::regex("set End time +=  *0.02")));
}

TEST(CommandLine, BadInputIsOneLineWithExitStatus2)
{
  expect_input_error("set Gamma = 1.4", "set Gama = 1.4", "typo", "Materials/gas/Gama", "unknown entry");
  expect_input_error("set Spacing      = 0.01\n    set Density      = 1\n",
                     "set Spacing      = abc\n    set Density      = 1\n", "type",
                     "Bodies/left/Spacing", "'abc' is not .*");
  expect_input_error("    set Density      = 0.125\n", "", "missing", "Bodies/right/Density",
                     "mandatory entry is not set");
  expect_input_error("set Density      = 1\n", "set Density      = 0\n", "zero_density",
                     "Bodies/left/Density", "must be > 0 .*");
  expect_input_error("set Spacing      = 0.01\n    set Density      = 0.125",
                     "set Spacing      = -0.01\n    set Density      = 0.125", "negative_spacing",
                     "Bodies/right/Spacing", "'-0.01' is not .*");
  expect_input_error("set End time = 0.01", "set End time = -1", "negative_end_time",
                     "Time/End time", "must be > 0 .*");
  expect_input_error("set Dimension = 1", "set Dimension = 1\nsubsection SPH\n  set Smoothing factor = 0\nend",
                     "zero_smoothing", "SPH/Smoothing factor", "must be > 0 .*");
  expect_input_error("set Material     = gas\n    set Lower corner = 0.5",
                     "set Material     = steel\n    set Lower corner = 0.5", "unknown_material",
                     "Bodies/right/Material", "unknown material 'steel'");
  expect_input_error("set Lower corner = 0.5", "set Lower corner = 0.4", "overlap",
                     "Bodies/(left|right)/Shape", "body '.*' overlaps body '.*'");
  expect_input_error("subsection Time", "subsection Tim", "unknown_subsection", "Tim",
                     "unknown subsection");
  expect_input_error("set Dimension = 1", "set Dimension = 1\nset Mode = hybrid", "mode", "Mode",
                     "mode 'hybrid' is not available.*");
}

TEST(CommandLine, BadOverrideAndMissingFile)
{
  Result r = run("/nonexistent/scene.prm --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("/nonexistent/scene.prm:0: scene: cannot open the file"), std::string::npos);
  const fs::path dir = fs::path(testing::TempDir()) / "cli_override";
  fs::create_directories(dir);
  std::ofstream(dir / "scene.prm") << good_scene;
  r = run((dir / "scene.prm").string() + " --quiet --output " + (dir / "out").string() +
          " --set \"Time/End tme=1\"");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.output, "--set 1: Time/End tme: unknown entry\n");
}

TEST(CommandLine, PrintedDefaultSceneIsCompleteAndRuns)
{
  const fs::path dir = fs::path(testing::TempDir()) / "cli_defaults";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Result printed = run("--print-parameters");
  ASSERT_EQ(printed.status, 0);
  // Every entry carries a documentation comment.
  EXPECT_NE(printed.output.find("# Simulated end time (s), > 0."), std::string::npos);
  EXPECT_NE(printed.output.find("subsection Bodies"), std::string::npos);
  std::ofstream(dir / "defaults.prm") << printed.output;
  const Result r = run((dir / "defaults.prm").string() + " --quiet --output " + (dir / "out").string() +
                       " --set \"Time/End time=0.01\"");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
}
