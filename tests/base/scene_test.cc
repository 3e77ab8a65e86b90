// Scene files: line-accurate errors, overrides, mandatory entries.
#include <base/scene.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>

using namespace sphfem::base;

namespace
{
  std::string write_scene(const std::string &name, const std::string &text)
  {
    const std::string path = testing::TempDir() + name;
    std::ofstream(path) << text;
    return path;
  }

  struct Values
  {
    double      density = 1.0;
    std::string kind    = "a";
    double      needed  = 0.0;
  };

  void declare(ParameterRegistry &r, Values &v, const std::vector<std::string> &bodies,
               std::vector<Values> &body_values)
  {
    r.enter_subsection("Top");
    r.add("Density", v.density, "(kg/m^3)", dealii::Patterns::Double(0.0));
    r.add("Kind", v.kind, "a or b", dealii::Patterns::Selection("a|b"));
    r.leave_subsection();
    r.enter_subsection("Bodies");
    body_values.resize(bodies.size());
    for (unsigned int k = 0; k < bodies.size(); ++k)
      {
        r.enter_subsection(bodies[k]);
        r.add("Needed", body_values[k].needed, "mandatory", dealii::Patterns::Double(), true);
        r.leave_subsection();
      }
    r.leave_subsection();
  }

  std::string error_of(const std::string &text, const std::vector<std::string> &overrides = {})
  {
    const std::string path = write_scene("scene_test.prm", text);
    try
      {
        SceneFile                scene(path);
        dealii::ParameterHandler prm;
        ParameterRegistry        registry(prm);
        Values                   v;
        std::vector<Values>      bodies;
        declare(registry, v, scene.subsections_of("Bodies"), bodies);
        scene.apply(registry, overrides);
      }
    catch (const InputError &e)
      {
        const std::string m = e.what();
        return m.substr(m.find("scene_test.prm"));
      }
    return "";
  }
} // namespace

TEST(SceneFile, ReadsValuesCollectionsAndOverrides)
{
  const std::string path = write_scene("ok.prm", "subsection Top\n  set Density = 2.5 # comment\n"
                                                 "  set Kind = b\nend\nsubsection Bodies\n"
                                                 "  subsection plate\n    set Needed = 3\n  end\n"
                                                 "  subsection rod\n    set Needed = 4\n  end\nend\n");
  SceneFile                scene(path);
  dealii::ParameterHandler prm;
  ParameterRegistry        registry(prm);
  Values                   v;
  std::vector<Values>      bodies;
  EXPECT_EQ(scene.subsections_of("Bodies"), (std::vector<std::string>{"plate", "rod"}));
  declare(registry, v, scene.subsections_of("Bodies"), bodies);
  scene.apply(registry, {"Top/Density=7.5"});
  EXPECT_NEAR(v.density, 7.5, 1e-15);
  EXPECT_EQ(v.kind, "b");
  EXPECT_NEAR(bodies[0].needed, 3.0, 1e-15);
  EXPECT_NEAR(bodies[1].needed, 4.0, 1e-15);
  EXPECT_EQ(scene.location("Top/Kind"), path + ":3");
  EXPECT_EQ(scene.location("Top/Density"), "--set 1");
  EXPECT_EQ(scene.scene_name(), "ok");
}

TEST(SceneFile, ErrorsNameFileLineAndEntry)
{
  EXPECT_EQ(error_of("subsection Top\n  set Densty = 1\nend\n"),
            "scene_test.prm:2: Top/Densty: unknown entry");
  EXPECT_EQ(error_of("subsection Tpo\n  set Density = 1\nend\n"),
            "scene_test.prm:1: Tpo: unknown subsection");
  EXPECT_EQ(error_of("subsection Top\n\n  set Density = abc\nend\n"),
            "scene_test.prm:3: Top/Density: 'abc' is not A floating point number v such that 0 <= v <= MAX_DOUBLE");
  EXPECT_EQ(error_of("subsection Top\n  set Kind = c\nend\n").substr(0, 35),
            "scene_test.prm:2: Top/Kind: 'c' is ");
  EXPECT_EQ(error_of("subsection Top\n  set Density = 1\n"),
            "scene_test.prm:2: Top: subsection is not closed by 'end'");
  EXPECT_EQ(error_of("subsection Top\n  sett Density = 1\nend\n"),
            "scene_test.prm:2: sett: expected 'subsection', 'end' or 'set'");
  EXPECT_EQ(error_of("subsection Bodies\n  subsection plate\n  end\nend\n"),
            "scene_test.prm:2: Bodies/plate/Needed: mandatory entry is not set");
  EXPECT_EQ(error_of("subsection Top\n  set Density = 1\n  set Density = 2\nend\n"),
            "scene_test.prm:3: Top/Density: set twice (first on line 2)");
}

TEST(SceneFile, OverrideErrorsNameTheOverride)
{
  const std::string path = write_scene("o.prm", "subsection Top\nend\n");
  SceneFile                scene(path);
  dealii::ParameterHandler prm;
  ParameterRegistry        registry(prm);
  Values                   v;
  std::vector<Values>      bodies;
  declare(registry, v, {}, bodies);
  try
    {
      scene.apply(registry, {"Top/Kind=a", "Top/Density=-3"});
      FAIL() << "no error";
    }
  catch (const InputError &e)
    {
      EXPECT_EQ(std::string(e.what()).substr(0, 31), "--set 2: Top/Density: '-3' is n");
    }
}
