#include <base/parallel.h>
#include <app/bodies.h>
#include <app/case_analysis.h>
#include <app/fem_simulation.h>
#include <app/hybrid_simulation.h>
#include <app/sph_checkpoint.h>
#include <app/run_management.h>
#include <app/sph_simulation.h>
#include <app/sph_setup.h>
#include <sph/riemann_hydro.h>
#include <sph/time_integrator.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>

namespace sphfem::app
{
  namespace
  {
    using namespace sph_setup;

    template <int dim>
    class History
    {
    public:
      History(const std::string &file, const SceneParameters &scene, const unsigned int from_step,
              const bool restarted)
        : file(file)
        , n_bodies(scene.bodies.size())
      {
        std::ostringstream h;
        h << "time,step,kinetic_energy,internal_energy,total_energy,energy_error";
        for (const auto &b : scene.bodies)
          for (unsigned int d = 0; d < dim; ++d)
            h << ",velocity_" << b.name << "_" << "xyz"[d];
        header = h.str();
        if (!restarted)
          return;
        std::ifstream in(file);
        std::string   line;
        std::getline(in, line); // the header
        while (std::getline(in, line))
          {
            const auto comma = line.find(',');
            if (comma != std::string::npos &&
                std::stoul(line.substr(comma + 1, line.find(',', comma + 1) - comma - 1)) <= from_step)
              rows.push_back(line);
          }
      }

      void add(const double t, const unsigned int step, const sph::ParticleData<dim> &p,
               const double initial_energy)
      {
        double                        kinetic = 0, internal = 0;
        std::vector<double>           mass(n_bodies, 0.0);
        std::vector<sph::Vector<dim>> momentum(n_bodies);
        for (unsigned int i = 0; i < p.n_real; ++i)
          {
            kinetic += 0.5 * p.mass[i] * p.velocity[i].norm_square();
            internal += p.mass[i] * p.internal_energy[i];
            mass[p.body[i]] += p.mass[i];
            momentum[p.body[i]] += p.mass[i] * p.velocity[i];
          }
        std::ostringstream row;
        row << std::setprecision(12) << t << "," << step << "," << kinetic << "," << internal << ","
            << kinetic + internal << ","
            << std::abs(kinetic + internal - initial_energy) / std::abs(initial_energy);
        for (unsigned int b = 0; b < n_bodies; ++b)
          for (unsigned int d = 0; d < dim; ++d)
            row << "," << (mass[b] > 0.0 ? momentum[b][d] / mass[b] : 0.0);
        if (!rows.empty() && rows.back().rfind(row.str().substr(0, row.str().find(',', row.str().find(',') + 1)), 0) == 0)
          return; // the same step twice (the last row of a run)
        rows.push_back(row.str());
      }

      void flush() const
      {
        std::string text = header + "\n";
        for (const auto &r : rows)
          text += r + "\n";
        base::write_file_atomically(file, text);
      }

    private:
      std::string              file, header;
      unsigned int             n_bodies;
      std::vector<std::string> rows;
    };

    /// Stops the run with a diagnosis if the state is not physical.
    template <int dim>
    base::Summary run_sph(const SceneParameters &scene, const std::string &out_dir,
                          const RunOptions &options)
    {
      const bool quiet = options.quiet;
      using clock      = std::chrono::steady_clock;
      const auto start = clock::now();

      // Particles from the bodies.
      const auto              eos = make_materials(scene);
      const bool              axisymmetric = dim == 2 && scene.geometry == "axisymmetric";
      sph::ParticleData<dim>  particles;
      for (unsigned int b = 0; b < scene.bodies.size(); ++b)
        {
          const auto &       body     = scene.bodies[b];
          const unsigned int material = scene.material_index(body.material);
          // Plane: mass per unit length/area; r-z: per radian, rho r spacing^2.
          const double mass = body.density * std::pow(body.spacing, dim);
          const double e    = eos[material].internal_energy(body.density, body.pressure);
          const double room = scene.materials[material].room_temperature;
          sph::Vector<dim>   v;
          for (unsigned int d = 0; d < dim; ++d)
            v[d] = body.velocity[d];
          // 2D: 'Velocity function' (x, y) overrides the constant velocity.
          std::unique_ptr<dealii::FunctionParser<2>> velocity_function;
          if (dim == 2 && !body.velocity_function.empty())
            velocity_function = parse_vector_function(body.velocity_function, false);
          std::mt19937                           noise(12345u + b);
          std::uniform_real_distribution<double> offset(-body.position_noise, body.position_noise);
          for (const auto &point : fill_body(scene, b))
            {
              sph::Vector<dim> x;
              for (unsigned int d = 0; d < dim; ++d)
                x[d] = point[d] + (body.position_noise > 0.0 ? offset(noise) * body.spacing : 0.0);
              if (velocity_function)
                for (unsigned int d = 0; d < dim; ++d)
                  v[d] = velocity_function->value(dealii::Point<2>(x[0], x[dim - 1]), d);
              particles.add(x, v, axisymmetric ? mass * x[0] : mass, body.density, e, material, b);
              particles.temperature.back() = room;
            }
        }

      const sph::Domain<dim>  domain = make_domain<dim>(scene);
      std::vector<materials::StrengthModel> strength;
      for (const auto &m : scene.materials)
        strength.push_back(strength_model(m));
      sph::SchemeParameters scheme = scene.scheme.to_scheme();
      scheme.axisymmetric          = axisymmetric;
      sph::RiemannHydro<dim>  hydro(scheme, eos, domain, strength);
      hydro.set_bond_groups(scene.bond_groups());
      sph::KickDriftKick<dim> integrator(hydro, domain);
      {
        std::vector<bool> fixed;
        for (const auto &b : scene.bodies)
          fixed.push_back(b.fixed);
        integrator.set_fixed_bodies(fixed);
      }

      std::vector<double> picture_times = scene.output.picture_times;
      std::sort(picture_times.begin(), picture_times.end());
      base::SnapshotSeries snapshots(out_dir, "particles");
      const bool           write    = scene.output.write_snapshots;
      const double         end_time = scene.time.end_time;
      const double         interval = scene.output.snapshot_interval;
      RunState<dim>        run;
      if (options.restart_file.empty())
        {
          integrator.initialize(particles);
          const Totals<dim> initial  = totals(particles);
          run.initial_mass           = initial.mass;
          run.initial_energy         = initial.energy;
          run.initial_momentum       = initial.momentum;
          run.initial_momentum_scale = initial.momentum_scale;
          run.next_snapshot          = interval;
          run.next_checkpoint        = scene.output.checkpoint_interval;
          if (write || !picture_times.empty())
            snapshots.write(0.0, snapshot_text(particles));
          while (run.n_pictures_done < picture_times.size() &&
                 picture_times[run.n_pictures_done] <= 0.0)
            ++run.n_pictures_done;
        }
      else
        {
          Checkpoint<dim> c;
          try
            {
              c = read_checkpoint<dim>(options.restart_file);
            }
          catch (const std::runtime_error &e)
            {
              throw base::InputError(e.what());
            }
          const std::string difference = scene_difference(c.used_parameters, scene.used_parameters);
          if (!difference.empty())
            throw base::InputError(options.restart_file + ": the checkpoint was written for another "
                                   "scene (first difference: '" + difference + "')");
          if (c.particles.n_real != particles.n_real)
            throw base::InputError(options.restart_file + ": the checkpoint has " +
                                   std::to_string(c.particles.n_real) + " particles, the scene " +
                                   std::to_string(particles.n_real));
          particles = std::move(c.particles);
          integrator.restore(c.integrator);
          run = c.run;
          snapshots.resume(run.snapshot_times);
          if (!quiet)
            std::cout << "sphfem: continuing from " << options.restart_file << " at t = " << run.time
                      << ", step " << run.n_steps << std::endl;
        }

      // Run management: checkpoints, the history file, signals, the progress line.
      auto checkpoint = [&](const std::string &name) {
        // The count includes this checkpoint: a run continued from it numbers the next one on.
        ++run.n_checkpoints;
        Checkpoint<dim> c{run, particles, integrator.state(), scene.used_parameters};
        c.run.snapshot_times = snapshots.times();
        const std::string file = out_dir + "/" + name;
        write_checkpoint(file, c);
        return file;
      };
      std::string last_checkpoint;
      History<dim> history(out_dir + "/history.csv", scene, run.n_steps, !options.restart_file.empty());
      if (options.restart_file.empty())
        history.add(run.time, run.n_steps, particles, run.initial_energy);
      SignalGuard  signals;
      Progress     progress(quiet ? 0.0 : scene.output.progress_interval, run.time, end_time);
      // Gauges (2D): the Shepard average of the particles at each point, every step.
      std::vector<double>              gauge_time;
      std::vector<std::vector<double>> gauge_samples;
      const auto                       gauge_points = scene.gauges();
      auto sample_gauges = [&]() {
        if constexpr (dim == 2)
          {
            if (gauge_points.empty())
              return;
            gauge_samples.resize(gauge_points.size());
            gauge_time.push_back(run.time);
            for (unsigned int g = 0; g < gauge_points.size(); ++g)
              {
                const auto a = shepard_sample(particles, sph::Vector<2>({gauge_points[g][0], gauge_points[g][1]}));
                gauge_samples[g].insert(gauge_samples[g].end(), a.begin(), a.end());
              }
          }
      };
      sample_gauges();
      std::string  last_reason;

      while (run.time < end_time * (1.0 - 1e-12))
        {
          sph::TimeStep step = integrator.stable_time_step(particles);
          if (run.time + step.dt >= end_time)
            step = {end_time - run.time, "end time"};
          integrator.step(particles, step.dt);
          run.time += step.dt;
          ++run.n_steps;
          last_reason = step.reason;
          if (options.inject_nan_step == run.n_steps)
            particles.density[particles.n_real / 2] = std::nan("");
          try
            {
              check_state(particles, scene, domain, run.time, run.n_steps);
              if (run.n_steps >= scene.time.max_steps)
                throw InstabilityError("stopped at step " + std::to_string(run.n_steps) + ", t = " +
                                       std::to_string(run.time) + ": 'Time/Max steps' reached (dt = " +
                                       std::to_string(step.dt) + ", set by " + step.reason + ")");
            }
          catch (const InstabilityError &e)
            {
              // For the diagnosis: the history so far and the failed state itself (under a name
              // no result has).
              history.flush();
              base::write_file_atomically(out_dir + "/unstable_state.vtu", snapshot_text(particles));
              throw InstabilityError(std::string(e.what()) + "; failed state in unstable_state.vtu" +
                                     (last_checkpoint.empty() ? "; no checkpoint was written" :
                                                                "; last good checkpoint " +
                                                                  last_checkpoint));
            }
          const bool before_end = run.time < end_time * (1.0 - 1e-12);
          bool       snapshot   = write && interval > 0.0 && run.time >= run.next_snapshot && before_end;
          if (write && interval > 0.0)
            while (run.time >= run.next_snapshot)
              run.next_snapshot += interval;
          // A picture time gets a snapshot of its own (the first step at or after it).
          for (; run.n_pictures_done < picture_times.size() &&
                 run.time >= picture_times[run.n_pictures_done];
               ++run.n_pictures_done)
            snapshot = snapshot || before_end;
          if (snapshot)
            snapshots.write(run.time, snapshot_text(particles));
          if (run.n_steps % scene.output.history_every == 0)
            history.add(run.time, run.n_steps, particles, run.initial_energy);
          sample_gauges();
          const double ci = scene.output.checkpoint_interval;
          if (ci > 0.0 && run.time >= run.next_checkpoint && before_end)
            {
              while (run.time >= run.next_checkpoint)
                run.next_checkpoint += ci;
              std::ostringstream name;
              name << "checkpoint_" << std::setw(5) << std::setfill('0') << run.n_checkpoints << ".h5";
              last_checkpoint = checkpoint(name.str());
            }
          if (signals.caught())
            {
              history.flush();
              const std::string file = checkpoint("checkpoint_interrupted.h5");
              throw InterruptedError("stopped by " + std::string(signals.name()) + " at t = " +
                                       std::to_string(run.time) + ", step " +
                                       std::to_string(run.n_steps) + "; checkpoint " + file +
                                       " (continue with --restart " + file + ")",
                                     signals.caught());
            }
          if (progress.due())
            progress.show(run.time, run.n_steps, step,
                          std::abs(totals(particles).energy - run.initial_energy) /
                            std::abs(run.initial_energy));
        }
      progress.finish();
      if (!gauge_time.empty())
        write_gauges(out_dir, gauge_time, gauge_samples);
      history.add(run.time, run.n_steps, particles, run.initial_energy);
      history.flush();
      if (write || !picture_times.empty())
        snapshots.write(run.time, snapshot_text(particles));
      checkpoint("checkpoint_final.h5");
      const double       t       = run.time;
      const unsigned int n_steps = run.n_steps;
      Totals<dim>        initial;
      initial.mass           = run.initial_mass;
      initial.energy         = run.initial_energy;
      initial.momentum       = run.initial_momentum;
      initial.momentum_scale = run.initial_momentum_scale;

      const double      wall  = std::chrono::duration<double>(clock::now() - start).count();
      const Totals<dim> final = totals(particles);

      base::Summary summary;
      summary.set("scene", scene.scene_name);
      summary.set("mode", scene.mode);
      summary.set("dimension", static_cast<double>(dim));
      summary.set("scheme", scene.scheme.describe());
      summary.set("git_revision", base::git_revision());
      summary.set("end_time", t);
      summary.set("state_checksum", state_checksum(particles));
      summary.set("restarted_from", options.restart_file);
      summary.set("wall_time_s", wall);
      summary.set("n_steps", n_steps);
      summary.set("n_particles", particles.n_real);
      summary.set("n_pairs", static_cast<double>(hydro.n_pairs()));
      {
        double spacing = 1e300;
        for (const auto &b : scene.bodies)
          spacing = std::min(spacing, b.spacing);
        const double d_min = hydro.min_pair_distance(particles.n_real);
        summary.set("min_pair_distance", std::isfinite(d_min) ? d_min : 0.0);
        summary.set("min_pair_distance_per_spacing", std::isfinite(d_min) ? d_min / spacing : 0.0);
      }
      summary.set("n_threads", base::n_threads());
      summary.set("particle_steps_per_s", double(particles.n_real) * n_steps / wall);
      summary.set("particle_steps_per_s_per_core",
                  double(particles.n_real) * n_steps / wall / base::n_threads());
      summary.set("last_dt_reason", last_reason);
      summary.set("mass_error", std::abs(final.mass - initial.mass) / initial.mass);
      // In r-z only the axial momentum is conserved; the axis images' axial impulse counts as
      // error (it is the flux the discretisation lets through r = 0).
      sph::Vector<dim> momentum_change = final.momentum - initial.momentum - integrator.wall_impulse();
      if (axisymmetric)
        momentum_change[0] = 0.0;
      summary.set("momentum_error",
                  momentum_change.norm() /
                    std::max({initial.momentum_scale, final.momentum_scale, 1e-300}));
      summary.set("energy_error", std::abs(final.energy - initial.energy) / std::abs(initial.energy));
      if (hydro.has_strength())
        {
          double n_failed = 0, max_plastic_strain = 0, max_temperature = 0;
          for (unsigned int i = 0; i < particles.n_real; ++i)
            {
              n_failed += particles.failed[i];
              max_plastic_strain = std::max(max_plastic_strain, particles.plastic_strain[i]);
              max_temperature    = std::max(max_temperature, particles.temperature[i]);
            }
          summary.set("n_failed", n_failed);
          summary.set("max_plastic_strain", max_plastic_strain);
          summary.set("max_temperature", max_temperature);
        }

      Profile profile;
      double  max_spacing = 0;
      for (const auto &b : scene.bodies)
        max_spacing = std::max(max_spacing, b.spacing);
      profile.bin_width = dim == 1 ? 0.0 : 2.0 * max_spacing;
      for (unsigned int i = 0; i < particles.n_real; ++i)
        {
          profile.x.push_back(particles.position[i][0]);
          profile.density.push_back(particles.density[i]);
          profile.velocity.push_back(particles.velocity[i][0]);
          profile.pressure.push_back(particles.pressure[i]);
          profile.stress_xx.push_back(particles.pressure[i] - particles.deviator[i].xx);
          profile.volume.push_back(particles.mass[i] / particles.density[i]);
        }
      analyse(scene, profile, t, summary);
      if constexpr (dim == 2)
        if (scene.analysis.reference == "penetration")
          {
            analyse_penetration(scene, penetration_sample(particles), summary);
          }
      if (scene.analysis.reference == "oscillating-plate")
        analyse_plate_period(scene, gauge_time, gauge_samples, summary);
      if (!picture_times.empty())
        summary.set("pictures", render_pictures(scene, out_dir, picture_times, quiet));
      return summary;
    }
  } // namespace

  base::Summary run_scene(const SceneParameters &scene, const RunOptions &options)
  {
    const std::string dir  = options.output_directory.empty() ? "output/" + scene.scene_name :
                                                                options.output_directory;
    const bool        mpi  = dealii::Utilities::MPI::job_supports_mpi();
    const bool        root = !mpi || dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
    if (scene.mode != "sph" && !mpi)
      throw std::runtime_error("a FEM or hybrid run needs MPI initialised (MPI_InitFinalize)");
    if (scene.mode == "sph" && mpi && dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
      throw std::runtime_error("SPH runs on one MPI rank (the particle code is serial so far)");
    if (root)
      {
        std::filesystem::create_directories(dir);
        // A previous run's result must not pass for this one's.
        std::filesystem::remove(dir + "/summary.json");
        base::write_file_atomically(dir + "/used_parameters.prm", scene.used_parameters);
        base::write_file_atomically(dir + "/git_revision.txt", base::git_revision() + "\n");
      }
    if (mpi)
      MPI_Barrier(MPI_COMM_WORLD);

    base::Summary summary;
    if (scene.mode == "fem")
      summary = run_fem(scene, dir, options);
    else if (scene.mode == "hybrid")
      summary = run_hybrid(scene, dir, options);
    else
      switch (scene.dimension)
        {
          case 1:
            summary = run_sph<1>(scene, dir, options);
            break;
          case 2:
            summary = run_sph<2>(scene, dir, options);
            break;
          default:
            summary = run_sph<3>(scene, dir, options);
        }
    summary.set("output_directory", dir);
    if (root)
      base::write_file_atomically(dir + "/summary.json", summary.to_json());
    return summary;
  }
} // namespace sphfem::app
