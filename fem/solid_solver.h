#pragma once
/**
 * @file fem/solid_solver.h
 * The FEM-only solver with the large-deformation solid (fem/solid.h) in the run loop
 * (run/solver.h): every body is meshed (fem/scene_engine.h's blocks) with its material's
 * equation of state, strength and failure (the laws the particles use), on all MPI ranks. It
 * records each body's rigid-wall force and the gauges' nodes (the nearest node to each gauge
 * point: displacement, velocity) every step (gauges.csv), writes the deformed cells as
 * snapshots (solid.pvd: density, pressure, von Mises stress, speed, plastic strain), and hands
 * the analyses the final node positions (a Taylor bar's length and foot). Its energy error is
 * |kinetic + internal + hourglass work + wall loss - initial| relative to the initial total;
 * the time step is the solid's, recomputed every step with the cell that sets it.
 */
#include <fem/scene_engine.h>
#include <fem/solid.h>
#include <run/solver.h>

#include <memory>
#include <string>
#include <vector>

namespace sphfem::fem
{
  /// The solid's materials and parameters from the scene (tests build solids with them too).
  std::vector<solid::Material> solid_materials(const scene::Scene &scene, const std::vector<Block> &blocks);
  SolidParameters              solid_parameters(const scene::Scene &scene, const Parameters &parameters);
  /// The solid's state in a checkpoint (group solid/): `saved` is filled before writing and
  /// restored into `solid` after reading.
  void register_solid_state(base::StateRegistry &registry, ExplicitSolid &solid, ExplicitSolid::State &saved);
  /// The solid's cells as samples of the penetration analysis (centroid, velocity, mass, the
  /// scene body of their block; an eroded cell under ParticleSample::eroded_body()), appended
  /// to `sample`; cells without mass (converted into particles, which the sample holds
  /// already) are left out.
  void append_cell_samples(const ExplicitSolid &solid, const std::vector<Block> &blocks,
                           analysis::ParticleSample &sample);

  class SolidSolver : public run::Solver
  {
  public:
    SolidSolver(const scene::Scene &scene, const Parameters &parameters,
                const run::RecordSettings &records);
    /// "Q1-one-point/viscous-hourglass/bulk-viscosity/velocity-Verlet" (or the full element).
    std::string scheme() const override;
    std::string describe() const override;
    void        start() override;
    base::TimeStep stable_time_step() override;
    void        advance(const run::Step &step) override;
    std::string check_state() const override;
    void        inject_nan() override;
    double      energy_error() const override;
    /// solid_NNNNN.vtu and solid.pvd (also what the pictures draw: mesh.pvd).
    void write_snapshot(double t, bool for_picture) override;
    void write_records() const override;
    std::vector<std::string> write_failed_state() const override;
    /// "sphfem FEM solid checkpoint 3".
    std::string checkpoint_format() const override;
    void        register_state(base::StateRegistry &registry) override;
    void        add_to_checksum(base::Checksum &hash) const override;
    /// Cells, nodes, ranks, element-steps per second (per core), the last step and its reason,
    /// the energies, their balance, the momentum balance against the walls' impulse.
    void add_figures(base::Summary &summary, const run::Timings &timings) const override;
    /// The wall forces' history and the nodes' final positions (as a particle sample).
    analysis::Record record() const override;

  private:
    const scene::Scene &          scene;
    const Parameters &            parameters;
    const run::RecordSettings     records;
    const std::vector<Block>      blocks;
    std::unique_ptr<ExplicitSolid> solid;
    const bool                    root;
    analysis::FemHistory          history;
    base::SnapshotSeries          snapshots, mesh_series;
    double                        worst_balance = 0.0, worst_momentum = 0.0, min_dt = 0.0;
    std::vector<std::string>      min_dt_reason{""};
    ExplicitSolid::State          saved;
  };
} // namespace sphfem::fem
