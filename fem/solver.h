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

    std::string    scheme() const override;
    std::string    describe() const override;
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
