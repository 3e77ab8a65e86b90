#include <base/parallel.h>
#include <app/bodies.h>
#include <app/case_analysis.h>
#include <app/fem_checkpoint.h>
#include <app/fem_output.h>
#include <app/hybrid_simulation.h>
#include <app/run_management.h>
#include <app/sph_setup.h>
#include <coupling/interface_layer.h>
#include <fem/elastodynamics.h>
#include <sph/kernel.h>
#include <sph/riemann_hydro.h>
#include <sph/time_integrator.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

namespace sphfem::app
{
  namespace
  {
    using namespace sph_setup;
    using Vector2 = sph::Vector<2>;

    /// The finite-element part of the scene: one mesh block per piece of a body outside the
    /// SPH zone, and which body each block belongs to.
    struct FemPart
    {
      std::vector<fem::BodyMesh> meshes;
      std::vector<fem::Material> materials;
      std::vector<unsigned int>  body_of_block;
    };

    /// Splits every body at the SPH zone: the pieces outside it become box meshes whose faces
    /// on the zone's edge are free (the interface particles carry the SPH zone's forces there).
    FemPart fem_part(const SceneParameters &scene)
    {
      FemPart     part;
      const auto &lo = scene.hybrid.zone_lower, &hi = scene.hybrid.zone_upper;
      for (unsigned int b = 0; b < scene.bodies.size(); ++b)
        {
          const auto &body   = scene.bodies[b];
          bool        inside = false, outside = false;
          for (const auto &x : fill_body(scene, b))
            (scene.in_sph_zone(x) ? inside : outside) = true;
          if (!outside)
            continue;
          std::vector<std::pair<std::array<double, 2>, std::array<double, 2>>> boxes;
          const std::array<double, 2> lower{{body.lower_corner[0], body.lower_corner[1]}};
          const std::array<double, 2> upper{{body.upper_corner[0], body.upper_corner[1]}};
          if (!inside)
            boxes.emplace_back(lower, upper);
          else
            for (unsigned int k = 0; k < 2; ++k)
              if (!(lo[k] <= lower[k] && hi[k] >= upper[k]))
                {
                  if (lo[k] > lower[k])
                    {
                      auto u = upper;
                      u[k]   = lo[k];
                      boxes.emplace_back(lower, u);
                    }
                  if (hi[k] < upper[k])
                    {
                      auto l = lower;
                      l[k]   = hi[k];
                      boxes.emplace_back(l, upper);
                    }
                }
          const auto &m = scene.materials[scene.material_index(body.material)];
          for (const auto &[l, u] : boxes)
            {
              fem::BodyMesh mesh;
              mesh.element_size = body.spacing;
              for (unsigned int d = 0; d < 2; ++d)
                {
                  mesh.lower[d]       = l[d];
                  mesh.upper[d]       = u[d];
                  const bool at_lower = std::abs(l[d] - lower[d]) < 1e-12 * (1.0 + std::abs(lower[d]));
                  const bool at_upper = std::abs(u[d] - upper[d]) < 1e-12 * (1.0 + std::abs(upper[d]));
                  mesh.lower_faces[d] =
                    at_lower ? fem::face_type_from_string(body.lower_faces[d]) : fem::FaceType::free;
                  mesh.upper_faces[d] =
                    at_upper ? fem::face_type_from_string(body.upper_faces[d]) : fem::FaceType::free;
                }
              part.meshes.push_back(mesh);
              part.materials.push_back({body.density, elastic_constants(m)});
              part.body_of_block.push_back(b);
            }
        }
      return part;
    }

    /// Distance of x from the SPH zone box (0 inside).
    double distance_to_zone(const SceneParameters &scene, const Point3 &x)
    {
      double d2 = 0.0;
      for (unsigned int k = 0; k < 2; ++k)
        {
          const double out = std::max({scene.hybrid.zone_lower[k] - x[k], x[k] - scene.hybrid.zone_upper[k], 0.0});
          d2 += out * out;
        }
      return std::sqrt(d2);
    }

    /**
     * A gauge: in the FE region the FE solution at the point; in the SPH zone the Shepard
     * (kernel-weighted) average of the particles within one kernel support.
     */
    struct Gauge
    {
      dealii::Point<2>                                    x;
      bool                                                in_fem = false;
      fem::ExplicitElastodynamics::PointInterpolation     point;
      std::vector<double>                                 samples; // per time: vx, vy, sxx, syy, sxy
    };

    void sample_gauge(Gauge &g, const fem::ExplicitElastodynamics &fem,
                      const sph::ParticleData<2> &p)
    {
      double v[2] = {0, 0}, s[3] = {0, 0, 0};
      if (g.in_fem)
        {
          const auto vel    = fem.predicted_velocity_at(g.point);
          const auto stress = fem.material_of(g.point).elastic.stress(fem.strain_at(g.point));
          v[0] = vel[0];
          v[1] = vel[1];
          s[0] = stress[0];
          s[1] = stress[1];
          s[2] = stress[2];
        }
      else
        {
          const auto a = shepard_sample(p, Vector2(g.x));
          v[0] = a[0];
          v[1] = a[1];
          s[0] = a[2];
          s[1] = a[3];
          s[2] = a[4];
        }
      g.samples.insert(g.samples.end(), {v[0], v[1], s[0], s[1], s[2]});
    }

    /// interface-wave: R = reflected / incident (gauge 1), T = transmitted / incident (gauge 2),
    /// from the signed extreme of sigma_xx in the windows of 'Analysis/Time window'.
    void analyse_interface_wave(const SceneParameters &scene, const std::vector<double> &time,
                                const std::vector<Gauge> &gauges, base::Summary &summary)
    {
      const double t0 = scene.analysis.time_window[0], t1 = scene.analysis.time_window[1];
      auto extreme = [&](const Gauge &g, const double from, const double to) {
        double best = 0.0;
        for (std::size_t n = 0; n < time.size(); ++n)
          if (time[n] >= from && time[n] < to && std::abs(g.samples[5 * n + 2]) > std::abs(best))
            best = g.samples[5 * n + 2];
        return best;
      };
      const double incident    = extreme(gauges[0], 0.0, t0);
      const double reflected   = extreme(gauges[0], t0, t1);
      const double transmitted = extreme(gauges[1], 0.0, t1);
      summary.set("incident_stress", incident);
      summary.set("reflected_stress", reflected);
      summary.set("transmitted_stress", transmitted);
      summary.set("reflection", incident != 0.0 ? reflected / incident : 0.0);
      summary.set("transmission", incident != 0.0 ? transmitted / incident : 0.0);
    }
  } // namespace

  base::Summary run_hybrid(const SceneParameters &scene, const std::string &dir,
                           const RunOptions &options)
  {
    using clock      = std::chrono::steady_clock;
    const auto start = clock::now();
    const bool quiet = options.quiet;
    AssertThrow(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) == 1,
                dealii::ExcMessage("a hybrid run is serial (one MPI rank)"));
    const bool axisymmetric = scene.geometry == "axisymmetric";

    // The finite-element far field.
    FemPart               part = fem_part(scene);
    fem::SolverParameters fem_parameters;
    fem_parameters.geometry = axisymmetric ? fem::Geometry::axisymmetric : fem::Geometry::plane_strain;
    fem_parameters.degree       = scene.fem.degree;
    fem_parameters.cfl          = scene.fem.cfl;
    fem_parameters.mass_damping = scene.fem.mass_damping;
    // The interface layer's elements share the stress flux with the SPH pairs that reach into
    // them (coupling/interface_layer.h).
    // With their own stress the layer's particles are part of the SPH body, which ends at the
    // layer's edge: the weights follow from its n_rows particle rows (the lattice points at
    // depths (k + 1/2) spacings within the layer thickness 2 eta L spacings).
    const bool own_stress = scene.hybrid.interface_stress == "sph";
    const unsigned int n_layer_rows = static_cast<unsigned int>(
      std::floor(2.0 * scene.scheme.smoothing_factor * scene.hybrid.layer_thickness + 0.5 + 1e-9));
    const std::vector<double> layer_weights =
      own_stress ? coupling::InterfaceLayer::own_stress_weights(scene.scheme.smoothing_factor, n_layer_rows) :
                   coupling::InterfaceLayer::stiffness_weights(scene.scheme.smoothing_factor);
    if (scene.hybrid.force_return == "layer")
      fem_parameters.stiffness_weight = [&](const dealii::Point<2> &x, const unsigned int block) {
      const double       spacing = scene.bodies[part.body_of_block[block]].spacing;
      const double       d       = distance_to_zone(scene, {{x[0], x[1], 0.0}}) / spacing;
      const unsigned int k       = static_cast<unsigned int>(std::floor(d));
      return k < layer_weights.size() ? layer_weights[k] : 1.0;
    };
    if (part.meshes.empty())
      throw base::InputError(scene.scene_file + ": Hybrid/SPH zone lower corner: the zone holds "
                             "every body; there is no finite-element region (use Mode = sph)");
    std::unique_ptr<fem::ExplicitElastodynamics> fem;
    try
      {
        fem = std::make_unique<fem::ExplicitElastodynamics>(MPI_COMM_WORLD, part.meshes,
                                                            part.materials, fem_parameters);
      }
    catch (const std::runtime_error &e)
      {
        throw base::InputError(scene.scene_file + ": Bodies: " + e.what());
      }
    std::vector<std::shared_ptr<dealii::FunctionParser<2>>> velocity(scene.bodies.size());
    for (unsigned int b = 0; b < scene.bodies.size(); ++b)
      if (!scene.bodies[b].velocity_function.empty())
        velocity[b] = parse_vector_function(scene.bodies[b].velocity_function, false);
    for (unsigned int k = 0; k < part.meshes.size(); ++k)
      fem->set_traction(k, parse_vector_function(scene.bodies[part.body_of_block[k]].traction, true));
    fem->set_initial_velocity([&](const dealii::Point<2> &x, const unsigned int block) {
      const unsigned int b = part.body_of_block[block];
      dealii::Tensor<1, 2> v;
      for (unsigned int d = 0; d < 2; ++d)
        v[d] = velocity[b] ? velocity[b]->value(x, d) : scene.bodies[b].velocity[d];
      return v;
    });

    // The SPH zone: particles from the lattice points inside it; the interface sites are the
    // lattice points of the FE region within the layer thickness of the zone.
    const auto              eos = make_materials(scene);
    sph::ParticleData<2>    particles;
    std::vector<coupling::InterfaceLayer::Site> sites;
    const double            eta = scene.scheme.smoothing_factor;
    for (unsigned int b = 0; b < scene.bodies.size(); ++b)
      {
        const auto &       body     = scene.bodies[b];
        const unsigned int material = scene.material_index(body.material);
        const double       mass     = body.density * body.spacing * body.spacing;
        const double       e        = eos[material].internal_energy(body.density, body.pressure);
        const double       layer    = scene.hybrid.layer_thickness * 2.0 * eta * body.spacing;
        for (const auto &x : fill_body(scene, b))
          {
            const Vector2 xv({x[0], x[1]});
            if (scene.in_sph_zone(x))
              {
                Vector2 v;
                for (unsigned int d = 0; d < 2; ++d)
                  v[d] = velocity[b] ? velocity[b]->value(dealii::Point<2>(x[0], x[1]), d) :
                                       body.velocity[d];
                particles.add(xv, v, axisymmetric ? mass * x[0] : mass, body.density, e, material, b);
                particles.temperature.back() = scene.materials[material].room_temperature;
              }
            else if (distance_to_zone(scene, x) <= layer * (1.0 + 1e-9))
              {
                // The force point: the site itself, or its projection on the zone's face.
                dealii::Point<2> force_point(x[0], x[1]);
                if (scene.hybrid.force_return == "face")
                  for (unsigned int d = 0; d < 2; ++d)
                    force_point[d] = std::clamp(x[d], scene.hybrid.zone_lower[d], scene.hybrid.zone_upper[d]);
                sites.push_back({dealii::Point<2>(x[0], x[1]), body.spacing * body.spacing,
                                 eta * body.spacing, material, b, force_point});
              }
          }
      }
    std::unique_ptr<coupling::InterfaceLayer> interface;
    try
      {
        interface = std::make_unique<coupling::InterfaceLayer>(
          *fem, sites,
          own_stress ? coupling::InterfaceLayer::StressSource::own :
                       coupling::InterfaceLayer::StressSource::finite_element,
          axisymmetric);
      }
    catch (const std::runtime_error &e)
      {
        throw base::InputError(scene.scene_file + ": Hybrid: an interface particle: " + e.what());
      }

    const sph::Domain<2>                  domain = make_domain<2>(scene);
    std::vector<materials::StrengthModel> strength;
    for (const auto &m : scene.materials)
      strength.push_back(strength_model(m));
    sph::SchemeParameters scheme = scene.scheme.to_scheme();
    scheme.axisymmetric          = axisymmetric;
    sph::RiemannHydro<2>  hydro(scheme, eos, domain, strength);
    hydro.set_interface(&interface->particles());
    hydro.set_bond_groups(scene.bond_groups());
    sph::KickDriftKick<2> integrator(hydro, domain);
    {
      std::vector<bool> fixed;
      for (const auto &b : scene.bodies)
        fixed.push_back(b.fixed);
      integrator.set_fixed_bodies(fixed);
    }
    const bool restart = !options.restart_file.empty();
    if (!restart)
      {
        integrator.initialize(particles);
        interface->apply_forces(*fem, 0.0);
      }

    // Gauges.
    std::vector<Gauge> gauges;
    for (const auto &g : scene.gauges())
      {
        Gauge gauge;
        gauge.x = dealii::Point<2>(g[0], g[1]);
        if (!scene.in_sph_zone({{g[0], g[1], 0.0}}))
          try
            {
              gauge.point  = fem->interpolation_at(gauge.x);
              gauge.in_fem = true;
            }
          catch (const std::runtime_error &)
            {}
        gauges.push_back(gauge);
      }
    std::vector<double> gauge_time;

    // Snapshots of both parts, and hybrid.pvd with them as the parts of one data set.
    base::SnapshotSeries                         particle_series(dir, "particles");
    base::SnapshotSeries                         mesh_series(dir, "mesh"); // for the pictures
    std::vector<double>      part_times; // hybrid.pvd: the particle and FE files of each time
    std::vector<std::string> particle_files, fem_files;
    std::vector<double> picture_times = scene.output.picture_times;
    std::sort(picture_times.begin(), picture_times.end());
    unsigned int n_pictures_done = 0;
    const bool write = scene.output.write_snapshots || !picture_times.empty();
    auto snapshot = [&](const double t) {
      if (!write)
        return;
      mesh_series.write(t, mesh_text(*fem));
      part_times.push_back(t);
      particle_files.push_back(particle_series.write(t, snapshot_text(particles)));
      fem_files.push_back(fem->write_snapshot(dir, "fem"));
      std::ostringstream pvd;
      pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n"
          << std::setprecision(12);
      for (std::size_t k = 0; k < particle_files.size(); ++k)
        pvd << "<DataSet timestep=\"" << part_times[k] << "\" part=\"0\" file=\""
            << std::filesystem::path(particle_files[k]).filename().string() << "\"/>\n"
            << "<DataSet timestep=\"" << part_times[k] << "\" part=\"1\" file=\""
            << std::filesystem::path(fem_files[k]).filename().string() << "\"/>\n";
      pvd << "</Collection>\n</VTKFile>\n";
      base::write_file_atomically(dir + "/hybrid.pvd", pvd.str());
    };
    // The conserved totals of both parts at one time t_n: SPH before its step, FE after its
    // step (which reports t_n), the interface heat up to t_n.
    const double initial_sph_energy = totals(particles).energy;
    double       initial_energy = 0.0, energy_scale = 0.0, worst_energy = 0.0, worst_momentum = 0.0;
    double       last_energy_error = 0.0;
    Vector2      initial_momentum;
    double       momentum_scale = 0.0;
    unsigned int n_steps = 0, max_in_fem = 0;
    double       t = 0.0, max_penetration = 0.0, next_snapshot = scene.output.snapshot_interval;
    std::string  last_reason;
    double       next_checkpoint = scene.output.checkpoint_interval;
    unsigned int n_checkpoints   = 0;
    std::vector<double> particle_times, mesh_times; // the series so far
    std::array<double, 2> heat_state{{0.0, 0.0}};
    std::vector<double>   interface_stress_state; // an own interface stress (else empty)

    // The loop's own state, as a checkpoint keeps it.
    LoopState loop;
    for (auto &[name, x] : std::vector<std::pair<std::string, double *>>{
           {"time", &t}, {"max_penetration", &max_penetration}, {"next_snapshot", &next_snapshot},
           {"initial_energy", &initial_energy}, {"energy_scale", &energy_scale},
           {"worst_energy", &worst_energy}, {"worst_momentum", &worst_momentum},
           {"last_energy_error", &last_energy_error}, {"initial_momentum_x", &initial_momentum[0]},
           {"initial_momentum_y", &initial_momentum[1]}, {"momentum_scale", &momentum_scale},
           {"next_checkpoint", &next_checkpoint}, {"heat", &heat_state[0]},
           {"heat_rate", &heat_state[1]}})
      loop.add(name, *x);
    loop.add("interface_stress", interface_stress_state);
    loop.add("n_steps", n_steps);
    loop.add("max_in_fem", max_in_fem);
    loop.add("n_pictures_done", n_pictures_done);
    loop.add("n_checkpoints", n_checkpoints);
    loop.add("gauge_time", gauge_time);
    // history.csv: every 'Output/History every' steps, the energies at t_n.
    std::vector<double> history_time, history_sph, history_kinetic, history_strain, history_work;
    loop.add("history_time", history_time);
    loop.add("history_sph", history_sph);
    loop.add("history_kinetic", history_kinetic);
    loop.add("history_strain", history_strain);
    loop.add("history_work", history_work);
    auto write_history = [&]() {
      std::ostringstream csv;
      csv << std::setprecision(12)
          << "time,sph_energy,fe_kinetic_energy,fe_strain_energy,traction_work,total_energy,energy_error\n";
      for (std::size_t k = 0; k < history_time.size(); ++k)
        {
          const double total = history_sph[k] + history_kinetic[k] + history_strain[k] - history_work[k];
          csv << history_time[k] << "," << history_sph[k] << "," << history_kinetic[k] << ","
              << history_strain[k] << "," << history_work[k] << "," << total << ","
              << (total - initial_energy) / std::max(energy_scale, 1e-300) << "\n";
        }
      base::write_file_atomically(dir + "/history.csv", csv.str());
    };
    for (unsigned int g = 0; g < gauges.size(); ++g)
      loop.add("gauge_samples_" + std::to_string(g), gauges[g].samples);
    loop.add("particle_times", particle_times);
    loop.add("mesh_times", mesh_times);
    loop.add("part_times", part_times);
    loop.add("particle_files", particle_files);
    loop.add("fem_files", fem_files);
    fem::ExplicitElastodynamics::State  fem_state;
    sph::KickDriftKick<2>::State        integrator_state;
    SolverCheckpoint checkpoint{"sphfem hybrid checkpoint 1", scene.used_parameters, &loop,
                                &fem_state, &particles, &integrator_state};
    if (!restart)
      {
        snapshot(0.0);
        while (n_pictures_done < picture_times.size() && picture_times[n_pictures_done] <= 0.0)
          ++n_pictures_done;
      }
    else
      {
        const unsigned int n_real = particles.n_real;
        continue_from(options.restart_file, scene.used_parameters, checkpoint, *fem);
        if (particles.n_real != n_real)
          throw base::InputError(options.restart_file + ": the checkpoint has " +
                                 std::to_string(particles.n_real) + " particles, the scene " +
                                 std::to_string(n_real));
        integrator.restore(integrator_state);
        interface->restore_heat_state(heat_state);
        try
          {
            interface->restore_stress_state(interface_stress_state);
          }
        catch (const std::runtime_error &e)
          {
            throw base::InputError(options.restart_file + ": " + e.what());
          }
        particle_series.resume(particle_times);
        mesh_series.resume(mesh_times);
        if (!quiet)
          std::cout << "sphfem: continuing from " << options.restart_file << " at t = " << t
                    << ", step " << n_steps << std::endl;
      }
    std::string last_checkpoint;
    auto write_checkpoint = [&](const std::string &name) {
      ++n_checkpoints;
      fem_state        = fem->state();
      integrator_state = integrator.state();
      heat_state       = interface->heat_state();
      interface_stress_state = interface->stress_state();
      particle_times   = particle_series.times();
      mesh_times       = mesh_series.times();
      const std::string file = dir + "/" + name;
      write_solver_checkpoint(file, checkpoint, n_checkpoints - 1);
      return file;
    };

    SignalGuard  signals;
    Progress     progress(quiet ? 0.0 : scene.output.progress_interval, t, scene.time.end_time);
    const auto   fem_step = fem->stable_time_step();
    double       min_spacing = 1e300;
    for (const auto &b : scene.bodies)
      min_spacing = std::min(min_spacing, b.spacing);
    if (!quiet)
      std::cout << "  hybrid: " << particles.n_real << " SPH particles, " << interface->size()
                << " interface particles, " << fem->n_cells() << " cells, " << fem->n_dofs()
                << " DoFs; FE dt = " << fem_step.dt << " (" << fem_step.reason << ")" << std::endl;

    const double end_time = scene.time.end_time;
    while (t < end_time * (1.0 - 1e-12))
      {
        // One global step: the smaller stable step of the two solvers.
        sph::TimeStep step = integrator.stable_time_step(particles);
        if (fem_step.dt < step.dt)
          step = {fem_step.dt, "FE: " + fem_step.reason};
        if (t + step.dt >= end_time)
          step = {end_time - t, "end time"};
        const auto          sph_before   = totals(particles);
        const Vector2       wall_before  = integrator.wall_impulse();
        const double        heat_before  = interface->interface_energy();

        fem->step(step.dt);                       // FE to t_{n+1} with the SPH forces of t_n
        interface->update(*fem, step.dt);         // interface particles from the FE at t_{n+1}
        integrator.step(particles, step.dt);      // SPH to t_{n+1}, interface forces of t_{n+1}
        interface->apply_forces(*fem, step.dt);   // those forces act on the FE's next step
        t += step.dt;
        ++n_steps;
        last_reason = step.reason;

        // Conservation at t_n.
        const auto & fe = fem->energy();
        const auto & fm = fem->momentum();
        // The physical energy: what the particles and the elements hold (the interface
        // particles hold none, or, with their own stress, their internal energy), against the
        // work of the tractions.
        const double sph_energy = sph_before.energy + (own_stress ? heat_before : 0.0);
        const double energy = sph_energy + fe.kinetic + fe.strain + fe.damping_loss +
                              fe.contact_loss - fe.external_work;
        last_energy_error = energy;
        if ((n_steps - 1) % scene.output.history_every == 0)
          {
            history_time.push_back(t - step.dt);
            history_sph.push_back(sph_energy);
            history_kinetic.push_back(fe.kinetic);
            history_strain.push_back(fe.strain);
            history_work.push_back(fe.external_work - fe.damping_loss - fe.contact_loss);
          }
        Vector2 momentum = sph_before.momentum - wall_before + fm.momentum - fm.external - fm.reactions;
        if (n_steps == 1)
          {
            initial_energy   = initial_sph_energy + fe.initial_total;
            initial_momentum = momentum;
          }
        energy_scale   = std::max({energy_scale, std::abs(sph_energy) + fe.kinetic + fe.strain,
                                   std::abs(fe.external_work)});
        momentum_scale = std::max(momentum_scale, sph_before.momentum_scale + fm.scale);
        Vector2 dp     = momentum - initial_momentum;
        if (axisymmetric)
          dp[0] = 0.0; // only the axial momentum is conserved in r-z
        worst_energy   = std::max(worst_energy, std::abs(energy - initial_energy));
        worst_momentum = std::max(worst_momentum, dp.norm());

        // No real particle may pass the first row of interface particles.
        unsigned int n_in_fem = 0;
        const double allowance = 0.5 * min_spacing + interface->max_displacement();
        const double moved = interface->max_displacement();
        for (unsigned int i = 0; i < particles.n_real; ++i)
          {
            const auto & x = particles.position[i];
            const double d = distance_to_zone(scene, {{x[0], x[1], 0.0}});
            max_penetration = std::max(max_penetration, d);
            if (d <= allowance)
              continue;
            // Past the first interface row and inside an FE block (as far as it has moved).
            for (const auto &m : part.meshes)
              if (x[0] > m.lower[0] - moved && x[0] < m.upper[0] + moved &&
                  x[1] > m.lower[1] - moved && x[1] < m.upper[1] + moved)
                {
                  ++n_in_fem;
                  break;
                }
          }
        max_in_fem = std::max(max_in_fem, n_in_fem);

        try
          {
            check_state(particles, scene, domain, t, n_steps);
            const auto problem = fem->check_state();
            if (!problem.quantity.empty())
              {
                std::ostringstream s;
                s << "unstable at step " << n_steps << ", t = " << t << ": FE " << problem.what
                  << " (body '" << scene.bodies[part.body_of_block[problem.body]].name << "') at x = ("
                  << problem.x[0] << ", " << problem.x[1] << ") " << problem.quantity;
                throw InstabilityError(s.str());
              }
            if (!std::isfinite(fe.kinetic + fe.strain))
              throw InstabilityError("unstable at step " + std::to_string(n_steps) + ", t = " +
                                     std::to_string(t) + ": the FE energy is not finite");
            if (n_steps >= scene.time.max_steps)
              throw InstabilityError("stopped at step " + std::to_string(n_steps) +
                                     ": 'Time/Max steps' reached (dt = " + std::to_string(step.dt) +
                                     ", set by " + step.reason + ")");
          }
        catch (const InstabilityError &e)
          {
            write_history();
            base::write_file_atomically(dir + "/unstable_state.vtu", snapshot_text(particles));
            base::write_file_atomically(dir + "/unstable_mesh.vtu", mesh_text(*fem));
            throw InstabilityError(std::string(e.what()) +
                                   "; failed state in unstable_state.vtu and unstable_mesh.vtu" +
                                   (last_checkpoint.empty() ? "; no checkpoint was written" :
                                                              "; last good checkpoint " + last_checkpoint));
          }

        gauge_time.push_back(t);
        for (auto &g : gauges)
          sample_gauge(g, *fem, particles);
        const bool before_end = t < end_time * (1.0 - 1e-12);
        bool due = scene.output.snapshot_interval > 0.0 && t >= next_snapshot && before_end &&
                   scene.output.write_snapshots;
        if (scene.output.snapshot_interval > 0.0)
          while (t >= next_snapshot)
            next_snapshot += scene.output.snapshot_interval;
        for (; n_pictures_done < picture_times.size() && t >= picture_times[n_pictures_done]; ++n_pictures_done)
          due = due || before_end;
        if (due)
          snapshot(t);
        const double ci = scene.output.checkpoint_interval;
        if (ci > 0.0 && t >= next_checkpoint && before_end)
          {
            while (t >= next_checkpoint)
              next_checkpoint += ci;
            std::ostringstream name;
            name << "checkpoint_" << std::setw(5) << std::setfill('0') << n_checkpoints << ".h5";
            last_checkpoint = write_checkpoint(name.str());
          }
        if (signals.caught())
          {
            progress.finish();
            const std::string file = write_checkpoint("checkpoint_interrupted.h5");
            throw InterruptedError("stopped by " + std::string(signals.name()) + " at t = " +
                                     std::to_string(t) + ", step " + std::to_string(n_steps) +
                                     "; checkpoint " + file + " (continue with --restart " + file + ")",
                                   signals.caught());
          }
        if (progress.due())
          progress.show(t, n_steps, step, std::abs(energy - initial_energy) / std::max(energy_scale, 1e-300));
      }
    progress.finish();
    snapshot(t);
    write_checkpoint("checkpoint_final.h5");
    base::Checksum hash;
    add_to_checksum(hash, particles);
    add_to_checksum(hash, fem_state);
    const double wall = std::chrono::duration<double>(clock::now() - start).count();

    std::vector<std::vector<double>> gauge_samples;
    for (const auto &g : gauges)
      gauge_samples.push_back(g.samples);
    write_gauges(dir, gauge_time, gauge_samples);
    write_history();

    base::Summary summary;
    summary.set("scene", scene.scene_name);
    summary.set("mode", scene.mode);
    summary.set("dimension", 2.0);
    summary.set("geometry", scene.geometry);
    summary.set("scheme", scene.scheme.describe() + " + Q" + std::to_string(scene.fem.degree) +
                            "/lumped-mass/central-difference");
    summary.set("git_revision", base::git_revision());
    summary.set("end_time", t);
    summary.set("state_checksum", hash.hex());
    summary.set("restarted_from", options.restart_file);
    summary.set("wall_time_s", wall);
    summary.set("n_steps", n_steps);
    summary.set("n_particles", particles.n_real);
    summary.set("n_interface_particles", interface->size());
    summary.set("n_interface_pairs", static_cast<double>(interface->particles().n_pairs));
    summary.set("n_cells", fem->n_cells());
    summary.set("n_dofs", static_cast<double>(fem->n_dofs()));
    summary.set("n_threads", base::n_threads() * fem->n_ranks());
    summary.set("particle_steps_per_s", double(particles.n_real) * n_steps / wall);
    summary.set("particle_steps_per_s_per_core",
                double(particles.n_real) * n_steps / wall / (base::n_threads() * fem->n_ranks()));
    summary.set("fem_dt", fem_step.dt);
    summary.set("last_dt_reason", last_reason);
    summary.set("energy_error", worst_energy / std::max(energy_scale, 1e-300));
    summary.set("final_energy_error",
                std::abs(last_energy_error - initial_energy) / std::max(energy_scale, 1e-300));
    summary.set("momentum_error", worst_momentum / std::max(momentum_scale, 1e-300));
    summary.set("interface_energy", interface->interface_energy() / std::max(energy_scale, 1e-300));
    summary.set("n_particles_in_fem_region", max_in_fem);
    summary.set("max_particle_distance_outside_zone", max_penetration);
    if (scene.analysis.reference == "interface-wave")
      analyse_interface_wave(scene, gauge_time, gauges, summary);
    if (scene.analysis.reference == "oscillating-plate")
      analyse_plate_period(scene, gauge_time, gauge_samples, summary);
    if (scene.analysis.reference == "penetration")
      {
        analyse_penetration(scene, penetration_sample(particles), summary);
      }
    if (!picture_times.empty())
      summary.set("pictures", render_pictures(scene, dir, picture_times, quiet));
    return summary;
  }
} // namespace sphfem::app
