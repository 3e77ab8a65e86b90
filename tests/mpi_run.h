#pragma once
// Whole runs under mpirun for the MPI tests (tests/sph/distribution_test.cc,
// tests/coupling/hybrid_mpi_test.cc): a scene on n ranks into a folder, and its summary.json.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace sphfem::testing_support
{
  inline std::string read(const std::string &file)
  {
    std::ifstream     in(file);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  /// Runs a scene of cases/ on n ranks (one thread each) into `dir` (its output in dir.log),
  /// without snapshots or pictures; returns the exit status.
  inline int run_on(const unsigned int n_ranks, const std::string &scene, const std::string &dir,
                    const std::string &extra)
  {
    // CI runs as root; Open MPI refuses that unless told, and may have fewer slots than ranks.
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    std::filesystem::remove_all(dir);
    const std::string command = std::string(MPIEXEC) + " --oversubscribe -np " + std::to_string(n_ranks) +
                                " " + SPHFEM_BINARY + " " + SPHFEM_SOURCE_DIR + "/cases/" + scene +
                                " --quiet --threads 1 --output " + dir +
                                " --set 'Output/Write snapshots=false' --set 'Output/Picture times=' " +
                                extra + " > " + dir + ".log 2>&1";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  /// summary.json's numbers and strings.
  struct Summary
  {
    std::map<std::string, double>      numbers;
    std::map<std::string, std::string> strings;
  };
  inline Summary summary_of(const std::string &dir)
  {
    Summary           s;
    const std::string text = read(dir + "/summary.json");
    const std::regex  number("\"([a-z_0-9]+)\": ([-+0-9.eE]+|nan|inf)[,\n]");
    const std::regex  string("\"([a-z_0-9]+)\": \"([^\"]*)\"");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), number); it != std::sregex_iterator(); ++it)
      s.numbers[(*it)[1]] = std::stod((*it)[2]);
    for (auto it = std::sregex_iterator(text.begin(), text.end(), string); it != std::sregex_iterator(); ++it)
      s.strings[(*it)[1]] = (*it)[2];
    return s;
  }

  /**
   * Every figure of b as in a to 1e-12 relative, but the timings and the distribution's own
   * counts; those in `fractions` (round-off measures, fractions of a scale) to 1e-12 absolute.
   * The same dt reason and, with `same_state`, the same state checksum.
   */
  inline void expect_same_figures(const Summary &a, const Summary &b, const std::string &what,
                                  const std::set<std::string> &fractions = {}, const bool same_state = true)
  {
    static const std::set<std::string> differ{
      "wall_time_s", "step_loop_wall_time_s", "particle_steps_per_s", "particle_steps_per_s_per_core",
      "n_ranks", "n_threads", "n_neighbour_searches", "n_halo_particles", "max_halo_particles_per_rank",
      "halo_bytes_per_evaluation", "max_particles_per_rank", "min_particles_per_rank",
      "n_migrated_particles", "n_repartitions", "largest_load_imbalance"};
    ASSERT_GT(a.numbers.size(), 15u) << what;
    for (const auto &[key, value] : a.numbers)
      {
        if (differ.count(key))
          continue;
        ASSERT_TRUE(b.numbers.count(key)) << key << " missing: " << what;
        const double tolerance = fractions.count(key) ? 1e-12 : 1e-12 * std::abs(value);
        EXPECT_NEAR(b.numbers.at(key), value, tolerance) << key << ": " << what;
      }
    if (same_state)
      {
        ASSERT_TRUE(a.strings.count("state_checksum"));
        EXPECT_EQ(b.strings.at("state_checksum"), a.strings.at("state_checksum")) << what;
      }
    EXPECT_EQ(b.strings.at("last_dt_reason"), a.strings.at("last_dt_reason")) << what;
  }

  /// How two summaries are compared: (one rank's, n ranks', what).
  using CompareSummaries = std::function<void(const Summary &, const Summary &, const std::string &)>;

  /// The scene on 1, 2 and 3 ranks into `base`1, 2, 3: `compare` each with the first; every
  /// rank holds particles and a halo. Returns the one-rank summary.
  inline Summary expect_rank_independent(const std::string &scene, const std::string &base,
                                         const std::string &extra, const CompareSummaries &compare)
  {
    EXPECT_EQ(run_on(1, scene, base + "1", extra), 0) << read(base + "1.log");
    const Summary one = summary_of(base + "1");
    EXPECT_NEAR(one.numbers.at("n_ranks"), 1.0, 0.0);
    for (const unsigned int n : {2u, 3u})
      {
        const std::string dir = base + std::to_string(n);
        EXPECT_EQ(run_on(n, scene, dir, extra), 0) << read(dir + ".log");
        const Summary many = summary_of(dir);
        EXPECT_NEAR(many.numbers.at("n_ranks"), n, 0.0);
        EXPECT_GT(many.numbers.at("min_particles_per_rank"), 0.0);
        EXPECT_GT(many.numbers.at("n_halo_particles"), 0.0);
        compare(one, many, scene + " on " + std::to_string(n) + " ranks");
      }
    return one;
  }
} // namespace sphfem::testing_support
