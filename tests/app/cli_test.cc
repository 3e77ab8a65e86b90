// The command line end to end: bad input gives one line FILE:LINE: ENTRY: reason, exit status 2
// and no summary.json; a good scene writes every output file.
#include <tests/run_sphfem.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <sys/wait.h>

namespace fs = std::filesystem;

namespace
{
  using sphfem::testing_support::Result;
  Result run(const std::string &arguments, const std::string &environment = "")
  {
    return sphfem::testing_support::run_sphfem(arguments, environment);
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

  const std::string good_fem_scene = R"(set Dimension = 2
set Mode      = fem
subsection Time
  set End time = 2e-6
end
subsection Materials
  subsection steel
    set Equation of state = linear-elastic
    set Young modulus     = 200e9
    set Poisson ratio     = 0.3
  end
end
subsection Bodies
  subsection bar
    set Material     = steel
    set Density      = 7850
    set Lower corner = 0, 0
    set Upper corner = 0.01, 0.002
    set Spacing      = 0.001
    set Lower faces  = fixed, roller
    set Upper faces  = traction, roller
    set Traction     = -1e6 * (t < 1e-6); 0
  end
end
subsection Analysis
  set Gauge points = 0.005, 0.001
end
)";

  /// Writes the good scene with `from` replaced by `to` and runs it; returns the result.
  Result run_edited(const std::string &from, const std::string &to, const std::string &name,
                    const std::string &base = good_scene)
  {
    std::string text = base;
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
                          const std::string &entry, const std::string &reason_regex,
                          const std::string &base = good_scene)
  {
    const Result r = run_edited(from, to, name, base);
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
  expect_input_error("set Dimension = 1", "set Dimension = 1\nset Mode = hybrid", "mode", "Dimension",
                     "Mode = hybrid is two-dimensional.*");
  expect_input_error("set Gamma = 1.4", "set Gamma = 1.4\n    set Strength = elastic", "gas_strength",
                     "Materials/gas/Strength", "strength needs Equation of state = mie-gruneisen or linear-elastic");
  // The 3D shapes and turns (issue 22) outside 3D.
  expect_input_error("set Material     = gas\n    set Lower corner = 0.5",
                     "set Material     = gas\n    set Shape = cylinder\n    set Radius = 0.1\n    set Lower corner = 0.5",
                     "cylinder_1d", "Bodies/right/Shape", "a cylinder is a 3D shape .*");
  expect_input_error("set Material     = gas\n    set Lower corner = 0.5",
                     "set Material     = gas\n    set Obliquity = 30\n    set Lower corner = 0.5", "obliquity_1d",
                     "Bodies/right/Obliquity", "a body is turned in 3D only");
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

TEST(CommandLine, GoodFemSceneWritesEveryOutput)
{
  const fs::path dir = fs::path(testing::TempDir()) / "cli_fem_good";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "scene.prm") << good_fem_scene;
  const Result r = run((dir / "scene.prm").string() + " --quiet --output " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char *f : {"summary.json", "used_parameters.prm", "git_revision.txt", "gauges.csv",
                        "fem.pvd", "fem_00000.pvtu", "fem_00000.0.vtu", "fem_00001.pvtu"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  std::ifstream     in(dir / "out" / "summary.json");
  const std::string json((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char *key : {"wall_time_s", "n_steps", "n_dofs", "n_cells", "dof_steps_per_s",
                          "energy_error", "dt_reason"})
    EXPECT_NE(json.find(std::string("\"") + key + "\""), std::string::npos) << key;
  EXPECT_NE(json.find("\"n_dofs\": 66"), std::string::npos) << json; // 11 x 3 nodes, 2 components
}

TEST(CommandLine, BadFemInputIsOneLineWithExitStatus2)
{
  const std::string &base = good_fem_scene;
  expect_input_error("set Traction     = -1e6 * (t < 1e-6); 0", "set Traction     = -1e6 * ; 0",
                     "fem_traction_syntax", "Bodies/bar/Traction", "cannot parse .*", base);
  expect_input_error("set Traction     = -1e6 * (t < 1e-6); 0", "set Traction     = -1e6",
                     "fem_traction_components", "Bodies/bar/Traction",
                     "expected 2 expressions separated by ';', got 1", base);
  expect_input_error("set Poisson ratio     = 0.3", "set Poisson ratio     = 0.5", "fem_poisson",
                     "Materials/steel/Poisson ratio", "must be in \\[0, 0.5\\) .*", base);
  expect_input_error("set Lower faces  = fixed, roller", "set Lower faces  = fixd, roller",
                     "fem_face_typo", "Bodies/bar/Lower faces", "'fixd, roller' is not .*", base);
  // FEM/Solid = linear takes linear-elastic materials alone.
  const std::string linear = std::string(base).replace(base.find("set Mode      = fem"), 19,
                                                       "set Mode      = fem\nsubsection FEM\n  set Solid = linear\nend");
  expect_input_error("set Equation of state = linear-elastic\n",
                     "set Equation of state = ideal-gas\n", "fem_gas",
                     "Bodies/bar/Material", "FEM/Solid = linear needs a linear-elastic material .*", linear);
  expect_input_error("set Lower corner = 0, 0", "set Shape = mesh\n    set Mesh file = missing.msh",
                     "fem_mesh_missing", "Bodies/bar/Mesh file", "cannot open '.*missing.msh'", base);
  expect_input_error("set Mode      = fem", "set Mode      = fem\nset Geometry  = axisymmetric",
                     "fem_negative_radius", "Bodies/bar/Lower corner",
                     "axisymmetric bodies lie at r = x >= 0", base.substr(0, base.find("set Lower corner = 0, 0")) +
                       "set Lower corner = -0.01, 0" + base.substr(base.find("set Lower corner = 0, 0") + 23));
  expect_input_error("set Gauge points = 0.005, 0.001", "set Gauge points = 0.005, x",
                     "fem_gauge", "Analysis/Gauge points", "'.*x' is not a number", base);
  expect_input_error("set Gauge points = 0.005, 0.001",
                     "set Gauge points = 0.005, 0.001\n  set Reference = plane-wave", "fem_gauges",
                     "Analysis/Gauge points", "'plane-wave' needs 2 gauge point\\(s\\)", base);
  expect_input_error("set Dimension = 2", "set Dimension = 1", "fem_1d", "Dimension",
                     "Mode = fem is two-dimensional .*", base);
  expect_input_error("set Dimension = 1", "set Dimension = 1\nset Geometry = axisymmetric",
                     "sph_axisymmetric", "Geometry", "axisymmetric geometry needs Dimension = 2");
}

// The hybrid's interface entries, on the oscillating plate's hybrid scene.
TEST(CommandLine, BadHybridInputIsOneLineWithExitStatus2)
{
  std::ifstream     in(std::string(SPHFEM_SOURCE_DIR) + "/cases/oscillating_plate/hybrid.prm");
  const std::string base((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(base.empty());
  expect_input_error("set Force return          = layer", "set Force return          = face",
                     "own_stress_at_face", "Hybrid/Interface stress",
                     "sph needs 'Force return = layer' .*", base);
  expect_input_error("set Interface stress      = sph", "set Interface stress      = spf",
                     "interface_stress_typo", "Hybrid/Interface stress", "'spf' is not .*", base);
  expect_input_error("set Interface layer       = 1", "set Interface layer       = 0.5",
                     "thin_layer", "Hybrid/Interface layer", "must be 1 to 4 kernel supports .*", base);
}

// The solid and r-z entries, on the paper's penetration scene.
TEST(CommandLine, BadSolidInputIsOneLineWithExitStatus2)
{
  std::ifstream     in(std::string(SPHFEM_SOURCE_DIR) + "/cases/paper_penetration/sph.prm");
  const std::string base((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(base.empty());
  expect_input_error("set Lower boundary = axis, free", "set Lower boundary = wall, free", "rz_no_axis",
                     "Domain/Lower boundary", "axisymmetric SPH needs 'axis' on the lower x face", base);
  expect_input_error("set Geometry  = axisymmetric", "", "axis_in_plane", "Domain/Lower boundary",
                     "'axis' is the lower x face of an axisymmetric scene only", base);
  expect_input_error("set Failure                = none", "set Failure                = plastic-strain",
                     "failure_without_plasticity", "Materials/steel/Failure",
                     "failure needs a plastic strength model .*", base);
  expect_input_error("set Strength               = none", "set Strength               = johnson-cook",
                     "jc_melting", "Materials/steel/Melting temperature",
                     "must be above 'Room temperature'",
                     base.substr(0, base.find("set Melting temperature    = 1793")) +
                       "set Melting temperature    = 200" +
                       base.substr(base.find("set Melting temperature    = 1793") + 33));
  // Coupled damage: at most below 1 (D_C = 1 would leave a failing point no stress before it
  // fails), and only with the Johnson-Cook fracture law whose damage it couples.
  {
    std::ifstream     bv(std::string(SPHFEM_SOURCE_DIR) + "/cases/borvik_blunt/sph.prm");
    const std::string borvik((std::istreambuf_iterator<char>(bv)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(borvik.empty());
    const std::string line = "set Coupled damage         = 0.3";
    expect_input_error(line, "set Coupled damage         = 1", "coupled_damage_one",
                       "Materials/weldox/Coupled damage", "must be in \\[0, 1\\), got 1.*", borvik);
    expect_input_error("set Failure                = johnson-cook", "set Failure                = none",
                       "coupled_damage_without_fracture", "Materials/weldox/Coupled damage",
                       "needs Failure = johnson-cook", borvik);
  }
  expect_input_error("set End time = 3e-6", "set End time = 1e-6", "picture_after_end",
                     "Output/Picture times", "a picture time is after 'Time/End time'", base);
  expect_input_error("set Picture field     = density", "set Picture field     = densty",
                     "picture_field_typo", "Output/Picture field", "'densty' is not .*", base);
  expect_input_error("set Projectile = projectile", "set Projectile = projectil", "projectile_typo",
                     "Analysis/Projectile", "penetration needs the name of a box body, got 'projectil'",
                     base);
}

namespace
{
  /// The text of cases/wide_plate/adaptive.prm.
  std::string wide_text()
  {
    std::ifstream     in(std::string(SPHFEM_SOURCE_DIR) + "/cases/wide_plate/adaptive.prm");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
} // namespace

// Contact and erosion entries that cannot apply, on the paper's FEM scene (and one SPH scene).
TEST(CommandLine, BadContactAndErosionInputIsOneLineWithExitStatus2)
{
  std::ifstream     in(std::string(SPHFEM_SOURCE_DIR) + "/cases/paper_penetration/fem.prm");
  std::stringstream text;
  text << in.rdbuf();
  const std::string base = text.str();
  expect_input_error("set Contact stiffness     = 0.5", "set Contact stiffness     = 2", "contact_stiffness",
                     "FEM/Contact stiffness", "must be in \\(0, 1\\] \\(got 2.*\\)", base);
  expect_input_error("set Contact               = penalty    # node-to-segment, both bodies slave and master\n"
                     "  set Contact stiffness     = 0.5",
                     "set Contact               = none\n  set Contact stiffness     = 0.3",
                     "contact_none", "FEM/Contact stiffness",
                     "applies to FEM/Contact = penalty \\(it is none\\)", base);
  expect_input_error("set Contact               = penalty", "set Contact               = glue",
                     "contact_typo", "FEM/Contact", "'glue' is not .*", base);
  expect_input_error("set Erosion               = true", "set Erosion               = false",
                     "erosion_off", "FEM/Erosion time step",
                     "applies when FEM/Erosion = true \\(it is false\\)", base);
  expect_input_error("set Erosion time step     = 0.1", "set Erosion time step     = 1.5",
                     "erosion_dt", "FEM/Erosion time step", "must be < 1 \\(got 1.5.*\\)", base);
  expect_input_error("set Erosion plastic strain = 0", "set Erosion plastic strain = -1",
                     "erosion_strain", "FEM/Erosion plastic strain", ".*", base);
  expect_input_error("set Failure                = johnson-cook", "set Failure                = none",
                     "erosion_no_failure", "FEM/Erosion on failure",
                     "no material has a Failure law .*", base);
  expect_input_error("set Dimension = 1", "set Dimension = 1\nsubsection FEM\n  set Contact = penalty\nend",
                     "sph_contact", "FEM/Contact",
                     "contact and erosion are entries of Mode = fem \\(the large-deformation solid\\)");
  // Subcycling: 1-64 substeps, and only where the large-deformation solid runs.
  expect_input_error("set CFL number            = 0.8", "set CFL number            = 0.8\n  set Subcycles = 0",
                     "subcycles_zero", "FEM/Subcycles", ".*", base);
  expect_input_error("set Dimension = 1", "set Dimension = 1\nsubsection FEM\n  set Subcycles = 4\nend",
                     "sph_subcycles", "FEM/Subcycles", "applies to the large-deformation solid .*");
  // The conversion buffer: a distance >= 0, and only in Mode = adaptive.
  std::ifstream     adaptive_in(std::string(SPHFEM_SOURCE_DIR) + "/cases/paper_penetration/adaptive.prm");
  std::stringstream adaptive;
  adaptive << adaptive_in.rdbuf();
  expect_input_error("set Conversion buffer          = 1e-4", "set Conversion buffer          = -1e-5", "buffer_negative",
                     "Hybrid/Conversion buffer", ".*", adaptive.str());
  std::ifstream     hybrid_in(std::string(SPHFEM_SOURCE_DIR) + "/cases/paper_penetration/hybrid.prm");
  std::stringstream hybrid;
  hybrid << hybrid_in.rdbuf();
  expect_input_error("set SPH zone upper corner = 6e-4, 1", "set SPH zone upper corner = 6e-4, 1\n  set Conversion buffer = 1e-5",
                     "buffer_hybrid", "Hybrid/Conversion buffer", "is an entry of Mode = adaptive", hybrid.str());
  // A fixed zone that cuts the projectile in both directions (its pieces outside would overlap):
  // refused in Mode = adaptive as in Mode = hybrid.
  expect_input_error("set SPH zone upper corner      = 0, 0", "set SPH zone upper corner      = 1e-4, 3e-4",
                     "zone_two_cuts", "Hybrid/SPH zone lower corner",
                     "the zone must cross body 'projectile' from face to face in x or in y", wide_text());
  // A fixed zone beside a graded body's coarse elements: the wide plate's plate made fine at
  // r = 4 mm (Fine end = upper), the zone r < 0.3 mm at its coarse end. (Refused when the
  // solid is built, so the line names the file and the entry, not the line number.)
  std::string       coarse = wide_text();
  const std::string fine_end = "set Fine end       = lower, lower";
  ASSERT_NE(coarse.find(fine_end), std::string::npos);
  coarse.replace(coarse.find(fine_end), fine_end.size(), "set Fine end       = upper, lower");
  const Result r = run_edited("set SPH zone upper corner      = 0, 0", "set SPH zone upper corner      = 3e-4, 1",
                              "zone_coarse_side", coarse);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(std::regex_match(r.output, std::regex("^\\S+scene\\.prm: Bodies/plate/Grading: the fixed SPH "
                                                    "zone lies beyond the body's uniform region on its "
                                                    "coarse side .*\n$")))
    << r.output;
}

namespace
{
  std::string shipped(const std::string &name)
  {
    std::ifstream     in(std::string(SPHFEM_SOURCE_DIR) + "/cases/" + name);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
} // namespace

// Scenes that ran before and misbehaved (issue "Reliability"): each is refused now in one line
// FILE:LINE: ENTRY: reason before anything is allocated or written.
TEST(CommandLine, ScenesThatMisbehavedAreRefusedInOneLine)
{
  const std::string paper = shipped("paper_penetration/sph.prm");
  // The plate's Upper corner deleted: it took its default (1, 1), a 1 m box at 10 um spacing
  // (1e10 lattice points: the run allocated until the kernel killed it).
  expect_input_error("    set Upper corner   = 1e-3, 1e-4\n", "", "lattice_default_corner",
                     "Bodies/plate/Upper corner",
                     "body 'plate' spans 1e\\+10 lattice points at spacing 1e-05 m .*above the limit "
                     "of .* \\(the memory available\\): check its 'Lower corner', 'Upper corner' / "
                     "'Radius' and 'Spacing'", paper);
  // A body outside the domain on a free face (the guard took it for escaped only 10 domain
  // extents away).
  expect_input_error("set Upper corner   = 2e-4, 5e-4", "set Upper corner   = 2e-4, 3.5e-3",
                     "outside_free_face", "Bodies/projectile/Upper corner",
                     "the body does not fit inside the domain \\(a particle at 0.003[0-9]* m in "
                     "direction 1, the domain spans -0.003 to 0.003 m\\)", paper);
  // Bodies overlapping by 0.3 spacing: no lattice point of one lies in the other.
  expect_input_error("set Lower corner   = 0, 1e-4", "set Lower corner   = 0, 0.97e-4",
                     "thin_overlap", "Bodies/projectile/Lower corner",
                     "body 'projectile' overlaps body 'plate'", paper);
  // A gauge away from every body: FEM read the nearest node at any distance, the hybrid 0.
  for (const std::string mode : {"fem", "hybrid"})
    expect_input_error("subsection Analysis\n", "subsection Analysis\n  set Gauge points = 2e-3, 2e-3\n",
                       "far_gauge_" + mode, "Analysis/Gauge points",
                       "point 1 lies farther than a spacing from every body",
                       shipped("paper_penetration/" + mode + ".prm"));
  // A bad initial velocity expression in SPH (2D) is refused when read, as in FEM.
  expect_input_error("    set Velocity       = 0, -720      # (m/s)\n",
                     "    set Velocity       = 0, -720      # (m/s)\n    set Velocity function = 0; -720 * foo(x)\n",
                     "velocity_function_sph", "Bodies/projectile/Velocity function",
                     "cannot parse '0; -720 \\* foo\\(x\\)': .*", paper);
  // The 2D initial velocity field in 1D (it was silently ignored).
  expect_input_error("    set Density      = 1\n", "    set Density      = 1\n    set Velocity function = 0; 1\n",
                     "velocity_function_1d", "Bodies/left/Velocity function",
                     "is 2D \\(expressions of x and y\\); in 1D give the constant 'Velocity'");
  // Entries the hybrid ignored without a word.
  const std::string hybrid = shipped("paper_penetration/hybrid.prm");
  const std::string plate  = "    set Density        = 7900\n  end\n  subsection projectile";
  expect_input_error(plate, "    set Density        = 7900\n    set Grading = 1.1, 1\n  end\n  subsection projectile",
                     "hybrid_grading", "Bodies/plate/Grading",
                     "the hybrid's FE region is uniform at the particle spacing; Grading is for "
                     "Mode = fem or adaptive", hybrid);
  expect_input_error(plate, "    set Density        = 7900\n    set Fine end = upper, lower\n  end\n  subsection projectile",
                     "hybrid_fine_end", "Bodies/plate/Fine end", ".*Fine end is for Mode = fem or adaptive", hybrid);
  expect_input_error("    set Spacing        = 1e-5         # (m) 100 x 10 elements\n",
                     "    set Spacing        = 1e-5\n    set Fine length = -1e-3, 0\n",
                     "fem_fine_length", "Bodies/plate/Fine length", "lengths must be >= 0 \\(got -0.001000\\)",
                     shipped("paper_penetration/fem.prm"));
  expect_input_error(plate, "    set Density        = 7900\n    set Position noise = 0.1\n  end\n  subsection projectile",
                     "hybrid_noise", "Bodies/plate/Position noise",
                     "the hybrid's particles sit on the lattice of its FE nodes .*", hybrid);
}

// --max-particles: the limit the memory check uses, named in the message.
TEST(CommandLine, MaxParticlesRefusesALargerSceneBeforeAllocating)
{
  const fs::path dir = fs::path(testing::TempDir()) / "cli_max_particles";
  fs::remove_all(dir);
  const std::string scene = std::string(SPHFEM_SOURCE_DIR) + "/cases/paper_penetration/sph.prm";
  const Result r = run(scene + " --quiet --max-particles 2000 --output " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  // The plate's box: about (100 + 3) x (10 + 3) points, the projectile's (20 + 3) x (40 + 3).
  EXPECT_TRUE(std::regex_match(r.output, std::regex("^\\S+sph\\.prm:[0-9]+: Bodies/plate/Spacing: body "
                                                    "'plate' spans 1.[23][0-9]*e\\+03 lattice points .*the "
                                                    "bodies together 2.[0-9]*e\\+03.*above the limit of "
                                                    "2e\\+03 \\(--max-particles\\).*\n$")))
    << r.output;
  EXPECT_FALSE(fs::exists(dir)) << "nothing may be written";
  EXPECT_EQ(run(scene + " --max-particles 0").status, 2);
  EXPECT_EQ(run(scene + " --max-particles 12x").status, 2);
}

// An output folder that cannot be created: exit 2, one line, before anything else.
TEST(CommandLine, AnOutputFolderThatCannotBeCreatedIsOneLine)
{
  const fs::path dir = fs::path(testing::TempDir()) / "cli_not_a_folder";
  fs::remove_all(dir);
  std::ofstream(dir.string()) << "a file, not a folder\n";
  const Result r = run(std::string(SPHFEM_SOURCE_DIR) + "/cases/sod/sod_1d.prm --quiet --output " +
                       (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(std::regex_match(r.output, std::regex("^\\S+cli_not_a_folder/out: cannot create the output "
                                                    "folder or write in it \\(.+\\)\n$")))
    << r.output;
  fs::remove(dir);
}
