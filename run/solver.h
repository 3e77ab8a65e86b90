#pragma once
/**
 * @file run/solver.h
 * The contract between the run loop (run/loop.h) and a solver: the SPH particles
 * (sph/solver.h), the finite elements (fem/solver.h) and the hybrid of the two
 * (coupling/hybrid_solver.h) implement it, and the one run loop serves them all. The loop owns
 * time, the step count and everything around the physics (restart, the cadence of snapshots,
 * pictures and checkpoints, signals, the progress line, the guard's diagnosis, the summary); a
 * solver owns its state, its records and its output files, and answers the loop's calls:
 *
 *   start()                    once, at t = 0 of a new run (a restart reads the checkpoint instead)
 *   stable_time_step()         every step: the largest stable step and the reason that sets it
 *   advance(step)              every step: from step.time - step.dt to step.time, with its records
 *   check_state()              every step: the instability guard ("" while the state is physical)
 *   energy_error()             when the progress line is shown
 *   write_snapshot()           at the snapshot and picture times
 *   register_state()           once: what a checkpoint holds (base/state_registry.h)
 *   write_records()            the time histories so far (at the end, on a signal, on a failure)
 *   write_failed_state()       when the guard fires
 *   add_figures(), record()    at the end: summary.json's figures and the analyses' input
 *
 * Under MPI every rank calls every function (some are collective); files are written by rank 0.
 */
#include <analysis/record.h>
#include <base/checksum.h>
#include <base/output.h>
#include <base/state_registry.h>
#include <base/time_step.h>

#include <string>
#include <vector>

namespace sphfem::run
{
  /// One step of the run: its number (1 for the first), the times it starts from and reaches,
  /// its length, and whether it is the run's last.
  struct Step
  {
    unsigned int number = 0;
    double       start  = 0.0; ///< t_n
    double       time   = 0.0; ///< t_{n+1} = t_n + dt
    double       dt     = 0.0;
    bool         last   = false;
  };

  /// What a solver records besides its state, and where its files go (from the scene's Output
  /// and Analysis entries; the composition root hands them over).
  struct RecordSettings
  {
    std::string                      directory;         ///< the output folder
    unsigned int                     history_every = 10; ///< steps between history rows
    std::vector<std::vector<double>> gauge_points;      ///< 'Analysis/Gauge points'
  };

  /// What the run loop measured, for the solver's rates in the summary.
  struct Timings
  {
    double       wall      = 0.0; ///< the whole run, set-up included (s)
    double       loop_wall = 0.0; ///< the step loop alone (s)
    unsigned int n_steps   = 0;
  };

  class Solver
  {
  public:
    virtual ~Solver() = default;

    /// The scheme, for the start line and the summary's "scheme".
    virtual std::string scheme() const = 0;
    /// A line on the discretisation for the start of the run (sizes, the time step); "" for none.
    virtual std::string describe() const;

    /// A new run at t = 0: initial rates and the first records (not called on a restart).
    virtual void start() = 0;
    /// The largest stable step at the present state, with the reason that sets it.
    virtual base::TimeStep stable_time_step() = 0;
    /// Advances the state by step.dt to step.time, recording what the solver records.
    virtual void advance(const Step &step) = 0;
    /// The instability guard: what is wrong with the state and where ("particle 17 (body
    /// 'plate') at x = (...) has a non-finite value"), or "" if nothing is.
    virtual std::string check_state() const = 0;
    /// For the guard's test (--inject-nan): puts a NaN into the state.
    virtual void inject_nan() = 0;
    /// The relative error of the energy balance so far (the progress line).
    virtual double energy_error() const = 0;

    /// A snapshot of the state at t (`for_picture`: the pictures will draw it).
    virtual void write_snapshot(double t, bool for_picture) = 0;
    /// The time histories recorded so far (history.csv, gauges.csv, ...).
    virtual void write_records() const = 0;
    /// The failed state, under names no result has; returns their file names.
    virtual std::vector<std::string> write_failed_state() const = 0;

    /// The `format` attribute of the solver's checkpoints ("sphfem SPH checkpoint 2").
    virtual std::string checkpoint_format() const = 0;
    /// Adds everything a checkpoint must hold to continue bit for bit (called once, before
    /// start() or before the checkpoint is read).
    virtual void register_state(base::StateRegistry &registry) = 0;
    /// The state into the summary's state_checksum (collective; rank 0's hash is the one).
    virtual void add_to_checksum(base::Checksum &hash) const = 0;

    /// The solver's figures for summary.json (sizes, rates, conservation).
    virtual void add_figures(base::Summary &summary, const Timings &timings) const = 0;
    /// What the case analyses read (analysis/analysis.h).
    virtual analysis::Record record() const = 0;
  };
} // namespace sphfem::run
