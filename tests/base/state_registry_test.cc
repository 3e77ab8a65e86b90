// base/state_registry.h: every kind of entry goes through an HDF5 file and comes back the same
// (numbers to the last bit, empty arrays, names in groups), the hooks run around the entries in
// their order, and a file that lacks an entry or holds another type is refused naming it.
#include <base/state_registry.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace
{
  using sphfem::base::Hdf5File;

  std::string file_name(const std::string &name)
  {
    return (std::filesystem::path(testing::TempDir()) / ("state_registry_" + name + ".h5")).string();
  }

  /// The state of a small "solver": one of each kind of entry.
  struct State
  {
    double                    x = 0.0;
    unsigned int              n = 0;
    std::string               text;
    std::vector<double>       series, empty;
    std::vector<unsigned int> ids;
    std::vector<std::string>  names;
    std::vector<double>       pair{0.0, 0.0}; ///< registered through a getter and a setter

    void register_in(sphfem::base::StateRegistry &r)
    {
      r.add("x", x);
      r.add("n", n);
      r.add("group/text", text);
      r.add("group/series", series);
      r.add("group/empty", empty);
      r.add("group/inner/ids", ids);
      r.add("names", names);
      r.add<std::vector<double>>(
        "pair", [this]() { return std::vector<double>{2.0 * pair[0], 2.0 * pair[1]}; },
        [this](const std::vector<double> &v) { pair = {0.5 * v[0], 0.5 * v[1]}; });
    }
  };
} // namespace

TEST(StateRegistry, EveryKindOfEntryComesBackTheSame)
{
  State written;
  written.x      = std::nextafter(1.0 / 3.0, 1.0); // the last bit matters
  written.n      = 4294967295u;
  written.text   = "used parameters\nwith two lines";
  written.series = {1e-300, -0.0, 3.5e300};
  written.ids    = {7, 0, 42};
  written.names  = {"particles_00000.vtu", "particles_00001.vtu"};
  written.pair   = {0.25, -8.0};
  sphfem::base::StateRegistry out;
  written.register_in(out);
  out.prepare_writing();
  {
    const Hdf5File h5(file_name("round_trip"), Hdf5File::Mode::create);
    out.write(h5);
  }

  State                       read;
  sphfem::base::StateRegistry in;
  read.register_in(in);
  const Hdf5File h5(file_name("round_trip"), Hdf5File::Mode::read);
  in.read(h5);
  in.finish_reading();
  EXPECT_EQ(std::memcmp(&read.x, &written.x, sizeof(double)), 0);
  EXPECT_EQ(read.n, written.n);
  EXPECT_EQ(read.text, written.text);
  ASSERT_EQ(read.series.size(), 3u);
  for (unsigned int k = 0; k < 3; ++k)
    EXPECT_EQ(std::memcmp(&read.series[k], &written.series[k], sizeof(double)), 0) << k;
  EXPECT_TRUE(std::signbit(read.series[1]));
  EXPECT_TRUE(read.empty.empty());
  EXPECT_EQ(read.ids, written.ids);
  EXPECT_EQ(read.names, written.names);
  EXPECT_NEAR(read.pair[0], 0.25, 0.0);
  EXPECT_NEAR(read.pair[1], -8.0, 0.0);
  // The names with slashes are groups of the file.
  EXPECT_TRUE(h5.has("group/inner/ids"));
  EXPECT_FALSE(h5.has("group/ids"));
  EXPECT_FALSE(h5.has("nothing/ids"));
}

TEST(StateRegistry, HooksRunAroundTheEntriesInTheirOrder)
{
  std::vector<std::string>    calls;
  double                      x = 1.0;
  sphfem::base::StateRegistry r;
  r.before_writing([&]() { calls.push_back("gather"); x = 2.0; });
  r.add("x", x);
  r.after_reading([&]() { calls.push_back(x == 2.0 ? "restore the gathered x" : "restore another x"); });
  r.after_reading([&]() { calls.push_back("check"); });
  r.prepare_writing();
  {
    const Hdf5File h5(file_name("hooks"), Hdf5File::Mode::create);
    r.write(h5);
  }
  x = 0.0;
  const Hdf5File h5(file_name("hooks"), Hdf5File::Mode::read);
  r.read(h5);
  r.finish_reading();
  EXPECT_EQ(calls, (std::vector<std::string>{"gather", "restore the gathered x", "check"}));
}

/// What reading `wanted` from `file` throws, "" if nothing.
std::string read_error(const std::string &file, const sphfem::base::StateRegistry &wanted)
{
  try
    {
      const Hdf5File h5(file, Hdf5File::Mode::read);
      wanted.read(h5);
    }
  catch (const std::runtime_error &e)
    {
      return e.what();
    }
  return "";
}

TEST(StateRegistry, AMissingOrMistypedEntryIsRefusedByName)
{
  double                      x = 1.0, y = 2.0;
  std::vector<double>         series{1.0, 2.0};
  sphfem::base::StateRegistry written;
  written.add("x", x);
  written.add("solver/series", series);
  {
    const Hdf5File h5(file_name("missing"), Hdf5File::Mode::create);
    written.write(h5);
  }
  sphfem::base::StateRegistry missing, missing_group, mistyped;
  missing.add("x", x);
  missing.add("y", y);
  EXPECT_EQ(read_error(file_name("missing"), missing), "entry 'y': missing");
  missing_group.add("other/y", y);
  EXPECT_EQ(read_error(file_name("missing"), missing_group), "entry 'other/y': missing");
  mistyped.add("solver/series", y); // an array where a number is wanted
  EXPECT_EQ(read_error(file_name("missing"), mistyped), "entry 'solver/series': not a number");
  EXPECT_NE(read_error(file_name("no_such_file"), missing).find("cannot open the HDF5 file"), std::string::npos);
}
