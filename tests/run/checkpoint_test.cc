// run/checkpoint.h: a checkpoint is written atomically and read back into the registered
// places; a file of another format, of another scene, without an entry, or with a state the
// run refuses gets one line naming the file (base::InputError).
#include <base/scene.h>
#include <run/checkpoint.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <iterator>
#include <regex>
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

// A damaged file never feeds a run: a bit flipped in the data (which HDF5 reads without
// complaint), a truncated file and one without a checksum (another version) are refused in one
// line naming the file; nothing is handed over.
TEST(Checkpoint, ADamagedFileIsRefusedInOneLine)
{
  std::vector<double> field(4096);
  for (std::size_t k = 0; k < field.size(); ++k)
    field[k] = 1.0 + 1e-3 * static_cast<double>(k);
  const std::string file = file_name("damaged");
  {
    double                      x = 0.5;
    sphfem::base::StateRegistry r;
    r.add("x", x);
    r.add("particles/field", field);
    r.prepare_writing();
    sphfem::run::write_checkpoint(file, format, scene, r, 0);
  }
  auto read_back = [&](const std::string &name, double &x, std::vector<double> &values) {
    sphfem::base::StateRegistry r;
    r.add("x", x);
    r.add("particles/field", values);
    return message(name, scene, r);
  };
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  double x = 0.0;
  std::vector<double> values;
  ASSERT_EQ(read_back(file, x, values), "");
  EXPECT_NEAR(values[2000], field[2000], 0.0);

  // One bit of field[2000] flipped where the file holds it.
  const double target = field[2000];
  const auto   at     = bytes.find(std::string(reinterpret_cast<const char *>(&target), sizeof(double)));
  ASSERT_NE(at, std::string::npos);
  std::string flipped = bytes;
  flipped[at + 3] ^= 0x10;
  const std::string flipped_file = file_name("flipped");
  std::ofstream(flipped_file, std::ios::binary) << flipped;
  x = 0.0;
  values.clear();
  const std::string m = read_back(flipped_file, x, values);
  EXPECT_TRUE(std::regex_match(m, std::regex("^" + flipped_file + ": unreadable checkpoint \\(entry "
                                             "'particles/field': the data do not match their "
                                             "checksum \\([0-9a-f]{16}, written [0-9a-f]{16}\\): "
                                             "the file is damaged\\)$")))
    << m;
  EXPECT_NEAR(x, 0.0, 0.0) << "nothing may be handed over";
  EXPECT_TRUE(values.empty());

  // Cut short.
  const std::string truncated = file_name("truncated");
  std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  const std::string t = read_back(truncated, x, values);
  EXPECT_EQ(t.rfind(truncated + ": ", 0), 0u) << t;
  EXPECT_EQ(t.find('\n'), std::string::npos) << t;
  EXPECT_NEAR(x, 0.0, 0.0);

  // Written without a checksum (as an older version did).
  const std::string old_file = file_name("no_checksum");
  {
    sphfem::base::Hdf5File h5(old_file, sphfem::base::Hdf5File::Mode::create);
    sphfem::base::store(h5, "format", format);
    sphfem::base::store(h5, "used_parameters", scene);
    sphfem::base::store(h5, "x", 0.5);
    sphfem::base::store(h5, "particles/field", field);
  }
  EXPECT_EQ(read_back(old_file, x, values),
            old_file + ": unreadable checkpoint (it has no checksums (written by another version of sphfem?))");
}
