#include <app/fem_analysis.h>
#include <app/fem_simulation.h>
#include <app/run_management.h>
#include <app/sph_simulation.h>
#include <fem/elastodynamics.h>

#include <deal.II/base/mpi.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace sphfem::app
{
  namespace
  {
    fem::BodyMesh body_mesh(const SceneParameters &scene, const BodyParameters &b)
    {
      fem::BodyMesh mesh;
      if (b.shape == "mesh")
        {
          mesh.kind = fem::BodyMesh::Kind::gmsh;
          mesh.file = b.mesh_file[0] == '/' ? b.mesh_file : scene.scene_directory() + "/" + b.mesh_file;
          for (const auto &[tag, condition] : mesh_boundary_conditions(b))
            mesh.gmsh_faces[tag] = fem::face_type_from_string(condition);
          return mesh;
        }
      mesh.element_size = b.spacing;
      for (unsigned int d = 0; d < 2; ++d)
        {
          mesh.lower[d]         = b.lower_corner[d];
          mesh.upper[d]         = b.upper_corner[d];
          mesh.grading[d]       = b.grading[d];
          mesh.fine_at_upper[d] = b.fine_end[d] == "upper";
          mesh.lower_faces[d]   = fem::face_type_from_string(b.lower_faces[d]);
          mesh.upper_faces[d]   = fem::face_type_from_string(b.upper_faces[d]);
        }
      return mesh;
    }
  } // namespace

  base::Summary run_fem(const SceneParameters &scene, const std::string &dir, const bool quiet)
  {
    using clock           = std::chrono::steady_clock;
    const auto     start  = clock::now();
    const MPI_Comm comm   = MPI_COMM_WORLD;
    const bool     root   = dealii::Utilities::MPI::this_mpi_process(comm) == 0;
    const bool     talk   = root && !quiet;

    std::vector<fem::BodyMesh> meshes;
    std::vector<fem::Material> materials;
    for (const auto &b : scene.bodies)
      {
        meshes.push_back(body_mesh(scene, b));
        const auto &m = scene.materials[scene.material_index(b.material)];
        materials.push_back(
          {b.density, materials::LinearElastic::from_young_poisson(m.young_modulus, m.poisson_ratio)});
      }
    fem::SolverParameters parameters;
    parameters.geometry     = scene.geometry == "axisymmetric" ? fem::Geometry::axisymmetric :
                                                                 fem::Geometry::plane_strain;
    parameters.degree       = scene.fem.degree;
    parameters.cfl          = scene.fem.cfl;
    parameters.mass_damping = scene.fem.mass_damping;

    std::unique_ptr<fem::ExplicitElastodynamics> solver;
    try
      {
        solver = std::make_unique<fem::ExplicitElastodynamics>(comm, meshes, materials, parameters);
      }
    catch (const std::runtime_error &e)
      {
        throw base::InputError(scene.scene_file + ": Bodies: " + e.what());
      }

    // Initial velocity, tractions and gauges.
    std::vector<std::shared_ptr<dealii::FunctionParser<2>>> velocity(scene.bodies.size());
    for (unsigned int b = 0; b < scene.bodies.size(); ++b)
      {
        const auto &body = scene.bodies[b];
        if (!body.velocity_function.empty())
          velocity[b] = parse_vector_function(body.velocity_function, false);
        solver->set_traction(b, parse_vector_function(body.traction, true));
      }
    solver->set_initial_velocity([&](const dealii::Point<2> &x, const unsigned int b) {
      dealii::Tensor<1, 2> v;
      if (velocity[b])
        for (unsigned int d = 0; d < 2; ++d)
          v[d] = velocity[b]->value(x, d);
      else
        for (unsigned int d = 0; d < 2; ++d)
          v[d] = scene.bodies[b].velocity[d];
      return v;
    });
    FemHistory history;
    history.n_bodies = scene.bodies.size();
    history.wall.resize(history.n_bodies);
    for (const auto &g : scene.gauges())
      {
        const unsigned int k = solver->add_probe(dealii::Point<2>(g[0], g[1]));
        history.gauge_x.push_back(solver->probe_position(k)[0]);
        history.gauge_y.push_back(solver->probe_position(k)[1]);
        ++history.n_gauges;
      }
    history.gauge.resize(history.n_gauges);

    const fem::TimeStep stable = solver->stable_time_step();
    if (talk)
      std::cout << "  FEM: " << solver->n_cells() << " cells, " << solver->n_dofs() << " DoFs, Q"
                << scene.fem.degree << ", " << scene.geometry << ", " << solver->n_ranks()
                << " rank(s); dt = " << stable.dt << " (" << stable.reason << ")" << std::endl;

    const bool   write    = scene.output.write_snapshots;
    const double end_time = scene.time.end_time, interval = scene.output.snapshot_interval;
    if (write)
      solver->write_snapshot(dir, "fem");
    double       next_snapshot = interval, max_energy = 0.0, worst_balance = 0.0;
    const auto   loop_start    = clock::now();
    SignalGuard  signals;
    Progress     progress(talk ? scene.output.progress_interval : 0.0, 0.0, end_time);
    while (solver->time() < end_time * (1.0 - 1e-12))
      {
        const double dt = std::min(stable.dt, end_time - solver->time());
        const double t  = solver->time();
        solver->step(dt);
        const auto &e = solver->energy();
        // The step's diagnostics belong to time t (before the step).
        history.time.push_back(t);
        for (unsigned int g = 0; g < history.n_gauges; ++g)
          {
            const auto u = solver->probe_displacement(g), v = solver->probe_velocity(g);
            history.gauge[g].insert(history.gauge[g].end(), {u[0], u[1], v[0], v[1]});
          }
        for (unsigned int b = 0; b < history.n_bodies; ++b)
          history.wall[b].push_back(solver->wall_force(b));
        const double total = e.kinetic + e.strain;
        if (!std::isfinite(total))
          throw InstabilityError("unstable at step " + std::to_string(solver->n_steps()) +
                                 ", t = " + std::to_string(t) +
                                 ": the FEM energy is not finite (NaN or Inf)");
        max_energy    = std::max({max_energy, total, std::abs(e.external_work)});
        worst_balance = std::max(worst_balance, std::abs(e.balance()));
        if (solver->n_steps() >= scene.time.max_steps)
          throw InstabilityError("stopped at step " + std::to_string(solver->n_steps()) +
                                 ": 'Time/Max steps' reached (dt = " + std::to_string(dt) + ")");
        if (write && interval > 0.0 && solver->time() >= next_snapshot &&
            solver->time() < end_time * (1.0 - 1e-12))
          {
            solver->write_snapshot(dir, "fem");
            next_snapshot += interval;
          }
        // SIGINT / SIGTERM on any rank stops all of them after this step, with a final snapshot.
        int signal = signals.caught();
        if (solver->n_ranks() > 1)
          signal = dealii::Utilities::MPI::max(signal, MPI_COMM_WORLD);
        if (signal != 0)
          {
            progress.finish();
            solver->write_snapshot(dir, "fem");
            throw InterruptedError(std::string("stopped by ") +
                                     (signal == SIGINT ? "SIGINT" : "SIGTERM") + " at t = " +
                                     std::to_string(solver->time()) + ", step " +
                                     std::to_string(solver->n_steps()) + "; final snapshot in " +
                                     dir + "/fem.pvd (FEM runs cannot be restarted yet)",
                                   signal);
          }
        if (progress.due())
          progress.show(solver->time(), solver->n_steps(), {dt, stable.reason},
                        std::abs(e.balance()) / std::max(max_energy, 1e-300));
      }
    progress.finish();
    const double loop_wall = std::chrono::duration<double>(clock::now() - loop_start).count();
    if (write)
      solver->write_snapshot(dir, "fem");
    const double wall = std::chrono::duration<double>(clock::now() - start).count();

    if (root)
      {
        std::ostringstream csv;
        csv << std::setprecision(12) << "# t";
        for (unsigned int g = 0; g < history.n_gauges; ++g)
          csv << ", g" << g << "_ux, g" << g << "_uy, g" << g << "_vx, g" << g << "_vy";
        for (unsigned int b = 0; b < history.n_bodies; ++b)
          csv << ", wall_force_" << scene.bodies[b].name;
        csv << "\n# gauge nodes:";
        for (unsigned int g = 0; g < history.n_gauges; ++g)
          csv << " (" << history.gauge_x[g] << ", " << history.gauge_y[g] << ")";
        csv << "\n";
        for (std::size_t n = 0; n < history.time.size(); ++n)
          {
            csv << history.time[n];
            for (unsigned int g = 0; g < history.n_gauges; ++g)
              for (unsigned int k = 0; k < 4; ++k)
                csv << ", " << history.gauge[g][4 * n + k];
            for (unsigned int b = 0; b < history.n_bodies; ++b)
              csv << ", " << history.wall[b][n];
            csv << "\n";
          }
        base::write_file_atomically(dir + "/gauges.csv", csv.str());
      }

    const double n_dofs = static_cast<double>(solver->n_dofs());
    const auto & e      = solver->energy();
    base::Summary summary;
    summary.set("scene", scene.scene_name);
    summary.set("mode", scene.mode);
    summary.set("dimension", 2.0);
    summary.set("geometry", scene.geometry);
    summary.set("scheme", "Q" + std::to_string(scene.fem.degree) +
                            "/lumped-mass/central-difference");
    summary.set("git_revision", base::git_revision());
    summary.set("end_time", solver->time());
    summary.set("wall_time_s", wall);
    summary.set("step_loop_wall_time_s", loop_wall);
    summary.set("n_steps", solver->n_steps());
    summary.set("n_cells", solver->n_cells());
    summary.set("n_dofs", n_dofs);
    summary.set("n_ranks", solver->n_ranks());
    summary.set("dof_steps_per_s", n_dofs * solver->n_steps() / loop_wall);
    summary.set("dof_steps_per_s_per_core", n_dofs * solver->n_steps() / loop_wall / solver->n_ranks());
    summary.set("dt", stable.dt);
    summary.set("dt_reason", stable.reason);
    summary.set("kinetic_energy", e.kinetic);
    summary.set("strain_energy", e.strain);
    summary.set("external_work", e.external_work);
    summary.set("contact_loss", e.contact_loss);
    summary.set("damping_loss", e.damping_loss);
    summary.set("energy_error", worst_balance / std::max(max_energy, 1e-300));
    analyse_fem(scene, history, summary);
    return summary;
  }
} // namespace sphfem::app
