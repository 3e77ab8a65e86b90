#pragma once
/**
 * @file app/run_scene.h
 * The composition root: the solver a scene's mode and dimension ask for (sph::Solver,
 * fem::Solver, coupling::HybridSolver), run by the one run loop (run/loop.h).
 */
#include <app/scene_parameters.h>
#include <base/output.h>
#include <run/loop.h>

#include <memory>

namespace sphfem::app
{
  using RunOptions = run::Options;

  /// The solver of the scene's mode, writing into records.directory.
  std::unique_ptr<run::Solver> make_solver(const SceneParameters &scene,
                                           const run::RecordSettings &records);

  /// Runs the scene in its mode and dimension; returns the summary it also wrote to disk.
  base::Summary run_scene(const SceneParameters &scene, const RunOptions &options);
} // namespace sphfem::app
