#include <base/parallel.h>
#include <app/fem_analysis.h>
#include <app/fem_checkpoint.h>
#include <app/fem_output.h>
#include <app/fem_simulation.h>
#include <app/run_management.h>
#include <app/sph_setup.h>
#include <app/sph_simulation.h>
#include <fem/elastodynamics.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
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

    /// The guard's test (--inject-nan STEP): a NaN in the displacement of the middle DoF.
    void inject_nan(fem::ExplicitElastodynamics &solver)
    {
      auto state = solver.state();
      state.displacement = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, state.displacement, 0);
      state.velocity     = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, state.velocity, 0);
      state.previous_velocity =
        dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, state.previous_velocity, 0);
      state.point_force = dealii::Utilities::MPI::broadcast(MPI_COMM_WORLD, state.point_force, 0);
      state.displacement[state.displacement.size() / 2] = std::nan("");
      solver.restore(state);
    }
  } // namespace

  base::Summary run_fem(const SceneParameters &scene, const std::string &dir, const RunOptions &options)
  {
    const bool quiet = options.quiet;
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
    std::vector<double> picture_times = scene.output.picture_times;
    std::sort(picture_times.begin(), picture_times.end());
    const bool pictures = !picture_times.empty();

    // The loop's own state, as a checkpoint keeps it.
    double       next_snapshot = interval, max_energy = 0.0, worst_balance = 0.0;
    double       next_checkpoint = scene.output.checkpoint_interval;
    unsigned int n_checkpoints = 0, n_pictures_done = 0;
    std::vector<double> mesh_times; // the mesh.pvd series (pictures)
    LoopState loop;
    loop.add("next_snapshot", next_snapshot);
    loop.add("max_energy", max_energy);
    loop.add("worst_balance", worst_balance);
    loop.add("next_checkpoint", next_checkpoint);
    loop.add("n_checkpoints", n_checkpoints);
    loop.add("n_pictures_done", n_pictures_done);
    loop.add("mesh_times", mesh_times);
    loop.add("history_time", history.time);
    for (unsigned int g = 0; g < history.n_gauges; ++g)
      loop.add("history_gauge_" + std::to_string(g), history.gauge[g]);
    for (unsigned int b = 0; b < history.n_bodies; ++b)
      loop.add("history_wall_" + std::to_string(b), history.wall[b]);
    fem::ExplicitElastodynamics::State state;
    SolverCheckpoint checkpoint{"sphfem FEM checkpoint 1", scene.used_parameters, &loop, &state};

    base::SnapshotSeries mesh_series(dir, "mesh");
    auto snapshot = [&](const bool with_mesh) {
      solver->write_snapshot(dir, "fem");
      const std::string mesh = with_mesh ? mesh_text(*solver) : "";
      if (with_mesh && root)
        mesh_series.write(solver->time(), mesh);
    };
    if (options.restart_file.empty())
      {
        if (write || pictures)
          snapshot(pictures);
        while (n_pictures_done < picture_times.size() && picture_times[n_pictures_done] <= 0.0)
          ++n_pictures_done;
      }
    else
      {
        continue_from(options.restart_file, scene.used_parameters, checkpoint, *solver);
        if (root)
          mesh_series.resume(mesh_times);
        if (talk)
          std::cout << "sphfem: continuing from " << options.restart_file << " at t = "
                    << solver->time() << ", step " << solver->n_steps() << std::endl;
      }
    // Collective: rank 0 writes.
    std::string last_checkpoint;
    auto write_checkpoint = [&](const std::string &name) {
      state      = solver->state();
      mesh_times = mesh_series.times();
      ++n_checkpoints;
      const std::string file = dir + "/" + name;
      if (root)
        write_solver_checkpoint(file, checkpoint, n_checkpoints - 1);
      MPI_Barrier(comm);
      return file;
    };

    const auto   loop_start    = clock::now();
    SignalGuard  signals;
    Progress     progress(talk ? scene.output.progress_interval : 0.0, solver->time(), end_time);
    while (solver->time() < end_time * (1.0 - 1e-12))
      {
        const double dt = std::min(stable.dt, end_time - solver->time());
        const double t  = solver->time();
        solver->step(dt);
        if (options.inject_nan_step == solver->n_steps())
          inject_nan(*solver);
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
        // The instability guard: a non-finite value or an inverted cell stops the run.
        const auto problem = solver->check_state();
        std::string diagnosis;
        if (!problem.quantity.empty())
          {
            std::ostringstream s;
            s << "unstable at step " << solver->n_steps() << ", t = " << solver->time() << ": "
              << problem.what << " (body '" << scene.bodies[problem.body].name << "') at x = ("
              << problem.x[0] << ", " << problem.x[1] << ") " << problem.quantity;
            diagnosis = s.str();
          }
        else if (!std::isfinite(total))
          diagnosis = "unstable at step " + std::to_string(solver->n_steps()) + ", t = " +
                      std::to_string(t) + ": the FEM energy is not finite (NaN or Inf)";
        else if (solver->n_steps() >= scene.time.max_steps)
          diagnosis = "stopped at step " + std::to_string(solver->n_steps()) +
                      ": 'Time/Max steps' reached (dt = " + std::to_string(dt) + ")";
        if (!diagnosis.empty())
          {
            // The failed state under a name no result has; the last good checkpoint stays.
            const std::string failed = mesh_text(*solver);
            if (root)
              base::write_file_atomically(dir + "/unstable_state.vtu", failed);
            throw InstabilityError(diagnosis + "; failed state in unstable_state.vtu" +
                                   (last_checkpoint.empty() ? "; no checkpoint was written" :
                                                              "; last good checkpoint " + last_checkpoint));
          }
        max_energy    = std::max({max_energy, total, std::abs(e.external_work)});
        worst_balance = std::max(worst_balance, std::abs(e.balance()));
        const bool before_end = solver->time() < end_time * (1.0 - 1e-12);
        bool       due = write && interval > 0.0 && solver->time() >= next_snapshot && before_end;
        if (write && interval > 0.0)
          while (solver->time() >= next_snapshot)
            next_snapshot += interval;
        bool picture = false;
        for (; n_pictures_done < picture_times.size() && solver->time() >= picture_times[n_pictures_done];
             ++n_pictures_done)
          picture = picture || before_end;
        if (due || picture)
          snapshot(picture);
        const double ci = scene.output.checkpoint_interval;
        if (ci > 0.0 && solver->time() >= next_checkpoint && before_end)
          {
            while (solver->time() >= next_checkpoint)
              next_checkpoint += ci;
            std::ostringstream name;
            name << "checkpoint_" << std::setw(5) << std::setfill('0') << n_checkpoints << ".h5";
            last_checkpoint = write_checkpoint(name.str());
          }
        // SIGINT / SIGTERM on any rank stops all of them after this step, with a checkpoint.
        int signal = signals.caught();
        if (solver->n_ranks() > 1)
          signal = dealii::Utilities::MPI::max(signal, MPI_COMM_WORLD);
        if (signal != 0)
          {
            progress.finish();
            const std::string file = write_checkpoint("checkpoint_interrupted.h5");
            throw InterruptedError(std::string("stopped by ") +
                                     (signal == SIGINT ? "SIGINT" : "SIGTERM") + " at t = " +
                                     std::to_string(solver->time()) + ", step " +
                                     std::to_string(solver->n_steps()) + "; checkpoint " + file +
                                     " (continue with --restart " + file + ")",
                                   signal);
          }
        if (progress.due())
          progress.show(solver->time(), solver->n_steps(), {dt, stable.reason},
                        std::abs(e.balance()) / std::max(max_energy, 1e-300));
      }
    progress.finish();
    const double loop_wall = std::chrono::duration<double>(clock::now() - loop_start).count();
    if (write || pictures)
      snapshot(pictures);
    write_checkpoint("checkpoint_final.h5");
    std::string checksum;
    if (root)
      {
        base::Checksum hash;
        add_to_checksum(hash, state);
        checksum = hash.hex();
      }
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
    summary.set("state_checksum", checksum);
    summary.set("restarted_from", options.restart_file);
    summary.set("wall_time_s", wall);
    summary.set("step_loop_wall_time_s", loop_wall);
    summary.set("n_steps", solver->n_steps());
    summary.set("n_cells", solver->n_cells());
    summary.set("n_dofs", n_dofs);
    summary.set("n_ranks", solver->n_ranks());
    summary.set("dof_steps_per_s", n_dofs * solver->n_steps() / loop_wall);
    summary.set("n_threads", base::n_threads() * solver->n_ranks());
    summary.set("dof_steps_per_s_per_core",
                n_dofs * solver->n_steps() / loop_wall / (solver->n_ranks() * base::n_threads()));
    summary.set("dt", stable.dt);
    summary.set("dt_reason", stable.reason);
    summary.set("kinetic_energy", e.kinetic);
    summary.set("strain_energy", e.strain);
    summary.set("external_work", e.external_work);
    summary.set("contact_loss", e.contact_loss);
    summary.set("damping_loss", e.damping_loss);
    summary.set("energy_error", worst_balance / std::max(max_energy, 1e-300));
    analyse_fem(scene, history, summary);
    if (pictures && root)
      summary.set("pictures", sph_setup::render_pictures(scene, dir, picture_times, options.quiet));
    return summary;
  }
} // namespace sphfem::app
