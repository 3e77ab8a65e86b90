#pragma once
/**
 * @file run/loop.h
 * The one run loop of every mode: it owns time and the step count and everything around the
 * physics, and drives any run::Solver (run/solver.h):
 *
 *   - the output folder: used_parameters.prm, git_revision.txt and, at the end, summary.json
 *     (an earlier run's summary.json is removed first, so that a failed run never leaves one);
 *   - a new run (Solver::start()) or a restart from a checkpoint (--restart): the loop's own
 *     clock and cadence and the solver's registered state, bit for bit;
 *   - every step: the solver's stable step clipped to the end time, the step, the instability
 *     guard (the solver's check, 'Time/Minimum step ratio' of the first stable step and
 *     'Time/Max steps': the history so far and the failed state
 *     are written, then InstabilityError, exit 3), snapshots at 'Output/Snapshot interval' and
 *     at the picture times, checkpoints at 'Output/Checkpoint interval', SIGINT / SIGTERM (a
 *     checkpoint, then InterruptedError, exit 128 + signal), the progress line;
 *   - the end: records, the last snapshot, checkpoint_final.h5, the state checksum, the summary
 *     (the loop's figures, the solver's, the case analyses' of analysis/analysis.h) and the
 *     pictures (tools/render.py).
 */
#include <analysis/parameters.h>
#include <base/output.h>
#include <run/parameters.h>
#include <run/solver.h>
#include <scene/scene.h>

#include <chrono>
#include <stdexcept>
#include <string>

namespace sphfem::run
{
  /// The run went unstable (NaN, negative density or energy, escaped particle, inverted cell)
  /// or reached 'Time/Max steps'. Exit status 3.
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

  /// The command line's part of a run.
  struct Options
  {
    std::string  output_directory;    ///< empty: output/<scene name>
    bool         quiet = false;       ///< no start line, no progress lines (tests)
    std::string  restart_file;        ///< continue from this checkpoint
    unsigned int inject_nan_step = 0; ///< testing the guard: a NaN into the state after this step; 0: off
  };

  class Progress;
  class SignalGuard;


  class Loop
  {
  public:
    /// Starts the run's clock (the solver's set-up counts) and removes an earlier run's
    /// summary.json from the output folder.
    Loop(const scene::Scene &scene, const Parameters &parameters,
         const analysis::Parameters &analysis, const Options &options);

    /// The folder every output goes to.
    const std::string &output_directory() const
    {
      return directory_name;
    }

    /// Runs `solver` from t = 0 (or from the restart checkpoint) to the end time; returns the
    /// summary it also wrote to summary.json.
    /// A file that cannot be written throws base::OutputError naming it and the last good
    /// checkpoint (an output folder that cannot be created: base::InputError, before anything).
    base::Summary run(Solver &solver);

  private:
    base::Summary run_steps(Solver &solver);
    using Clock = std::chrono::steady_clock;

    void begin(Solver &solver);
    Step advance(Solver &solver);
    void guard(Solver &solver, const Step &step, Progress &progress) const;
    void write_output(Solver &solver, const Step &step);
    void stop_on_signal(Solver &solver, const SignalGuard &signals, Progress &progress);
    base::Summary finish(Solver &solver);
    /// Writes checkpoint `name` (collective) and returns its path.
    std::string checkpoint(Solver &solver, const std::string &name);
    std::string render_pictures() const;

    const scene::Scene &        scene;
    const Parameters &          parameters;
    const analysis::Parameters &analysis;
    const Options               options;
    const std::string           directory_name;
    const bool                  root, talk;
    const Clock::time_point     start_clock;
    Clock::time_point           loop_clock;
    std::vector<double>         picture_times; ///< sorted

    // The loop's own state (a checkpoint holds it).
    double       time = 0.0, next_snapshot = 0.0, next_checkpoint = 0.0;
    double       first_dt = 0.0; ///< the run's first stable step (Time/Minimum step ratio)
    unsigned int n_steps = 0, n_checkpoints = 0, n_pictures_done = 0;

    base::StateRegistry registry;
    base::TimeStep      last_step{0.0, "none"};
    base::TimeStep      stable_step{0.0, "none"}; ///< the last step's, before the end time cut it
    std::string         last_checkpoint;
  };
} // namespace sphfem::run
