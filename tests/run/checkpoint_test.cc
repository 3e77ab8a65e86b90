// run/checkpoint.h: a checkpoint is written atomically and read back into the registered
// places; a file of another format, of another scene, without an entry, or with a state the
// run refuses gets one line naming the file (base::InputError).
#include <base/scene.h>
#include <run/checkpoint.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace
{
  const std::string format = "sphfem test checkpoint 1";
  const std::string scene  = "set Dimension = 2\nsubsection Time\n  set End time = 1\nend\n";

  std::string file_name(const std::string &name)
  {
    return (std::filesystem::path(testing::TempDir()) / ("checkpoint_" + name + ".h5")).string();
  }

  /// Writes a checkpoint with x = 0.5 and the series {1, 2, 3}.
  std::string write(const std::string &name)
  {
    double                      x = 0.5;
    std::vector<double>         series{1.0, 2.0, 3.0};
    sphfem::base::StateRegistry r;
    r.add("x", x);
    r.add("records/series", series);
    r.prepare_writing();
    const std::string file = file_name(name);
    sphfem::run::write_checkpoint(file, format, scene, r, 0);
    return file;
  }

  /// What read_checkpoint() throws, "" if nothing.
  std::string message(const std::string &file, const std::string &used, sphfem::base::StateRegistry &r,
                      const std::string &wanted_format = format)
  {
    try
      {
        sphfem::run::read_checkpoint(file, wanted_format, used, r);
      }
    catch (const sphfem::base::InputError &e)
      {
        return e.what();
      }
    return "";
  }
} // namespace

TEST(Checkpoint, IsReadBackIntoTheRegisteredPlaces)
{
  const std::string file = write("good");
  EXPECT_FALSE(std::filesystem::exists(file + ".tmp"));
  EXPECT_EQ(sphfem::run::checkpoint_format(file), format);
  double                      x = 0.0;
  std::vector<double>         series;
  sphfem::base::StateRegistry r;
  r.add("x", x);
  r.add("records/series", series);
  // The run's length and output may differ: a restart may run further.
  EXPECT_EQ(message(file, "set Dimension = 2\nsubsection Time\n  set End time = 5\nend\n", r), "");
  EXPECT_NEAR(x, 0.5, 0.0);
  EXPECT_EQ(series.size(), 3u);
}

TEST(Checkpoint, AFileThatDoesNotFitIsRefusedInOneLine)
{
  const std::string file = write("refused");
  double            x    = 0.0;
  std::vector<double> series;
  sphfem::base::StateRegistry r;
  r.add("x", x);
  r.add("records/series", series);

  EXPECT_EQ(message(file, scene, r, "sphfem other checkpoint 1"),
            file + ": not a 'sphfem other checkpoint 1' file (it is a '" + format + "')");
  const std::string text = file_name("text");
  std::ofstream(text) << "no checkpoint\n";
  EXPECT_EQ(message(text, scene, r), text + ": not a '" + format + "' file (or unreadable)");
  EXPECT_EQ(message(file, "set Dimension = 3\n", r),
            file + ": the checkpoint was written for another scene (first difference: 'set "
                   "Dimension = 3')");

  double extra = 0.0;
  r.add("solver/extra", extra);
  EXPECT_EQ(message(file, scene, r).rfind(file + ": unreadable checkpoint (", 0), 0u);

  sphfem::base::StateRegistry refusing;
  refusing.add("x", x);
  refusing.after_reading([]() { throw std::runtime_error("the checkpoint has 3 particles, the scene 4"); });
  EXPECT_EQ(message(file, scene, refusing), file + ": the checkpoint has 3 particles, the scene 4");
}
