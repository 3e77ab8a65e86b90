#pragma once
/**
 * @file coupling/hybrid_solver.h
 * The hybrid solver (Mode = hybrid, DESIGN.md §7) of the run loop (run/solver.h): inside
 * 'Hybrid/SPH zone' the bodies are Riemann-SPH particles (sph/particle_system.h), outside it
 * finite elements (fem/scene_engine.h: the pieces of the bodies outside the zone, meshed at the
 * particle spacing), joined by the interface particle layer of coupling/interface_layer.h. One
 * global step, the smaller of the two solvers' stable steps; each step: the FE to t_{n+1} with
 * the SPH forces of t_n, the interface particles from the FE at t_{n+1}, the SPH to t_{n+1},
 * the new interface forces for the FE's next step.
 *
 * Records: the gauges (the FE solution at a point of the FE region, the particles' Shepard
 * average in the SPH zone; gauges.csv, gauge_velocity.csv), history.csv (SPH and FE energies,
 * the tractions' work, the energy error), the snapshots of both parts (particles.pvd, fem.pvd,
 * mesh.pvd and hybrid.pvd with both as the parts of one data set). The accounts: energy and
 * momentum of both parts at one time t_n, and whether a real particle passed the first row of
 * interface particles.
 */
#include <coupling/interface_layer.h>
#include <coupling/parameters.h>
#include <fem/scene_engine.h>
#include <run/solver.h>
#include <sph/particle_system.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace sphfem::coupling
{
  /// Every body split at the SPH zone: the pieces outside it as box meshes at the particle
  /// spacing, their faces on the zone's edge free (all of every body where the zone is empty).
  std::vector<fem::Block> blocks_outside_zone(const scene::Scene &scene, const HybridParameters &hybrid);

  class HybridSolver : public run::Solver
  {
  public:
    HybridSolver(const scene::Scene &scene, const sph::Parameters &sph_parameters,
                 const fem::Parameters &fem_parameters, const HybridParameters &parameters,
                 const run::RecordSettings &records);

    /// The SPH scheme's variant + the FE scheme.
    std::string scheme() const override;
    /// Particles, interface particles, cells, DoFs and the FE time step.
    std::string describe() const override;
    /// The particles' initial rates and the interface forces they put on the FE.
    void start() override;
    /// The smaller of the particles' and the FE's stable steps.
    base::TimeStep stable_time_step() override;
    /// FE step, gather, SPH step, scatter; the accounts at t_n, the particles in the FE
    /// region, the gauges.
    void advance(const run::Step &step) override;
    /// The particle guard, then the FE guard.
    std::string check_state() const override;
    /// A NaN density in the middle particle.
    void inject_nan() override;
    /// |E - E_0| of both parts at t_n, relative to the largest energy so far.
    double energy_error() const override;

    /// Both parts (particles.pvd, fem.pvd, mesh.pvd) and hybrid.pvd with them as one data set.
    void write_snapshot(double t, bool for_picture) override;
    /// gauges.csv, gauge_velocity.csv and history.csv.
    void write_records() const override;
    /// unstable_state.vtu (the particles) and unstable_mesh.vtu (the cells).
    std::vector<std::string> write_failed_state() const override;

    /// "sphfem hybrid checkpoint 3".
    std::string checkpoint_format() const override;
    /// The particles, the FE engine, the interface's heat and stress, the accounts, records
    /// and snapshot indices.
    void register_state(base::StateRegistry &registry) override;
    /// The particles in id order, then the FE state.
    void add_to_checksum(base::Checksum &hash) const override;

    /// Sizes, rates, the FE step, the errors of energy and momentum, the interface's energy,
    /// the particles that reached the FE region.
    void add_figures(base::Summary &summary, const run::Timings &timings) const override;
    /// The gauges and the particles' r-z sample.
    analysis::Record record() const override;

  private:
    /// A gauge: in the FE region the FE solution at the point, in the SPH zone the Shepard
    /// average of the particles within one kernel support.
    struct Gauge
    {
      dealii::Point<2>                                x;
      bool                                            in_fem = false;
      fem::ExplicitElastodynamics::PointInterpolation point;
    };
    /// The energy and momentum accounts of the step that ended at t_{n+1}, taken at t_n.
    void account(const run::Step &step, const sph::Totals<2> &sph_before,
                 const dealii::Tensor<1, 2> &wall_before, double heat_before);
    /// How many real particles passed the first row of interface particles into an FE block.
    void count_particles_in_fem_region();
    void sample_gauges(double t);

    const scene::Scene &                         scene;
    const fem::Parameters &                      fem_parameters;
    const HybridParameters &                     parameters;
    const run::RecordSettings                    records;
    const std::string                            sph_scheme;
    const std::vector<fem::Block>                blocks;
    std::unique_ptr<fem::ExplicitElastodynamics> engine;
    sph::ParticleSystem<2>                       particles;
    std::unique_ptr<InterfaceLayer>              interface;
    const base::TimeStep                         fe_step;
    const double                                 initial_sph_energy;
    const unsigned int                           n_particles; ///< over all ranks
    const bool                                   root;        ///< the rank that writes
    std::vector<Gauge>                           gauges;
    analysis::GaugeSeries                        gauge_series;

    // Snapshots of both parts, and hybrid.pvd with them as the parts of one data set.
    base::SnapshotSeries     particle_series, mesh_series;
    std::vector<double>      part_times;
    std::vector<std::string> particle_files, fem_files;

    // The accounts (a checkpoint holds them).
    double                initial_energy = 0.0, energy_scale = 0.0, worst_energy = 0.0;
    double                worst_momentum = 0.0, last_energy = 0.0, momentum_scale = 0.0;
    double                max_penetration = 0.0;
    dealii::Tensor<1, 2>  initial_momentum;
    unsigned int          max_in_fem = 0;
    /// history.csv: every 'Output/History every' steps, the energies at t_n.
    std::vector<double>   history_time, history_sph, history_kinetic, history_strain, history_work;
    std::array<double, 2> heat_state{{0.0, 0.0}};
    std::vector<double>   stress_state; ///< an own interface stress (else empty)
    fem::ExplicitElastodynamics::State fem_state;
  };
} // namespace sphfem::coupling
