#pragma once
/**
 * @file app/sph_simulation.h
 * A pure-SPH run of a scene: fills the bodies with particles, advances them with the Riemann-SPH
 * package and the kick-drift-kick integrator to the end time, writes snapshots and `summary.json`.
 */
#include <app/scene_parameters.h>
#include <base/output.h>

#include <stdexcept>
#include <string>

namespace sphfem::app
{
  /// The run went unstable (NaN, negative density or energy, escaped particle). Exit status 3.
  class InstabilityError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// The run was stopped by SIGINT or SIGTERM after writing a checkpoint. Exit status 128 + signal.
  class InterruptedError : public std::runtime_error
  {
  public:
    InterruptedError(const std::string &what, const int signal)
      : std::runtime_error(what)
      , signal(signal)
    {}
    int signal;
  };

  struct RunOptions
  {
    std::string  output_directory; ///< empty: output/<scene name>
    bool         quiet = false;    ///< no progress lines (tests)
    std::string  restart_file;     ///< continue from this checkpoint (SPH)
    unsigned int inject_nan_step = 0; ///< testing the guard: a NaN density after this step; 0: off
  };

  /// Runs the scene in its mode and dimension; returns the summary it also wrote to disk.
  base::Summary run_scene(const SceneParameters &scene, const RunOptions &options);
} // namespace sphfem::app
