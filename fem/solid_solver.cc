#include <base/parallel.h>
#include <fem/solid_solver.h>

#include <deal.II/base/function_parser.h>
#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace sphfem::fem
{
  std::vector<solid::Material> solid_materials(const scene::Scene &scene, const std::vector<Block> &blocks)
  {
    std::vector<solid::Material> out;
    for (const auto &block : blocks)
      {
        const auto &     body = scene.bodies[block.body];
        const auto &     m    = scene.material_of(body);
        solid::Material  s;
        s.density = body.density;
        if (m.equation_of_state == "ideal-gas")
          s.eos = materials::EquationOfState(materials::IdealGas{m.gamma});
        else if (m.equation_of_state == "linear-elastic")
          // p = K (1 - rho0 / rho): the Mie-Gruneisen form with s = Gamma0 = 0 (as the particles).
          s.eos = materials::EquationOfState(materials::MieGruneisen{
            body.density, std::sqrt(materials::elastic_constants(m).bulk_modulus() / body.density), 0.0, 0.0});
        else
          s.eos = materials::EquationOfState(materials::MieGruneisen{m.reference_density, m.bulk_sound_speed,
                                                                     m.hugoniot_slope, m.grueneisen});
        s.strength = materials::strength_model(m);
        out.push_back(s);
      }
    return out;
  }

  SolidParameters solid_parameters(const scene::Scene &scene, const Parameters &parameters)
  {
    SolidParameters p;
    p.geometry    = scene.axisymmetric() ? Geometry::axisymmetric : Geometry::plane_strain;
    p.integration = parameters.fem.integration == "full" ? SolidParameters::Integration::full :
                                                           SolidParameters::Integration::one_point;
    p.hourglass = parameters.fem.hourglass == "stiffness" ? SolidParameters::Hourglass::stiffness :
                  parameters.fem.hourglass == "none"      ? SolidParameters::Hourglass::none :
                                                            SolidParameters::Hourglass::viscous;
    p.hourglass_coefficient  = parameters.fem.hourglass_coefficient;
    p.cfl                    = parameters.fem.cfl;
    p.max_subcycles          = parameters.fem.subcycles;
    p.viscosity.linear       = parameters.fem.linear_viscosity;
    p.viscosity.quadratic    = parameters.fem.quadratic_viscosity;
    for (const auto &b : scene.bodies)
      p.body_names.push_back(b.name);
    p.contact.enabled          = parameters.fem.contact == "penalty";
    p.contact.stiffness_factor = parameters.fem.contact_stiffness;
    p.contact.friction         = parameters.fem.friction_coefficient;
    p.erosion.enabled          = parameters.fem.erosion;
    p.erosion.on_failure       = parameters.fem.erosion_on_failure;
    p.erosion.plastic_strain   = parameters.fem.erosion_plastic_strain;
    p.erosion.dt_ratio         = parameters.fem.erosion_time_step;
    p.erosion.damage           = parameters.fem.erosion_damage;
    p.erosion.pressure         = parameters.fem.erosion_pressure;
    return p;
  }

  SolidSolver::SolidSolver(const scene::Scene &scene, const Parameters &parameters,
                           const run::RecordSettings &records)
    : scene(scene)
    , parameters(parameters)
    , records(records)
    , blocks(body_blocks(scene, parameters))
    , root(dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    , snapshots(records.directory, "solid")
    , mesh_series(records.directory, "mesh")
  {
    const unsigned int n_ranks = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
    if (parameters.fem.subcycles > 1 && n_ranks > 1)
      throw base::InputError(scene.scene_file + ": FEM/Subcycles: runs on one rank (got " +
                             std::to_string(n_ranks) + " ranks; 1 for none)");
    std::vector<BodyMesh> meshes;
    for (const auto &b : blocks)
      meshes.push_back(b.mesh);
    try
      {
        solid = std::make_unique<ExplicitSolid>(MPI_COMM_WORLD, meshes, solid_materials(scene, blocks),
                                                solid_parameters(scene, parameters));
      }
    catch (const std::runtime_error &e)
      {
        throw base::InputError(scene.scene_file + ": Bodies: " + e.what());
      }
    solid->set_initial_velocity(initial_velocity(scene, blocks));
    history.n_bodies = scene.bodies.size();
    history.wall.resize(history.n_bodies);
    // Gauges: the nodes nearest to the gauge points; their displacement and velocity every step.
    for (const auto &g : records.gauge_points)
      {
        const unsigned int k = solid->add_probe(dealii::Point<2>(g[0], g[1]));
        history.gauge_x.push_back(solid->probe_position(k)[0]);
        history.gauge_y.push_back(solid->probe_position(k)[1]);
        ++history.n_gauges;
      }
    history.gauge.resize(history.n_gauges);
    min_dt = solid->stable_time_step().dt;
    min_dt_reason = {solid->stable_time_step().reason};
  }

  std::string SolidSolver::scheme() const
  {
    const auto p = solid_parameters(scene, parameters);
    const std::string extra = std::string(p.contact.enabled ? "/penalty-contact" : "") +
                              (p.erosion.enabled ? "/erosion" : "");
    if (p.integration == SolidParameters::Integration::full)
      return "Q1-2x2-Gauss/bulk-viscosity/velocity-Verlet" + extra;
    return "Q1-one-point/" + parameters.fem.hourglass + "-hourglass/bulk-viscosity/velocity-Verlet" + extra;
  }

  std::string SolidSolver::describe() const
  {
    std::ostringstream s;
    s << "FEM solid: " << solid->n_cells() << " cells, " << solid->n_nodes() << " nodes, "
      << solid->n_points() << " point(s) a cell, " << scene.geometry << ", " << solid->n_ranks()
      << " rank(s); first dt = " << solid->stable_time_step().dt << " ("
      << solid->stable_time_step().reason << ")";
    return s.str();
  }

  void SolidSolver::start()
  {}

  base::TimeStep SolidSolver::stable_time_step()
  {
    return solid->stable_time_step();
  }

  void SolidSolver::advance(const run::Step &step)
  {
    solid->step(step.dt);
    history.time.push_back(step.time);
    for (unsigned int b = 0; b < history.n_bodies; ++b)
      history.wall[b].push_back(solid->wall_force(b));
    for (unsigned int g = 0; g < history.n_gauges; ++g)
      {
        const auto p = solid->probe(g);
        history.gauge[g].insert(history.gauge[g].end(), p.begin(), p.end());
      }
    const auto &e = solid->energy();
    worst_balance = std::max(worst_balance, std::abs(e.balance()) / std::max(e.initial_total, 1e-300));
    // Axial momentum in r-z (the hoop stresses act radially), both components in plane strain.
    const auto &m = solid->momentum();
    for (unsigned int d = scene.axisymmetric() ? 1 : 0; d < 2; ++d)
      worst_momentum = std::max(worst_momentum, std::abs(m.momentum[d] + m.converted[d] - m.initial[d] - m.impulse[d]) /
                                                  std::max(m.scale, 1e-300));
    if (solid->stable_time_step().dt < min_dt)
      {
        min_dt        = solid->stable_time_step().dt;
        min_dt_reason = {solid->stable_time_step().reason};
      }
  }

  std::string SolidSolver::check_state() const
  {
    const auto problem = solid->check_state();
    if (!problem.quantity.empty())
      {
        std::ostringstream s;
        s << problem.what << " (body '" << scene.bodies[blocks[problem.body].body].name
          << "') at x = (" << problem.x[0] << ", " << problem.x[1] << ") " << problem.quantity;
        return s.str();
      }
    if (!std::isfinite(solid->energy().total()))
      return "the FE energy is not finite (NaN or Inf)";
    return "";
  }

  void SolidSolver::inject_nan()
  {
    solid->inject_nan();
  }

  double SolidSolver::energy_error() const
  {
    const auto &e = solid->energy();
    return std::abs(e.balance()) / std::max(e.initial_total, 1e-300);
  }

  void SolidSolver::write_snapshot(const double t, const bool)
  {
    const std::string text = mesh_text(solid->cell_pictures());
    if (root)
      mesh_series.write(t, text);
  }

  void SolidSolver::write_records() const
  {
    std::vector<std::string> names;
    for (const auto &b : scene.bodies)
      names.push_back(b.name);
    if (root)
      analysis::write_fem_history(records.directory, history, names);
  }

  std::vector<std::string> SolidSolver::write_failed_state() const
  {
    const std::string failed = mesh_text(solid->cell_pictures());
    if (root)
      base::write_file_atomically(records.directory + "/unstable_state.vtu", failed);
    return {"unstable_state.vtu"};
  }

  std::string SolidSolver::checkpoint_format() const
  {
    return "sphfem FEM solid checkpoint 4"; // 3: the nodes by vertex index (any rank count); 4: conversion's accounts
  }

  void append_cell_samples(const ExplicitSolid &solid, const std::vector<Block> &blocks,
                           analysis::ParticleSample &sample)
  {
    sample.size.resize(sample.r.size(), 0.0); // what it holds already: at the spacing
    for (const auto &c : solid.cell_samples())
      {
        if (c.mass == 0.0)
          continue;
        const unsigned int body = blocks[c.body].body;
        sample.r.push_back(c.centre[0]);
        sample.z.push_back(c.centre[1]);
        sample.v_r.push_back(c.velocity[0]);
        sample.v_z.push_back(c.velocity[1]);
        sample.mass.push_back(c.mass);
        sample.body.push_back(c.eroded ? analysis::ParticleSample::eroded_body(body) : body);
        sample.size.push_back(c.size);
      }
  }

  void register_solid_state(base::StateRegistry &registry, ExplicitSolid &solid, ExplicitSolid::State &saved)
  {
    registry.before_writing([&solid, &saved]() { saved = solid.state(); });
    registry.add("solid/n_ranks", saved.n_ranks);
    registry.add("solid/n_steps", saved.n_steps);
    registry.add("solid/position", saved.position);
    registry.add("solid/velocity", saved.velocity);
    registry.add("solid/force", saved.force);
    registry.add("solid/contact", saved.contact);
    registry.add("solid/contact_allowance", saved.allowance);
    registry.add("solid/points", saved.points);
    registry.add("solid/accounts", saved.accounts);
    registry.add("solid/reason", saved.reason);
    registry.add("solid/subcycle", saved.subcycle);
    registry.after_reading([&solid, &saved]() { solid.restore(saved); });
  }

  void SolidSolver::register_state(base::StateRegistry &registry)
  {
    register_solid_state(registry, *solid, saved);
    registry.add("worst_balance", worst_balance);
    registry.add("worst_momentum", worst_momentum);
    registry.add("min_dt", min_dt);
    registry.add("min_dt_reason", min_dt_reason);
    mesh_series.register_state(registry, "mesh_times");
    registry.add("history/time", history.time);
    for (unsigned int b = 0; b < history.n_bodies; ++b)
      registry.add("history/wall_" + std::to_string(b), history.wall[b]);
    for (unsigned int g = 0; g < history.n_gauges; ++g)
      registry.add("history/gauge_" + std::to_string(g), history.gauge[g]);
  }

  void SolidSolver::add_to_checksum(base::Checksum &hash) const
  {
    const auto s = solid->state();
    hash.add(s.position);
    hash.add(s.velocity);
    hash.add(s.points);
  }

  void SolidSolver::add_figures(base::Summary &summary, const run::Timings &timings) const
  {
    const double       n_cells = solid->n_cells();
    // The element loop and the contact search run on the threads of each rank.
    const unsigned int n_cores = solid->n_ranks() * base::n_threads();
    const auto &       e       = solid->energy();
    const auto &       m       = solid->momentum();
    summary.set("n_cells", n_cells);
    summary.set("fe_extra_substeps", double(solid->n_extra_substeps()));
    summary.set("fe_max_fast_cells", solid->max_fast_cells());
    summary.set("n_nodes", solid->n_nodes());
    summary.set("n_dofs", 2.0 * solid->n_nodes());
    summary.set("n_ranks", solid->n_ranks());
    summary.set("n_threads", n_cores);
    summary.set("element_steps_per_s", n_cells * timings.n_steps / timings.loop_wall);
    summary.set("element_steps_per_s_per_core", n_cells * timings.n_steps / timings.loop_wall / n_cores);
    summary.set("dof_steps_per_s_per_core",
                2.0 * solid->n_nodes() * timings.n_steps / timings.loop_wall / n_cores);
    summary.set("dt", solid->stable_time_step().dt);
    summary.set("dt_reason", solid->stable_time_step().reason);
    summary.set("min_dt", min_dt);
    summary.set("min_dt_reason", min_dt_reason[0]);
    summary.set("kinetic_energy", e.kinetic);
    summary.set("internal_energy", e.internal);
    summary.set("viscous_work", e.viscous);
    summary.set("hourglass_work", e.hourglass);
    summary.set("wall_loss", e.wall_loss);
    summary.set("initial_energy", e.initial_total);
    summary.set("energy_error", worst_balance);
    summary.set("final_energy_error", std::abs(e.balance()) / std::max(e.initial_total, 1e-300));
    summary.set("momentum_error", worst_momentum);
    summary.set("momentum_change_x", m.momentum[0] - m.initial[0]);
    summary.set("momentum_change_y", m.momentum[1] - m.initial[1]);
    summary.set("wall_impulse_x", m.impulse[0]);
    summary.set("wall_impulse_y", m.impulse[1]);
    summary.set("max_plastic_strain", solid->max_plastic_strain());
    summary.set("contact_energy", e.contact);
    summary.set("eroded_energy", e.eroded);
    summary.set("n_eroded_cells", solid->n_eroded());
    summary.set("eroded_mass", solid->eroded_mass());
    double total_mass = 0.0;
    for (const auto &c : solid->cell_samples())
      total_mass += c.mass;
    total_mass = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, total_mass, 0);
    summary.set("eroded_mass_fraction", solid->eroded_mass() / std::max(total_mass, 1e-300));
    summary.set("max_contact_penetration", solid->max_penetration());
    summary.set("contact_wall_share", solid->contact_seconds() / std::max(timings.loop_wall, 1e-300));
  }

  analysis::Record SolidSolver::record() const
  {
    analysis::Record record;
    record.fem = history;
    analysis::ParticleSample nodes;
    for (unsigned int b = 0; b < scene.bodies.size(); ++b)
      for (const auto &x : solid->node_positions(b))
        {
          nodes.r.push_back(x[0]);
          nodes.z.push_back(x[1]);
          nodes.body.push_back(blocks[b].body);
        }
    record.particles = nodes;
    // The cells as samples (the penetration analysis): an eroded cell of the target is no
    // longer part of it (it joins no cluster); the projectile keeps its eroded mass.
    analysis::ParticleSample cells;
    append_cell_samples(*solid, blocks, cells);
    record.cells = cells;
    return record;
  }
} // namespace sphfem::fem
