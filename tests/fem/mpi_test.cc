// MPI: the FEM engine gives the same answer on 1, 2 and 3 ranks (p4est partitions the mesh
// differently each time; only the order of floating-point sums may change), to 1e-12 relative.
// Runs the binary under mpirun on the plane-wave scene (a 2D strip with tractions and gauges)
// and on the r-z cylinder (axis-free, damping, three gauges), and compares summary.json figures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <sys/wait.h>

namespace
{
  /// Runs the scene on n ranks; returns summary.json's text ("" if the run failed).
  std::string run_on(const unsigned int n_ranks, const std::string &scene, const std::string &tag)
  {
    const std::string dir = "/tmp/sphfem_mpi_test_" + tag + "_" + std::to_string(n_ranks);
    // CI runs as root; Open MPI refuses that unless told, and may have fewer slots than ranks.
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    const std::string command = std::string(MPIEXEC) + " --oversubscribe -np " +
                                std::to_string(n_ranks) + " " + SPHFEM_BINARY + " " +
                                SPHFEM_SOURCE_DIR + "/cases/" + scene + " --quiet --output " + dir +
                                " --set 'Output/Write snapshots=false' > " + dir + ".log 2>&1";
    std::filesystem::remove(dir + "/summary.json");
    const int status = std::system(command.c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command;
    std::ifstream     in(dir + "/summary.json");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  double number(const std::string &json, const std::string &key)
  {
    const std::regex re("\"" + key + "\": ([-+0-9.eE]+)");
    std::smatch      m;
    if (!std::regex_search(json, m, re))
      {
        ADD_FAILURE() << "no " << key << " in summary";
        return std::nan("");
      }
    return std::stod(m[1]);
  }

  void expect_same(const std::string &scene, const std::string &tag,
                   const std::vector<std::string> &keys)
  {
    const std::string one = run_on(1, scene, tag);
    ASSERT_FALSE(one.empty());
    EXPECT_NEAR(number(one, "n_ranks"), 1.0, 0.0);
    for (const unsigned int n : {2u, 3u})
      {
        const std::string many = run_on(n, scene, tag);
        ASSERT_FALSE(many.empty());
        EXPECT_NEAR(number(many, "n_ranks"), n, 0.0);
        EXPECT_NEAR(number(many, "n_steps"), number(one, "n_steps"), 0.0);
        for (const auto &key : keys)
          {
            const double a = number(one, key), b = number(many, key);
            EXPECT_NEAR(b, a, 1e-12 * std::abs(a)) << key << " on " << n << " ranks";
          }
      }
  }
} // namespace

TEST(Mpi, PlaneWaveIsIndependentOfTheRankCount)
{
  expect_same("plane_wave/fem.prm", "plane_wave",
              {"wave_speed", "peak_velocity_gauge_1", "peak_velocity_gauge_2", "kinetic_energy",
               "strain_energy", "external_work"});
}

TEST(Mpi, AxisymmetricCylinderIsIndependentOfTheRankCount)
{
  expect_same("lame/fem.prm", "lame",
              {"lame_inner_displacement", "kinetic_energy", "strain_energy", "external_work",
               "damping_loss"});
}
