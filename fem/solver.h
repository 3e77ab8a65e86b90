#pragma once
/**
 * @file fem/solver.h
 * The FEM-only solver (Mode = fem) of the run loop (run/solver.h): every body is meshed
 * (fem/scene_engine.h) and advanced by the explicit elastodynamics engine on all MPI ranks of
 * MPI_COMM_WORLD. It records every step the displacement and velocity of the gauges (the nodes
 * nearest to 'Analysis/Gauge points') and each body's rigid-wall force (gauges.csv), writes the
 * FE snapshots (fem.pvd, .pvtu) and for the pictures the deformed cells (mesh.pvd). Its energy
 * error is the largest |kinetic + strain + losses - external work - initial| over the run,
 * relative to the largest energy; the time step is fixed (a linear material on a fixed mesh).
 */
#include <fem/scene_engine.h>
#include <run/solver.h>

#include <memory>
#include <string>
#include <vector>

namespace sphfem::fem
{
  class Solver : public run::Solver
  {
  public:
    Solver(const scene::Scene &scene, const Parameters &parameters,
           const run::RecordSettings &records);

    /// "Q1/lumped-mass/central-difference" (or Q2).
    std::string scheme() const override;
    /// Cells, DoFs, degree, geometry, ranks and the time step.
    std::string describe() const override;
    /// Nothing to do: the engine starts from its initial velocity.
    void start() override;
    /// The engine's CFL step from the smallest cell (fixed: a linear material on a fixed mesh).
    base::TimeStep stable_time_step() override;
    /// One central-difference step; the gauges' u and v and the walls' forces at t_n, the
    /// energy account's largest terms.
    void advance(const run::Step &step) override;
    /// The FE guard: a non-finite value, an inverted cell, a non-finite energy.
    std::string check_state() const override;
    /// A NaN in the displacement of the middle DoF.
    void inject_nan() override;
    /// |energy balance| / the largest energy so far.
    double energy_error() const override;

    /// fem_NNNNN.pvtu and fem.pvd; for the pictures the deformed cells, mesh_NNNNN.vtu.
    void write_snapshot(double t, bool for_picture) override;
    /// gauges.csv (rank 0).
    void write_records() const override;
    /// unstable_state.vtu: the deformed cells.
    std::vector<std::string> write_failed_state() const override;

    /// "sphfem FEM checkpoint 2".
    std::string checkpoint_format() const override;
    /// The engine's state, the energy account's extremes, the gauges and the mesh series.
    void register_state(base::StateRegistry &registry) override;
    /// u and both half-step velocities in global DoF order.
    void add_to_checksum(base::Checksum &hash) const override;

    /// Cells, DoFs, ranks, DoF-steps per second, the time step, the energies and their error.
    void add_figures(base::Summary &summary, const run::Timings &timings) const override;
    /// The gauges' and walls' histories.
    analysis::Record record() const override;

  private:
    const scene::Scene &                    scene;
    const Parameters &                      parameters;
    const run::RecordSettings               records;
    const std::vector<Block>                blocks;
    std::unique_ptr<ExplicitElastodynamics> engine;
    const base::TimeStep                    stable;
    const bool                              root;
    analysis::FemHistory                    history;
    base::SnapshotSeries                    mesh_series; ///< the deformed cells, for the pictures
    double                                  max_energy = 0.0, worst_balance = 0.0;
    ExplicitElastodynamics::State           saved; ///< the engine's, for checkpoints
  };
} // namespace sphfem::fem
