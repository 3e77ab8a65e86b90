#pragma once
/**
 * @file run/parameters.h
 * The run loop's entries: subsection Time (how long a run goes) and subsection Output (what it
 * writes and when: snapshots, pictures, checkpoints, the history, the progress line).
 */
#include <scene/scene.h>

#include <string>
#include <vector>

namespace sphfem::run
{
  struct TimeParameters
  {
    double       end_time  = 1.0;
    unsigned int max_steps = 10000000;
    double       minimum_step_ratio = 1e-4; ///< of the run's first stable step; 0: no limit

    void declare(base::ParameterRegistry &registry);
  };

  struct OutputParameters
  {
    double              snapshot_interval = 0.0;
    bool                write_snapshots   = true;
    double              progress_interval = 5.0;
    std::vector<double> picture_times;
    std::string         picture_field       = "density";
    double              checkpoint_interval = 0.0;
    unsigned int        history_every       = 10;

    void declare(base::ParameterRegistry &registry);
  };

  struct Parameters : scene::Entries
  {
    TimeParameters   time;
    OutputParameters output;

    void declare(base::ParameterRegistry &registry, const scene::Scene &scene) override;
    void check_settings(const scene::Scene &scene, const base::SceneFile &file) const override;
  };
} // namespace sphfem::run
