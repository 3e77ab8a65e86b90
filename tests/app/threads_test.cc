// Results do not depend on the number of threads (base/parallel.h): the same scene on one and on
// two threads ends in the same state, bit for bit (state_checksum), and with the same figures in
// summary.json but for the timings. SPH (r-z, Johnson-Cook strength and fracture, shock
// impedance, axis images; a 2D gas with walls), FEM (tractions; rigid walls and an initial
// velocity), the large-deformation FE solid with contact and erosion, the adaptive hybrid and
// the hybrid.
#include <gtest/gtest.h>

#include <tests/run_sphfem.h>

#include <limits>
#include <sstream>
#include <string>

namespace
{
  using namespace sphfem::testing_support;
  const std::string cases = std::string(SPHFEM_SOURCE_DIR) + "/cases/";

  /// summary.json without the lines that are timings or name the run (they differ by design).
  std::string figures(const std::filesystem::path &dir)
  {
    std::istringstream in(read_file(dir / "summary.json"));
    std::string        line, kept;
    for (; std::getline(in, line);)
      if (line.find("wall_time") == std::string::npos && line.find("per_s") == std::string::npos &&
          line.find("n_threads") == std::string::npos && line.find("wall_share") == std::string::npos &&
          line.find("seconds") == std::string::npos &&
          line.find("output_directory") == std::string::npos)
        kept += line + "\n";
    return kept;
  }

  /// The number after "key": in the run's summary.json (NaN if it has none).
  double summary_number(const std::filesystem::path &dir, const std::string &key)
  {
    const std::string text = read_file(dir / "summary.json");
    const auto        at   = text.find("\"" + key + "\": ");
    return at == std::string::npos ? std::numeric_limits<double>::quiet_NaN() :
                                     std::stod(text.substr(at + key.size() + 4));
  }

  /// Runs `arguments` on 1 and on 2 threads and expects the same state and figures.
  void expect_thread_independent(const std::string &name, const std::string &arguments)
  {
    const std::filesystem::path dir = std::filesystem::current_path() / ("threads_" + name);
    std::filesystem::remove_all(dir);
    for (const int n : {1, 2})
      {
        const auto r = run_sphfem(arguments + " --quiet --threads " + std::to_string(n) +
                                  " --output " + (dir / std::to_string(n)).string());
        ASSERT_EQ(r.status, 0) << r.output;
        EXPECT_NE(read_file(dir / std::to_string(n) / "summary.json").find(
                    "\"n_threads\": " + std::to_string(n)),
                  std::string::npos)
          << "the run did not use " << n << " thread(s)";
      }
    const std::string one = state_checksum(dir / "1"), two = state_checksum(dir / "2");
    EXPECT_NE(one, "none");
    EXPECT_EQ(one, two) << name << ": the state after the run depends on the thread count";
    EXPECT_EQ(figures(dir / "1"), figures(dir / "2"));
  }
} // namespace

TEST(Threads, SphSolidInRzIsTheSameOnOneAndTwoThreads)
{
  expect_thread_independent(
    "sph_rz", cases + "paper_penetration/sph.prm --set \"Time/End time=2.5e-7\" --set "
                      "\"Output/Picture times=\" --set \"Materials/steel/Strength=johnson-cook\" "
                      "--set \"Materials/steel/Failure=johnson-cook\"");
}

TEST(Threads, SphGasWithWallsIsTheSameOnOneAndTwoThreads)
{
  expect_thread_independent("sph_walls", cases + "blast/blast_2d.prm --set \"Time/End time=0.002\"");
}

TEST(Threads, FemIsTheSameOnOneAndTwoThreads)
{
  expect_thread_independent("fem_traction", cases + "plane_wave/fem.prm");
  expect_thread_independent("fem_walls", cases + "bar_wall/fem.prm");
}

// The large-deformation solid: the element loop and the contact search on threads, erosion and
// conversion in cell order after them (fem/solid.cc), by the time the plate has begun to fail.
TEST(Threads, FemSolidWithContactAndErosionIsTheSameOnOneAndTwoThreads)
{
  expect_thread_independent("fem_solid", cases + "paper_penetration/fem.prm --set \"Time/End time=1.2e-6\" "
                                                 "--set \"Output/Picture times=\"");
  EXPECT_GT(summary_number(std::filesystem::current_path() / "threads_fem_solid" / "1", "n_eroded_cells"), 100.0);
}

TEST(Threads, AdaptiveIsTheSameOnOneAndTwoThreads)
{
  expect_thread_independent("adaptive", cases + "paper_penetration/adaptive.prm --set \"Time/End time=1.2e-6\" "
                                                "--set \"Output/Picture times=\"");
  EXPECT_GT(summary_number(std::filesystem::current_path() / "threads_adaptive" / "1", "n_converted_elements"),
            100.0);
}

// Subcycling (cases/wide_plate/adaptive.prm, FEM/Subcycles = 8): the fast cells' substeps on
// threads too, by the time the plug has sheared.
TEST(Threads, SubcycledAdaptiveIsTheSameOnOneAndTwoThreads)
{
  expect_thread_independent("adaptive_subcycled", cases + "wide_plate/adaptive.prm --set \"Time/End time=1.5e-6\" "
                                                          "--set \"Output/Picture times=\"");
  EXPECT_GT(summary_number(std::filesystem::current_path() / "threads_adaptive_subcycled" / "1", "fe_extra_substeps"),
            100.0);
}

TEST(Threads, HybridIsTheSameOnOneAndTwoThreads)
{
  expect_thread_independent("hybrid", cases + "plane_wave/hybrid.prm --set \"Time/End time=4e-6\" "
                                              "--set \"Bodies/strip/Spacing=2e-4\"");
}
