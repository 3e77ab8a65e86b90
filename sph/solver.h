#pragma once
/**
 * @file sph/solver.h
 * The pure-SPH solver (Mode = sph) of the run loop (run/solver.h): every body is particles
 * (sph/particle_system.h). Besides the state it records history.csv (every 'Output/History
 * every' steps: time, step, kinetic / internal / total energy, the energy error, each body's
 * mean velocity), in 2D the gauges (gauges.csv, gauge_velocity.csv: the particles' Shepard
 * average at each 'Analysis/Gauge points' every step), and the snapshot series particles.pvd.
 * Its summary figures: particles, pairs, the closest pair, the rates, and the errors of mass,
 * momentum (less the walls' impulse; the axial part only in r-z) and total energy.
 */
#include <run/solver.h>
#include <sph/particle_system.h>

#include <string>
#include <vector>

namespace sphfem::sph
{
  template <int dim>
  class Solver : public run::Solver
  {
  public:
    Solver(const scene::Scene &scene, const Parameters &parameters,
           const run::RecordSettings &records);

    std::string    scheme() const override;
    void           start() override;
    base::TimeStep stable_time_step() override;
    void           advance(const run::Step &step) override;
    std::string    check_state() const override;
    void           inject_nan() override;
    double         energy_error() const override;

    void                     write_snapshot(double t, bool for_picture) override;
    void                     write_records() const override;
    std::vector<std::string> write_failed_state() const override;

    std::string checkpoint_format() const override;
    void        register_state(base::StateRegistry &registry) override;
    void        add_to_checksum(base::Checksum &hash) const override;

    void             add_figures(base::Summary &summary, const run::Timings &timings) const override;
    analysis::Record record() const override;

  private:
    /// A row of history.csv at time t after `step` steps.
    void add_history_row(double t, unsigned int step);
    void sample_gauges(double t);

    const scene::Scene &      scene;
    const Parameters &        parameters;
    const run::RecordSettings records;
    ParticleSystem<dim>       system;
    base::SnapshotSeries      snapshots;
    Totals<dim>               initial;
    unsigned int              n_history_columns;
    std::vector<double>       history; ///< the rows of history.csv, n_history_columns each
    analysis::GaugeSeries     gauges;  ///< 2D, with gauge points
  };
} // namespace sphfem::sph
