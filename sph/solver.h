#pragma once
/**
 * @file sph/solver.h
 * The pure-SPH solver (Mode = sph) of the run loop (run/solver.h): every body is particles
 * (sph/particle_system.h). Besides the state it records history.csv (every 'Output/History
 * every' steps: time, step, kinetic / internal / total energy, the energy error, each body's
 * mean velocity), in 2D the gauges (gauges.csv, gauge_velocity.csv: the particles' Shepard
 * average at each 'Analysis/Gauge points' every step), and the snapshot series particles.pvd.
 * Its summary figures: particles, pairs, the closest pair, the rates, and the errors of mass,
 * momentum (less the walls' impulse; the axial part only in r-z) and total energy. On MPI
 * (mpirun -np N) the particles are distributed (sph/distribution.h), the figures are global,
 * the first rank writes the files, and the summary adds the halo's and the migration's counts.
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

    /// The SPH scheme's variant ("second-order/van-leer/full-dissipation/...").
    std::string scheme() const override;
    /// The initial rates and totals, the first history row and gauge sample.
    void start() override;
    /// The CFL and density-change limits of the particles.
    base::TimeStep stable_time_step() override;
    /// One kick-drift-kick step; a history row every 'History every' steps and at the end,
    /// a gauge sample every step.
    void advance(const run::Step &step) override;
    /// The particle guard: a non-finite value, density <= 0, negative gas energy, escape.
    std::string check_state() const override;
    /// A NaN density in the middle particle.
    void inject_nan() override;
    /// |E - E_0| / |E_0| of the particles' total energy.
    double energy_error() const override;

    /// particles_NNNNN.vtu and particles.pvd.
    void write_snapshot(double t, bool for_picture) override;
    /// history.csv and (2D, with gauges) gauges.csv, gauge_velocity.csv.
    void write_records() const override;
    /// unstable_state.vtu: the particles.
    std::vector<std::string> write_failed_state() const override;

    /// "sphfem SPH checkpoint 2".
    std::string checkpoint_format() const override;
    /// The particles, the integrator, the initial totals, the records and the snapshot index.
    void register_state(base::StateRegistry &registry) override;
    /// The particles in id order.
    void add_to_checksum(base::Checksum &hash) const override;

    /// Particles, pairs, closest pair, rates, the conservation errors, the strength figures.
    void add_figures(base::Summary &summary, const run::Timings &timings) const override;
    /// The x profile, the r-z sample (2D) and the gauges.
    analysis::Record record() const override;

  private:
    /// Whether this rank writes the files (the first; on one rank always).
    bool is_root() const;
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
