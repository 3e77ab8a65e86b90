#pragma once
// Test helper: runs a shipped scene (cases/SCENE) in-process, with `overrides` and without
// snapshots, into TempDir()/PREFIX TAG, and returns its summary.
#include <app/scene_parameters.h>
#include <app/run_scene.h>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace sphfem::testing_support
{
  inline base::Summary run_case_in(const std::string &prefix, const std::string &scene,
                                   std::vector<std::string> overrides, const std::string &tag)
  {
    overrides.push_back("Output/Write snapshots=false");
    const auto params =
      app::SceneParameters::read(std::string(SPHFEM_SOURCE_DIR) + "/cases/" + scene, overrides);
    app::RunOptions options;
    options.quiet            = true;
    options.output_directory = ::testing::TempDir() + prefix + tag;
    return app::run_scene(params, options);
  }
} // namespace sphfem::testing_support
