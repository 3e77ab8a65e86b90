#include <base/parallel.h>
#include <coupling/hybrid_solver.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <sstream>

namespace sphfem::coupling
{
  namespace
  {
    using Vector2 = dealii::Tensor<1, 2>;
  } // namespace

  // The hybrid's interface particles carry the SPH zone's forces on the free faces at the zone.
  std::vector<fem::Block> blocks_outside_zone(const scene::Scene &scene, const HybridParameters &hybrid)
  {
    std::vector<fem::Block> blocks;
    const auto &            lo = hybrid.zone_lower, &hi = hybrid.zone_upper;
    for (unsigned int b = 0; b < scene.bodies.size(); ++b)
      {
        const auto &body   = scene.bodies[b];
        bool        inside = false, outside = false;
        for (const auto &x : scene::fill_body(scene, b))
          (hybrid.in_zone(x) ? inside : outside) = true;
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
        for (const auto &[l, u] : boxes)
          {
            fem::Block block;
            block.body              = b;
            block.mesh.element_size = body.spacing;
            for (unsigned int d = 0; d < 2; ++d)
              {
                block.mesh.lower[d] = l[d];
                block.mesh.upper[d] = u[d];
                const bool at_lower = std::abs(l[d] - lower[d]) < 1e-12 * (1.0 + std::abs(lower[d]));
                const bool at_upper = std::abs(u[d] - upper[d]) < 1e-12 * (1.0 + std::abs(upper[d]));
                block.mesh.lower_faces[d] =
                  at_lower ? fem::face_type_from_string(body.lower_faces[d]) : fem::FaceType::free;
                block.mesh.upper_faces[d] =
                  at_upper ? fem::face_type_from_string(body.upper_faces[d]) : fem::FaceType::free;
              }
            blocks.push_back(block);
          }
      }
    return blocks;
  }

  namespace
  {
    /**
     * The interface layer's elements share the stress flux with the SPH pairs that reach into
     * them (coupling/interface_layer.h): the weight of an element by its depth below the zone's
     * face, in spacings. With their own stress the layer's particles are part of the SPH body,
     * which ends at the layer's edge: the weights follow from its particle rows (the lattice
     * points at depths (k + 1/2) spacings within the layer thickness 2 eta L spacings).
     */
    std::function<double(const dealii::Point<2> &, unsigned int)>
    stiffness_weight(const scene::Scene &scene, const sph::Parameters &sph, const HybridParameters &hybrid,
                     const std::vector<fem::Block> &blocks)
    {
      if (hybrid.force_return != "layer")
        return {};
      const double       eta        = sph.scheme.smoothing_factor;
      const unsigned int n_rows     = static_cast<unsigned int>(
        std::floor(2.0 * eta * hybrid.layer_thickness + 0.5 + 1e-9));
      const std::vector<double> weights = hybrid.interface_stress == "sph" ?
                                            InterfaceLayer::own_stress_weights(eta, n_rows) :
                                            InterfaceLayer::stiffness_weights(eta);
      return [&scene, &hybrid, &blocks, weights](const dealii::Point<2> &x, const unsigned int block) {
        const double       spacing = scene.bodies[blocks[block].body].spacing;
        const double       d       = hybrid.distance_to_zone({{x[0], x[1], 0.0}}) / spacing;
        const unsigned int k       = static_cast<unsigned int>(std::floor(d));
        return k < weights.size() ? weights[k] : 1.0;
      };
    }

    /// The interface sites: the lattice points of the FE region within the layer thickness of
    /// the zone, with their force points (the site itself, or its projection on the zone's face).
    std::vector<InterfaceLayer::Site> interface_sites(const scene::Scene &scene, const sph::Parameters &sph,
                                                      const HybridParameters &hybrid)
    {
      std::vector<InterfaceLayer::Site> sites;
      const double                      eta = sph.scheme.smoothing_factor;
      for (unsigned int b = 0; b < scene.bodies.size(); ++b)
        {
          const auto & body  = scene.bodies[b];
          const double layer = hybrid.layer_thickness * 2.0 * eta * body.spacing;
          for (const auto &x : scene::fill_body(scene, b))
            if (!hybrid.in_zone(x) && hybrid.distance_to_zone(x) <= layer * (1.0 + 1e-9))
              {
                dealii::Point<2> force_point(x[0], x[1]);
                if (hybrid.force_return == "face")
                  for (unsigned int d = 0; d < 2; ++d)
                    force_point[d] = std::clamp(x[d], hybrid.zone_lower[d], hybrid.zone_upper[d]);
                sites.push_back({dealii::Point<2>(x[0], x[1]), body.spacing * body.spacing,
                                 eta * body.spacing, scene.material_index(body.material), b, force_point});
              }
        }
      return sites;
    }
  } // namespace

  HybridSolver::HybridSolver(const scene::Scene &scene, const sph::Parameters &sph_parameters,
                             const fem::Parameters &fem_parameters, const HybridParameters &parameters,
                             const run::RecordSettings &records)
    : scene(scene)
    , fem_parameters(fem_parameters)
    , parameters(parameters)
    , records(records)
    , sph_scheme(sph_parameters.scheme.describe())
    , blocks(blocks_outside_zone(scene, parameters))
    , engine(fem::make_engine(scene, fem_parameters, blocks,
                              stiffness_weight(scene, sph_parameters, parameters, blocks)))
    , particles(scene, sph_parameters, [&parameters](const scene::Point3 &x) { return parameters.in_zone(x); })
    , fe_step(engine->stable_time_step())
    , initial_sph_energy(particles.totals().energy)
    , n_particles(static_cast<unsigned int>(particles.global_sum(double(particles.data().n_real))))
    , root(dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    , particle_series(records.directory, "particles")
    , mesh_series(records.directory, "mesh")
  {
    try
      {
        interface = std::make_unique<InterfaceLayer>(
          *engine, interface_sites(scene, sph_parameters, parameters),
          parameters.interface_stress == "sph" ? InterfaceLayer::StressSource::own :
                                                 InterfaceLayer::StressSource::finite_element,
          scene.axisymmetric());
      }
    catch (const std::runtime_error &e)
      {
        throw base::InputError(scene.scene_file + ": Hybrid: an interface particle: " + e.what());
      }
    particles.set_interface(&interface->particles());
    for (const auto &g : records.gauge_points)
      {
        Gauge gauge;
        gauge.x = dealii::Point<2>(g[0], g[1]);
        if (!parameters.in_zone({{g[0], g[1], 0.0}}))
          try
            {
              gauge.point  = engine->interpolation_at(gauge.x);
              gauge.in_fem = true;
            }
          catch (const std::runtime_error &)
            {}
        gauges.push_back(gauge);
      }
    gauge_series.samples.resize(gauges.size());
  }

  std::string HybridSolver::scheme() const
  {
    return sph_scheme + " + " + fem::scheme_name(fem_parameters);
  }

  std::string HybridSolver::describe() const
  {
    std::ostringstream s;
    s << "hybrid: " << n_particles << " SPH particles, " << interface->size()
      << " interface particles, " << engine->n_cells() << " cells, " << engine->n_dofs()
      << " DoFs, " << particles.n_ranks() << " rank(s); FE dt = " << fe_step.dt << " ("
      << fe_step.reason << ")";
    return s.str();
  }

  void HybridSolver::start()
  {
    particles.start();
    interface->apply_forces(*engine, 0.0);
  }

  base::TimeStep HybridSolver::stable_time_step()
  {
    // One global step: the smaller stable step of the two solvers.
    const base::TimeStep step = particles.stable_time_step();
    if (fe_step.dt < step.dt)
      return {fe_step.dt, "FE: " + fe_step.reason};
    return step;
  }

  void HybridSolver::advance(const run::Step &step)
  {
    const auto    sph_before  = particles.totals();
    const Vector2 wall_before = particles.time_integrator().wall_impulse();
    const double  heat_before = interface->interface_energy();

    engine->step(step.dt);                     // FE to t_{n+1} with the SPH forces of t_n
    interface->update(*engine, step.dt);       // interface particles from the FE at t_{n+1}
    particles.step(step.dt);                   // SPH to t_{n+1}, interface forces of t_{n+1}
    interface->apply_forces(*engine, step.dt); // those forces act on the FE's next step

    account(step, sph_before, wall_before, heat_before);
    count_particles_in_fem_region();
    sample_gauges(step.time);
  }

  void HybridSolver::account(const run::Step &step, const sph::Totals<2> &sph_before,
                             const Vector2 &wall_before, const double heat_before)
  {
    // Conservation at t_n: the SPH before its step, the FE after its step (which reports t_n),
    // the interface heat up to t_n. The physical energy is what the particles and the elements
    // hold (the interface particles hold none, or, with their own stress, their internal
    // energy), against the work of the tractions.
    const auto & fe         = engine->energy();
    const auto & fm         = engine->momentum();
    const bool   own_stress = interface->stress_source() == InterfaceLayer::StressSource::own;
    const double sph_energy = sph_before.energy + (own_stress ? heat_before : 0.0);
    const double energy =
      sph_energy + fe.kinetic + fe.strain + fe.damping_loss + fe.contact_loss - fe.external_work;
    last_energy = energy;
    if ((step.number - 1) % records.history_every == 0)
      {
        history_time.push_back(step.time - step.dt);
        history_sph.push_back(sph_energy);
        history_kinetic.push_back(fe.kinetic);
        history_strain.push_back(fe.strain);
        history_work.push_back(fe.external_work - fe.damping_loss - fe.contact_loss);
      }
    const Vector2 momentum = sph_before.momentum - wall_before + fm.momentum - fm.external - fm.reactions;
    if (step.number == 1)
      {
        initial_energy   = initial_sph_energy + fe.initial_total;
        initial_momentum = momentum;
      }
    energy_scale   = std::max({energy_scale, std::abs(sph_energy) + fe.kinetic + fe.strain,
                             std::abs(fe.external_work)});
    momentum_scale = std::max(momentum_scale, sph_before.momentum_scale + fm.scale);
    Vector2 dp     = momentum - initial_momentum;
    if (scene.axisymmetric())
      dp[0] = 0.0; // only the axial momentum is conserved in r-z
    worst_energy   = std::max(worst_energy, std::abs(energy - initial_energy));
    worst_momentum = std::max(worst_momentum, dp.norm());
  }

  void HybridSolver::count_particles_in_fem_region()
  {
    // No real particle may pass the first row of interface particles.
    const auto &       p         = particles.data();
    unsigned int       n_in_fem  = 0;
    const double       moved     = interface->max_displacement();
    const double       allowance = 0.5 * scene.min_spacing() + moved;
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        const auto & x = p.position[i];
        const double d = parameters.distance_to_zone({{x[0], x[1], 0.0}});
        max_penetration = std::max(max_penetration, d);
        if (d <= allowance)
          continue;
        // Past the first interface row and inside an FE block (as far as it has moved).
        for (const auto &block : blocks)
          {
            const auto &m = block.mesh;
            if (x[0] > m.lower[0] - moved && x[0] < m.upper[0] + moved &&
                x[1] > m.lower[1] - moved && x[1] < m.upper[1] + moved)
              {
                ++n_in_fem;
                break;
              }
          }
      }
    max_penetration = particles.global_max(max_penetration);
    n_in_fem        = static_cast<unsigned int>(particles.global_sum(double(n_in_fem)));
    max_in_fem      = std::max(max_in_fem, n_in_fem);
  }

  void HybridSolver::sample_gauges(const double t)
  {
    gauge_series.time.push_back(t);
    for (unsigned int k = 0; k < gauges.size(); ++k)
      {
        const Gauge &g = gauges[k];
        double       v[2] = {0, 0}, s[3] = {0, 0, 0};
        if (g.in_fem)
          {
            const auto vel    = engine->predicted_velocity_at(g.point);
            const auto stress = engine->material_of(g.point).elastic.stress(engine->strain_at(g.point));
            v[0] = vel[0];
            v[1] = vel[1];
            s[0] = stress[0];
            s[1] = stress[1];
            s[2] = stress[2];
          }
        else
          {
            const auto a = particles.shepard(sph::Vector<2>(g.x)); // collective on MPI
            v[0] = a[0];
            v[1] = a[1];
            s[0] = a[2];
            s[1] = a[3];
            s[2] = a[4];
          }
        gauge_series.samples[k].insert(gauge_series.samples[k].end(), {v[0], v[1], s[0], s[1], s[2]});
      }
  }

  std::string HybridSolver::check_state() const
  {
    const std::string problem = particles.check_state();
    return problem.empty() ? fem::check_engine(*engine, scene, blocks, "FE ") : problem;
  }

  void HybridSolver::inject_nan()
  {
    particles.inject_nan();
  }

  double HybridSolver::energy_error() const
  {
    return std::abs(last_energy - initial_energy) / std::max(energy_scale, 1e-300);
  }

  void HybridSolver::write_snapshot(const double t, const bool)
  {
    // Collective: the particles and cells gathered on the first rank, which writes them; the
    // FE's pieces written by every rank (fem.pvd).
    const std::string mesh = fem::mesh_text(*engine), points = particles.snapshot_text();
    const std::string fem_file = engine->write_snapshot(records.directory, "fem");
    if (!root)
      return; // the records of the series are the first rank's (its checkpoints)
    fem_files.push_back(fem_file);
    part_times.push_back(t);
    mesh_series.write(t, mesh);
    particle_files.push_back(particle_series.write(t, points));
    // hybrid.pvd: the particles (part 0) and the elements (part 1) of each time as one data set.
    auto name = [](const std::string &file) { return std::filesystem::path(file).filename().string(); };
    std::vector<base::CollectionEntry> parts;
    for (std::size_t k = 0; k < particle_files.size(); ++k)
      {
        parts.push_back({part_times[k], 0, name(particle_files[k])});
        parts.push_back({part_times[k], 1, name(fem_files[k])});
      }
    base::write_collection(records.directory + "/hybrid.pvd", parts);
  }

  void HybridSolver::write_records() const
  {
    if (!root)
      return;
    analysis::write_gauges(records.directory, gauge_series);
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
    base::write_file_atomically(records.directory + "/history.csv", csv.str());
  }

  std::vector<std::string> HybridSolver::write_failed_state() const
  {
    const std::string points = particles.snapshot_text(), mesh = fem::mesh_text(*engine); // collective
    if (root)
      {
        base::write_file_atomically(records.directory + "/unstable_state.vtu", points);
        base::write_file_atomically(records.directory + "/unstable_mesh.vtu", mesh);
      }
    return {"unstable_state.vtu", "unstable_mesh.vtu"};
  }

  std::string HybridSolver::checkpoint_format() const
  {
    return "sphfem hybrid checkpoint 3"; // 3: the FE DoFs in a canonical order
  }

  void HybridSolver::register_state(base::StateRegistry &r)
  {
    particles.register_state(r);
    fem::register_engine(r, *engine, fem_state);
    r.before_writing([this]() {
      heat_state   = interface->heat_state();
      stress_state = interface->stress_state();
    });
    for (auto &[name, x] : std::vector<std::pair<std::string, double *>>{
           {"max_penetration", &max_penetration}, {"initial_energy", &initial_energy},
           {"energy_scale", &energy_scale}, {"worst_energy", &worst_energy},
           {"worst_momentum", &worst_momentum}, {"last_energy", &last_energy},
           {"initial_momentum_x", &initial_momentum[0]}, {"initial_momentum_y", &initial_momentum[1]},
           {"momentum_scale", &momentum_scale}, {"interface/heat", &heat_state[0]},
           {"interface/heat_rate", &heat_state[1]}})
      r.add(name, *x);
    r.add("interface/stress", stress_state);
    r.add("max_in_fem", max_in_fem);
    for (auto &[name, series] : std::vector<std::pair<std::string, std::vector<double> *>>{
           {"history/time", &history_time}, {"history/sph", &history_sph},
           {"history/kinetic", &history_kinetic}, {"history/strain", &history_strain},
           {"history/work", &history_work}, {"gauges/time", &gauge_series.time},
           {"snapshots/part_times", &part_times}})
      r.add(name, *series);
    for (unsigned int g = 0; g < gauges.size(); ++g)
      r.add("gauges/samples_" + std::to_string(g), gauge_series.samples[g]);
    particle_series.register_state(r, "snapshots/particle_times");
    mesh_series.register_state(r, "snapshots/mesh_times");
    r.add("snapshots/particle_files", particle_files);
    r.add("snapshots/fem_files", fem_files);
    r.after_reading([this]() {
      interface->restore_heat_state(heat_state);
      interface->restore_stress_state(stress_state);
    });
  }

  void HybridSolver::add_to_checksum(base::Checksum &hash) const
  {
    particles.add_to_checksum(hash);
    fem::add_to_checksum(hash, engine->state());
  }

  void HybridSolver::add_figures(base::Summary &summary, const run::Timings &timings) const
  {
    const unsigned int n_real  = n_particles;
    const unsigned int n_cores = base::n_threads() * engine->n_ranks();
    summary.set("n_ranks", engine->n_ranks());
    particles.add_distribution_figures(summary);
    const double       scale   = std::max(energy_scale, 1e-300);
    summary.set("n_particles", n_real);
    summary.set("n_interface_particles", interface->size());
    summary.set("n_interface_pairs", static_cast<double>(interface->particles().n_pairs));
    summary.set("n_cells", engine->n_cells());
    summary.set("n_dofs", static_cast<double>(engine->n_dofs()));
    summary.set("n_threads", n_cores);
    summary.set("particle_steps_per_s", double(n_real) * timings.n_steps / timings.wall);
    summary.set("particle_steps_per_s_per_core", double(n_real) * timings.n_steps / timings.wall / n_cores);
    summary.set("fem_dt", fe_step.dt);
    summary.set("energy_error", worst_energy / scale);
    summary.set("final_energy_error", std::abs(last_energy - initial_energy) / scale);
    summary.set("momentum_error", worst_momentum / std::max(momentum_scale, 1e-300));
    summary.set("interface_energy", interface->interface_energy() / scale);
    summary.set("n_particles_in_fem_region", max_in_fem);
    summary.set("max_particle_distance_outside_zone", max_penetration);
  }

  analysis::Record HybridSolver::record() const
  {
    analysis::Record record;
    record.gauges    = gauge_series;
    record.particles = sph::penetration_sample(particles.all_particles()); // collective on MPI
    return record;
  }
} // namespace sphfem::coupling
