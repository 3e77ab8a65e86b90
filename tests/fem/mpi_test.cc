// MPI: the FEM engine gives the same answer on 1, 2 and 3 ranks (p4est partitions the mesh
// differently each time): the linear engine the same state bit for bit, the large-deformation
// solid to 1e-10 relative.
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
  std::string run_on(const unsigned int n_ranks, const std::string &scene, const std::string &tag,
                     const std::string &extra = "")
  {
    const std::string dir = "/tmp/sphfem_mpi_test_" + tag + "_" + std::to_string(n_ranks);
    // CI runs as root; Open MPI refuses that unless told, and may have fewer slots than ranks.
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    const std::string command = std::string(MPIEXEC) + " --oversubscribe -np " +
                                std::to_string(n_ranks) + " " + SPHFEM_BINARY + " " +
                                SPHFEM_SOURCE_DIR + "/cases/" + scene + " --quiet --output " + dir +
                                " --set 'Output/Write snapshots=false' " + extra + " > " + dir +
                                ".log 2>&1";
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

  std::string checksum_of(const std::string &json)
  {
    std::smatch m;
    return std::regex_search(json, m, std::regex("\"state_checksum\": \"([0-9a-f]+)\"")) ? m[1].str() : "";
  }

  /// The figures `keys` on 2 and 3 ranks as on 1 to `tolerance` relative, and with
  /// `same_state` the same state checksum (the state bit for bit).
  void expect_same(const std::string &scene, const std::string &tag,
                   const std::vector<std::string> &keys, const double tolerance = 1e-12,
                   const std::string &extra = "", const bool same_state = false)
  {
    const std::string one = run_on(1, scene, tag, extra);
    ASSERT_FALSE(one.empty());
    EXPECT_NEAR(number(one, "n_ranks"), 1.0, 0.0);
    for (const unsigned int n : {2u, 3u})
      {
        const std::string many = run_on(n, scene, tag, extra);
        ASSERT_FALSE(many.empty());
        EXPECT_NEAR(number(many, "n_ranks"), n, 0.0);
        EXPECT_NEAR(number(many, "n_steps"), number(one, "n_steps"), 0.0);
        if (same_state)
          {
            EXPECT_FALSE(checksum_of(one).empty());
            EXPECT_EQ(checksum_of(many), checksum_of(one)) << "the state on " << n << " ranks";
          }
        for (const auto &key : keys)
          {
            const double a = number(one, key), b = number(many, key);
            EXPECT_NEAR(b, a, tolerance * std::abs(a)) << key << " on " << n << " ranks";
          }
      }
  }
} // namespace

// The linear engine: the same state bit for bit (K u in a partition-independent order, the
// accounts' sums folded: base/folded_sum.h), so the energies and the energy error too.
TEST(Mpi, PlaneWaveIsIndependentOfTheRankCount)
{
  expect_same("plane_wave/fem.prm", "plane_wave",
              {"wave_speed", "peak_velocity_gauge_1", "peak_velocity_gauge_2", "kinetic_energy",
               "strain_energy", "external_work", "energy_error"},
              1e-12, "", true);
}

TEST(Mpi, AxisymmetricCylinderIsIndependentOfTheRankCount)
{
  expect_same("lame/fem.prm", "lame",
              {"lame_inner_displacement", "kinetic_energy", "strain_energy", "external_work",
               "damping_loss", "energy_error"},
              1e-12, "", true);
}

// The large-deformation solid on the Taylor bars (the copper benchmark and the OFHC test with
// Johnson-Cook, Mie-Gruneisen and the unilateral wall, at twice the shipped element size):
// the same shape and energies on 1, 2 and 3 ranks to 1e-10 relative.
TEST(Mpi, TaylorBarSolidIsIndependentOfTheRankCount)
{
  const std::vector<std::string> keys{"final_length", "foot_radius", "kinetic_energy",
                                      "internal_energy", "hourglass_work", "wall_impulse_y"};
  expect_same("taylor_copper/fem.prm", "taylor_copper", keys, 1e-10,
              "--set 'Bodies/bar/Spacing=0.0004' --set 'Time/End time=40e-6'");
  expect_same("taylor_ofhc/fem.prm", "taylor_ofhc", keys, 1e-10,
              "--set 'Bodies/bar/Spacing=0.000508' --set 'Time/End time=60e-6'");
}

// The founding paper's case in FEM (cases/paper_penetration/fem.prm: contact between the
// separate meshes and erosion; to 1.2 us, when the plug is out): the same perforation figures,
// energies and erosion on 1, 2 and 3 ranks to 1e-10 relative (the contact is computed from the
// surfaces gathered on every rank, in the nodes' and segments' canonical order).
TEST(Mpi, PaperPenetrationFemIsIndependentOfTheRankCount)
{
  const std::vector<std::string> keys{"residual_velocity", "hole_radius", "projectile_head_radius",
                                      "kinetic_energy", "internal_energy", "contact_energy",
                                      "eroded_energy", "n_eroded_cells", "eroded_mass"};
  expect_same("paper_penetration/fem.prm", "paper_fem", keys, 1e-10,
              "--set 'Time/End time=1.2e-6' --set 'Output/Picture times='");
}

namespace
{
  /// The scene on 2 ranks with checkpoints; the run continued from the second checkpoint on
  /// n = 2, 1 and 3 ranks ends with the state checksum of the uninterrupted run on n ranks (the
  /// checkpoint's nodes are in vertex order; the runs on different rank counts differ in the
  /// last bits, from their set-up on).
  void expect_restart_on_any_rank_count(const std::string &scene, const std::string &tag,
                                        const std::string &settings)
  {
    const std::string base = "/tmp/sphfem_mpi_test_restart_" + tag;
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    auto command = [&](const unsigned int n_ranks, const std::string &dir, const std::string &extra) {
      return std::string(MPIEXEC) + " --oversubscribe -np " + std::to_string(n_ranks) + " " +
             SPHFEM_BINARY + " " + SPHFEM_SOURCE_DIR + "/cases/" + scene + " --quiet --output " +
             dir + " " + settings + " " + extra + " > " + dir + ".log 2>&1";
    };
    auto checksum = [](const std::string &dir) {
      std::ifstream     in(dir + "/summary.json");
      std::stringstream text;
      text << in.rdbuf();
      std::smatch       m;
      const std::string s = text.str();
      return std::regex_search(s, m, std::regex("\"state_checksum\": \"([0-9a-f]+)\"")) ?
               std::string(m[1]) :
               std::string("none");
    };
    std::filesystem::remove_all(base + "_whole");
    int status = std::system(command(2, base + "_whole", "").c_str());
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    EXPECT_NE(checksum(base + "_whole"), "none");
    for (const unsigned int n : {2u, 1u, 3u})
      {
        const std::string whole = n == 2 ? base + "_whole" : base + "_whole_on_" + std::to_string(n);
        if (n != 2)
          {
            std::filesystem::remove_all(whole);
            status = std::system(command(n, whole, "").c_str());
            ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << n << " ranks";
          }
        const std::string dir = base + "_continued_on_" + std::to_string(n);
        std::filesystem::remove_all(dir);
        status = std::system(command(n, dir, "--restart " + base + "_whole/checkpoint_00001.h5").c_str());
        ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << n << " ranks";
        EXPECT_EQ(checksum(dir), checksum(whole)) << "continued on " << n << " ranks";
      }
  }
} // namespace

// The linear engine's checkpoint holds the DoFs in a canonical order (by support point): the
// plane wave with a checkpoint every 4 us, written on 2 ranks and continued from t = 8 us on 2
// ranks (the same state checksum), on 1 and on 3: the figures of the uninterrupted run to 1e-12.
TEST(Mpi, RestartOnAnotherRankCountContinuesTheRun)
{
  const std::string checkpoint = "--set 'Output/Checkpoint interval=4e-6'";
  const std::string whole      = run_on(2, "plane_wave/fem.prm", "restart_whole", checkpoint);
  ASSERT_FALSE(whole.empty());
  const std::string from = "--restart /tmp/sphfem_mpi_test_restart_whole_2/checkpoint_00001.h5 ";
  std::smatch       m;
  ASSERT_TRUE(std::regex_search(whole, m, std::regex("\"state_checksum\": \"([0-9a-f]+)\"")));
  const std::string same = run_on(2, "plane_wave/fem.prm", "restart_continued", from + checkpoint);
  EXPECT_NE(same.find("\"state_checksum\": \"" + std::string(m[1]) + "\""), std::string::npos) << same;
  for (const unsigned int n : {1u, 3u})
    {
      const std::string other = run_on(n, "plane_wave/fem.prm", "restart_continued", from + checkpoint);
      ASSERT_FALSE(other.empty()) << n;
      EXPECT_NEAR(number(other, "n_ranks"), n, 0.0);
      for (const std::string key : {"wave_speed", "peak_velocity_gauge_1", "peak_velocity_gauge_2",
                                    "kinetic_energy", "strain_energy", "external_work"})
        EXPECT_NEAR(number(other, key), number(whole, key), 1e-12 * std::abs(number(whole, key)))
          << key << " continued on " << n << " ranks";
    }
}

TEST(Mpi, SolidRestartContinuesOnAnyRankCount)
{
  // The coarse copper Taylor bar (large-deformation solid) with a checkpoint every 10 us,
  // written on 2 ranks and continued from t = 20 us, to 40 us, on 2, 1 and 3 ranks.
  expect_restart_on_any_rank_count("taylor_copper/fem.prm", "taylor",
                                    "--set 'Output/Checkpoint interval=10e-6' --set 'Time/End time=40e-6' "
                                    "--set 'Bodies/bar/Spacing=0.0004' --set 'Output/Write snapshots=false'");
}


// Subcycling (FEM/Subcycles > 1) runs on one rank: on two, the run stops before it starts with
// one line naming the entry, and exit status 2.
TEST(Mpi, SubcyclingOnTwoRanksIsRefusedInOneLine)
{
  const std::string dir = "/tmp/sphfem_mpi_test_subcycles_2";
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const std::string command = std::string(MPIEXEC) + " --oversubscribe -np 2 " + SPHFEM_BINARY + " " +
                              SPHFEM_SOURCE_DIR + "/cases/taylor_copper/fem.prm --quiet --output " + dir +
                              " --set 'FEM/Subcycles=4' > " + dir + ".log 2>&1";
  std::filesystem::remove_all(dir);
  const int status = std::system(command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << command;
  std::ifstream     in(dir + ".log");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_TRUE(std::regex_search(text.str(), std::regex("taylor_copper/fem.prm: FEM/Subcycles: runs on one rank "
                                                       "\\(got 2 ranks; 1 for none\\)")))
    << text.str();
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
}
