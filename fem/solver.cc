#include <base/parallel.h>
#include <fem/solver.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace sphfem::fem
{
  Solver::Solver(const scene::Scene &scene, const Parameters &parameters,
                 const run::RecordSettings &records)
    : scene(scene)
    , parameters(parameters)
    , records(records)
    , blocks(body_blocks(scene, parameters))
    , engine(make_engine(scene, parameters, blocks))
    , stable(engine->stable_time_step())
    , root(dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    , mesh_series(records.directory, "mesh")
  {
    history.n_bodies = scene.bodies.size();
    history.wall.resize(history.n_bodies);
    for (const auto &g : records.gauge_points)
      {
        const unsigned int k = engine->add_probe(dealii::Point<2>(g[0], g[1]));
        history.gauge_x.push_back(engine->probe_position(k)[0]);
        history.gauge_y.push_back(engine->probe_position(k)[1]);
        ++history.n_gauges;
      }
    history.gauge.resize(history.n_gauges);
  }

  std::string Solver::scheme() const
  {
    return scheme_name(parameters);
  }

  std::string Solver::describe() const
  {
    std::ostringstream s;
    s << "FEM: " << engine->n_cells() << " cells, " << engine->n_dofs() << " DoFs, Q"
      << parameters.fem.degree << ", " << scene.geometry << ", " << engine->n_ranks()
      << " rank(s); dt = " << stable.dt << " (" << stable.reason << ")";
    return s.str();
  }

  void Solver::start()
  {}

  base::TimeStep Solver::stable_time_step()
  {
    return stable;
  }

  void Solver::advance(const run::Step &step)
  {
    engine->step(step.dt);
    // The step's records belong to t_n (the start of the step).
    history.time.push_back(step.start);
    for (unsigned int g = 0; g < history.n_gauges; ++g)
      {
        const auto u = engine->probe_displacement(g), v = engine->probe_velocity(g);
        history.gauge[g].insert(history.gauge[g].end(), {u[0], u[1], v[0], v[1]});
      }
    for (unsigned int b = 0; b < history.n_bodies; ++b)
      history.wall[b].push_back(engine->wall_force(b));
    const auto &e = engine->energy();
    max_energy    = std::max({max_energy, e.kinetic + e.strain, std::abs(e.external_work)});
    worst_balance = std::max(worst_balance, std::abs(e.balance()));
  }

  std::string Solver::check_state() const
  {
    return check_engine(*engine, scene, blocks);
  }

  void Solver::inject_nan()
  {
    fem::inject_nan(*engine);
  }

  double Solver::energy_error() const
  {
    return std::abs(engine->energy().balance()) / std::max(max_energy, 1e-300);
  }

  void Solver::write_snapshot(const double t, const bool for_picture)
  {
    engine->write_snapshot(records.directory, "fem");
    const std::string mesh = for_picture ? mesh_text(*engine) : "";
    if (for_picture && root)
      mesh_series.write(t, mesh);
  }

  void Solver::write_records() const
  {
    std::vector<std::string> names;
    for (const auto &b : scene.bodies)
      names.push_back(b.name);
    if (root)
      analysis::write_fem_history(records.directory, history, names);
  }

  std::vector<std::string> Solver::write_failed_state() const
  {
    const std::string failed = mesh_text(*engine);
    if (root)
      base::write_file_atomically(records.directory + "/unstable_state.vtu", failed);
    return {"unstable_state.vtu"};
  }

  std::string Solver::checkpoint_format() const
  {
    return "sphfem FEM checkpoint 2"; // 2: the DoFs in a canonical order
  }

  void Solver::register_state(base::StateRegistry &registry)
  {
    register_engine(registry, *engine, saved);
    registry.add("max_energy", max_energy);
    registry.add("worst_balance", worst_balance);
    mesh_series.register_state(registry, "mesh_times");
    registry.add("history/time", history.time);
    for (unsigned int g = 0; g < history.n_gauges; ++g)
      registry.add("history/gauge_" + std::to_string(g), history.gauge[g]);
    for (unsigned int b = 0; b < history.n_bodies; ++b)
      registry.add("history/wall_" + std::to_string(b), history.wall[b]);
  }

  void Solver::add_to_checksum(base::Checksum &hash) const
  {
    fem::add_to_checksum(hash, engine->state());
  }

  void Solver::add_figures(base::Summary &summary, const run::Timings &timings) const
  {
    const double       n_dofs  = static_cast<double>(engine->n_dofs());
    const unsigned int n_cores = engine->n_ranks() * base::n_threads();
    const auto &       e       = engine->energy();
    summary.set("n_cells", engine->n_cells());
    summary.set("n_dofs", n_dofs);
    summary.set("n_ranks", engine->n_ranks());
    summary.set("dof_steps_per_s", n_dofs * timings.n_steps / timings.loop_wall);
    summary.set("n_threads", n_cores);
    summary.set("dof_steps_per_s_per_core", n_dofs * timings.n_steps / timings.loop_wall / n_cores);
    summary.set("dt", stable.dt);
    summary.set("dt_reason", stable.reason);
    summary.set("kinetic_energy", e.kinetic);
    summary.set("strain_energy", e.strain);
    summary.set("external_work", e.external_work);
    summary.set("contact_loss", e.contact_loss);
    summary.set("damping_loss", e.damping_loss);
    summary.set("energy_error", worst_balance / std::max(max_energy, 1e-300));
  }

  analysis::Record Solver::record() const
  {
    analysis::Record record;
    record.fem = history;
    return record;
  }
} // namespace sphfem::fem
