#include <coupling/adaptive_solver.h>
#include <coupling/hybrid_solver.h>
#include <coupling/particle_contact.h>
#include <fem/solid_solver.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace sphfem::coupling
{
  namespace
  {
    using Vector2 = dealii::Tensor<1, 2>;

    /// The solid's blocks: every body as meshed in Mode = fem (graded boxes too) where the run
    /// starts all-FE; with a fixed SPH zone, the pieces outside it, graded as their bodies are.
    std::vector<fem::Block> adaptive_blocks(const scene::Scene &scene, const fem::Parameters &fem,
                                            const HybridParameters &hybrid)
    {
      bool zone_empty = true;
      for (unsigned int b = 0; b < scene.bodies.size() && zone_empty; ++b)
        for (const auto &x : scene::fill_body(scene, b))
          if (hybrid.in_zone(x))
            {
              zone_empty = false;
              break;
            }
      if (zone_empty)
        return fem::body_blocks(scene, fem);
      // A piece keeps its body's grading: its elements grow by the body's ratio away from the
      // zone, from the spacing, after what is left in it of the body's uniform region (Fine
      // length from the Fine end). The elements beside the zone are then at the spacing,
      // which the particles' ties and contact need: a zone beyond the body's uniform region
      // on its coarse side would put coarse elements there, and is refused.
      std::vector<fem::Block> blocks = blocks_outside_zone(scene, hybrid);
      for (auto &block : blocks)
        {
          const auto &body    = scene.bodies[block.body];
          const auto &meshing = fem.bodies[block.body];
          for (unsigned int d = 0; d < 2; ++d)
            {
              const double ratio = meshing.grading[d];
              if (ratio == 1.0)
                continue;
              const bool   fine_upper = meshing.fine_end[d] == "upper";
              const double lower = body.lower_corner[d], upper = body.upper_corner[d];
              const double fine_edge = fine_upper ? upper - meshing.fine_length[d] : lower + meshing.fine_length[d];
              const double tolerance = 1e-9 * (upper - lower);
              // The piece's end at the zone, if it has one in this direction.
              const bool zone_below = block.mesh.lower[d] > lower + tolerance;
              const bool zone_above = block.mesh.upper[d] < upper - tolerance;
              const bool at_coarse_side =
                fine_upper ? zone_below && block.mesh.lower[d] < fine_edge - tolerance :
                             zone_above && block.mesh.upper[d] > fine_edge + tolerance;
              if (at_coarse_side)
                throw base::InputError(scene.scene_file + ": " + body.path("Grading") +
                                       ": the fixed SPH zone lies beyond the body's uniform region on "
                                       "its coarse side (elements larger than the spacing beside the "
                                       "zone): put the Fine end at the zone, or a Fine length that "
                                       "reaches it");
              block.mesh.grading[d]       = ratio;
              block.mesh.fine_at_upper[d] = fine_upper;
              // From the piece's fine end: what it holds of the body's uniform region (0 where
              // the zone reaches beyond that region: graded from the spacing at the zone).
              block.mesh.fine_length[d] = fine_upper ? std::max(0.0, block.mesh.upper[d] - fine_edge) :
                                                       std::max(0.0, fine_edge - block.mesh.lower[d]);
            }
        }
      return blocks;
    }

    /// The solid's parameters: the FE's, with conversion instead of erosion.
    fem::SolidParameters adaptive_solid_parameters(const scene::Scene &scene, const fem::Parameters &fem,
                                                   const HybridParameters &hybrid)
    {
      fem::SolidParameters p = fem::solid_parameters(scene, fem);
      p.erosion.convert      = true;
      p.erosion.buffer       = hybrid.conversion_buffer;
      return p;
    }
  } // namespace

  AdaptiveSolver::AdaptiveSolver(const scene::Scene &scene, const sph::Parameters &sph_parameters,
                                 const fem::Parameters &fem_parameters, const HybridParameters &parameters,
                                 const run::RecordSettings &records)
    : scene(scene)
    , fem_parameters(fem_parameters)
    , parameters(parameters)
    , records(records)
    , sph_scheme(sph_parameters.scheme.describe())
    , blocks(adaptive_blocks(scene, fem_parameters, parameters))
    , particles(scene, sph_parameters, [&parameters](const scene::Point3 &x) { return parameters.in_zone(x); })
    , n_scene_particles(particles.data().n_real)
    , axisymmetric(scene.axisymmetric())
    , particle_series(records.directory, "particles")
    , mesh_series(records.directory, "mesh")
  {
    if (dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
      throw base::InputError(scene.scene_file + ": Mode: adaptive runs on one rank (the particles that "
                                                "conversion makes are not distributed on MPI yet)");
    std::vector<fem::BodyMesh> meshes;
    for (const auto &b : blocks)
      meshes.push_back(b.mesh);
    try
      {
        solid = std::make_unique<fem::ExplicitSolid>(MPI_COMM_WORLD, meshes, fem::solid_materials(scene, blocks),
                                                     adaptive_solid_parameters(scene, fem_parameters, parameters));
      }
    catch (const std::runtime_error &e)
      {
        throw base::InputError(scene.scene_file + ": Bodies: " + e.what());
      }
    solid->set_initial_velocity(fem::initial_velocity(scene, blocks));
    particles.allow_added_particles();
    next_id = n_scene_particles;
  }

  std::string AdaptiveSolver::scheme() const
  {
    return sph_scheme + " + Q1-" + fem_parameters.fem.integration + "/large-deformation/conversion/particle-contact";
  }

  std::string AdaptiveSolver::describe() const
  {
    std::ostringstream s;
    s << "adaptive hybrid: " << n_scene_particles << " particles, " << solid->n_cells() << " cells, "
      << parameters.particles_per_edge << " x " << parameters.particles_per_edge
      << " particles per converted element; first FE dt = " << solid->stable_time_step().dt;
    return s.str();
  }

  void AdaptiveSolver::start()
  {
    particles.start();
    if (parameters.tie_converted)
      for (unsigned int i = 0; i < n_scene_particles; ++i)
        untied.push_back(particles.data().id[i]);
    update_contact(0.0);
    initial_energy = account_energy();
    const auto &m  = solid->momentum();
    initial_momentum[0] = m.momentum[0];
    initial_momentum[1] = m.momentum[1];
    momentum_scale      = m.scale;
    const auto &p       = particles.data();
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        initial_momentum[0] += p.mass[i] * p.velocity[i][0];
        initial_momentum[1] += p.mass[i] * p.velocity[i][1];
        momentum_scale += p.mass[i] * (std::abs(p.velocity[i][0]) + std::abs(p.velocity[i][1]));
      }
    add_history_row(0.0);
  }

  double AdaptiveSolver::account_energy() const
  {
    const auto &e   = solid->energy();
    const auto  sph = particles.totals();
    return e.total() - e.converted + sph.energy + conversion_cost - contact_work;
  }

  base::TimeStep AdaptiveSolver::stable_time_step()
  {
    const base::TimeStep fe = solid->stable_time_step();
    if (particles.data().n_real == 0)
      return {fe.dt, "FE: " + fe.reason};
    const base::TimeStep sph = particles.stable_time_step();
    if (sph.dt < fe.dt)
      return {sph.dt, "SPH: " + sph.reason};
    return {fe.dt, "FE: " + fe.reason};
  }

  void AdaptiveSolver::update_contact(const double dt)
  {
    std::vector<fem::contact::Node>    nodes;
    std::vector<fem::contact::Segment> segments;
    solid->contact_surface(nodes, segments);
    if (!untied.empty())
      {
        std::vector<unsigned int> body_of_block;
        for (const auto &b : blocks)
          body_of_block.push_back(b.body);
        n_ties_made += tie_particles(nodes, segments, particles.data(), axisymmetric, untied, ties, body_of_block);
        untied.clear();
      }
    const fem::contact::Parameters cp{fem_parameters.fem.contact_stiffness, fem_parameters.fem.friction_coefficient,
                                      solid->initial_step()};
    // The contact radius of a particle at no less than its material's reference density.
    std::vector<double> reference_density;
    for (const auto &m : scene.materials)
      reference_density.push_back(m.reference_density);
    const ParticleContact contact =
      particle_contact(nodes, segments, particles.data(), axisymmetric, cp, dt, allowance, &ties, reference_density);
    n_ties_broken += contact.n_ties_broken;
    allowance               = contact.allowance;
    max_contacts            = std::max(max_contacts, contact.n_contacts);
    max_contact_penetration = std::max(max_contact_penetration, contact.max_penetration);
    particles.set_external_forces(contact.particle_force);
    solid->set_external_forces(contact.node_force);
    node_force = contact.node_force;
    particle_force.clear();
    const auto &p = particles.data();
    for (unsigned int i = 0; i < p.n_real; ++i)
      if (contact.particle_force[i][0] != 0.0 || contact.particle_force[i][1] != 0.0)
        particle_force.insert(particle_force.end(), {double(p.id[i]), contact.particle_force[i][0], contact.particle_force[i][1]});
  }

  void AdaptiveSolver::restore_contact_forces()
  {
    // The forces of the last evaluation (they act in the next first half kick), by id.
    std::map<unsigned int, Vector2> by_id;
    for (std::size_t k = 0; k + 2 < particle_force.size(); k += 3)
      by_id[static_cast<unsigned int>(particle_force[k])] = Vector2({particle_force[k + 1], particle_force[k + 2]});
    const auto &                p = particles.data();
    std::vector<sph::Vector<2>> f(p.n_real);
    for (unsigned int i = 0; i < p.n_real; ++i)
      if (const auto it = by_id.find(p.id[i]); it != by_id.end())
        f[i] = sph::Vector<2>({it->second[0], it->second[1]});
    particles.set_external_forces(f);
    solid->set_external_forces(node_force);
  }

  void AdaptiveSolver::advance(const run::Step &step)
  {
    // Velocity Verlet for both with the contact of t_{n+1}: kick (the forces of t_n) and
    // drift, the contact at the new positions, forces and kick.
    const bool any = particles.data().n_real > 0;
    solid->begin_step(step.dt);
    if (any)
      particles.begin_step(step.dt);
    update_contact(step.dt);
    solid->end_step();
    if (any)
      particles.end_step();
    contact_work += solid->external_work() + (any ? particles.time_integrator().external_work() : 0.0);

    // The elements the FE step converted become particles.
    if (!solid->converted().empty())
      {
        sph::ParticleData<2> fresh;
        ConversionBalance    moved;
        const unsigned int   n = parameters.particles_per_edge;
        for (const auto &e : solid->converted())
          {
            const unsigned int body     = blocks[e.body].body;
            const unsigned int material = scene.material_index(scene.bodies[body].material);
            moved += convert_element(e, n, axisymmetric, material, body, next_id, fresh);
            if (parameters.tie_converted)
              for (unsigned int k = 0; k < n * n; ++k)
                untied.push_back(next_id + k);
            next_id += n * n;
          }
        conversion_cost += moved.kinetic_cost();
        converted_at.resize(next_id - n_scene_particles, step.time);
        particles.add_particles(fresh);
        // The surface has changed (new faces, nodes without mass): the contact of the next
        // first half kick again, at the same positions, with the new particles (and their ties).
        update_contact(step.dt);
      }
    account();
    if (step.number % records.history_every == 0 || step.last)
      add_history_row(step.time);
  }

  void AdaptiveSolver::account()
  {
    worst_energy = std::max(worst_energy, energy_error_now());
    const auto &m = solid->momentum();
    const auto  t = particles.totals();
    const Vector2 sph_impulse = particles.time_integrator().wall_impulse();
    for (unsigned int d = axisymmetric ? 1 : 0; d < 2; ++d)
      worst_momentum = std::max(worst_momentum, std::abs(m.momentum[d] + t.momentum[d] - initial_momentum[d] -
                                                         m.impulse[d] - sph_impulse[d]) /
                                                  std::max(momentum_scale, 1e-300));
  }

  double AdaptiveSolver::energy_error_now() const
  {
    return std::abs(account_energy() - initial_energy) / std::max(std::abs(initial_energy), 1e-300);
  }

  void AdaptiveSolver::add_history_row(const double t)
  {
    const auto &e   = solid->energy();
    const auto  sph = particles.totals();
    history.insert(history.end(), {t, e.kinetic, e.internal, sph.energy, contact_work, conversion_cost,
                                   double(solid->n_converted()), energy_error_now()});
  }

  std::string AdaptiveSolver::check_state() const
  {
    const std::string p = particles.check_state();
    if (!p.empty())
      return p;
    const auto problem = solid->check_state();
    if (!problem.quantity.empty())
      {
        std::ostringstream s;
        s << problem.what << " (body '" << scene.bodies[blocks[problem.body].body].name << "') at x = ("
          << problem.x[0] << ", " << problem.x[1] << ") " << problem.quantity;
        return s.str();
      }
    if (!std::isfinite(account_energy()))
      return "the energy is not finite (NaN or Inf)";
    return "";
  }

  void AdaptiveSolver::inject_nan()
  {
    solid->inject_nan();
  }

  double AdaptiveSolver::energy_error() const
  {
    return worst_energy;
  }

  void AdaptiveSolver::write_snapshot(const double t, const bool)
  {
    const std::string cells = fem::mesh_text(solid->cell_pictures());
    const std::string parts = particles.snapshot_text("converted_at", [this](const unsigned int id) {
      return id < n_scene_particles ? -1.0 : converted_at[id - n_scene_particles];
    });
    mesh_series.write(t, cells);
    particle_series.write(t, parts);
  }

  void AdaptiveSolver::write_records() const
  {
    std::ostringstream csv;
    csv << "time,fe_kinetic_energy,fe_internal_energy,sph_energy,contact_work,conversion_cost,"
           "n_converted_elements,energy_error\n"
        << std::setprecision(12);
    for (std::size_t k = 0; k + 8 <= history.size(); k += 8)
      {
        for (unsigned int c = 0; c < 8; ++c)
          csv << (c ? "," : "") << history[k + c];
        csv << "\n";
      }
    base::write_file_atomically(records.directory + "/history.csv", csv.str());
  }

  std::vector<std::string> AdaptiveSolver::write_failed_state() const
  {
    base::write_file_atomically(records.directory + "/unstable_state.vtu", particles.snapshot_text());
    base::write_file_atomically(records.directory + "/unstable_mesh.vtu", fem::mesh_text(solid->cell_pictures()));
    return {"unstable_state.vtu", "unstable_mesh.vtu"};
  }

  std::string AdaptiveSolver::checkpoint_format() const
  {
    return "sphfem adaptive checkpoint 1";
  }

  void AdaptiveSolver::register_state(base::StateRegistry &registry)
  {
    particles.register_state(registry);
    fem::register_solid_state(registry, *solid, solid_state);
    registry.add("initial_energy", initial_energy);
    registry.add("initial_momentum_x", initial_momentum[0]);
    registry.add("initial_momentum_y", initial_momentum[1]);
    registry.add("momentum_scale", momentum_scale);
    registry.add("contact_work", contact_work);
    registry.add("conversion_cost", conversion_cost);
    registry.add("worst_energy", worst_energy);
    registry.add("worst_momentum", worst_momentum);
    registry.add("next_id", next_id);
    registry.add("max_contacts", max_contacts);
    registry.add("max_contact_penetration", max_contact_penetration);
    registry.add<std::vector<double>>(
      "particle_contact_allowance",
      [this]() {
        std::vector<double> v;
        for (const auto &[id, a] : allowance)
          v.insert(v.end(), {double(id), a});
        return v;
      },
      [this](const std::vector<double> &v) {
        allowance.clear();
        for (std::size_t k = 0; k + 1 < v.size(); k += 2)
          allowance.emplace(static_cast<unsigned int>(v[k]), v[k + 1]);
      });
    registry.add("converted_at", converted_at);
    registry.add<std::vector<double>>(
      "ties",
      [this]() {
        std::vector<double> v;
        for (const auto &[id, t] : ties)
          v.insert(v.end(), {double(id), double(t.cell), double(t.edge), t.xi});
        return v;
      },
      [this](const std::vector<double> &v) {
        ties.clear();
        for (std::size_t k = 0; k + 3 < v.size(); k += 4)
          ties.emplace(static_cast<unsigned int>(v[k]),
                       Tie{static_cast<unsigned long>(v[k + 1]), static_cast<unsigned long>(v[k + 2]), v[k + 3]});
      });
    registry.add("untied", untied);
    registry.add("n_ties_made", n_ties_made);
    registry.add("n_ties_broken", n_ties_broken);
    registry.add<std::vector<double>>(
      "contact_node_force",
      [this]() {
        std::vector<double> v;
        for (const auto &[id, f] : node_force)
          v.insert(v.end(), {double(id), f[0], f[1]});
        return v;
      },
      [this](const std::vector<double> &v) {
        node_force.clear();
        for (std::size_t k = 0; k + 2 < v.size(); k += 3)
          node_force.emplace_back(static_cast<unsigned long>(v[k]), Vector2({v[k + 1], v[k + 2]}));
      });
    registry.add("contact_particle_force", particle_force);
    registry.after_reading([this]() { restore_contact_forces(); });
    registry.add("history", history);
    particle_series.register_state(registry, "snapshot_times");
    mesh_series.register_state(registry, "mesh_times");
  }

  void AdaptiveSolver::add_to_checksum(base::Checksum &hash) const
  {
    particles.add_to_checksum(hash);
    const auto s = solid->state();
    hash.add(s.position);
    hash.add(s.velocity);
    hash.add(s.points);
  }

  void AdaptiveSolver::add_figures(base::Summary &summary, const run::Timings &timings) const
  {
    const auto & e   = solid->energy();
    const auto   sph = particles.totals();
    const double n_particles = particles.data().n_real, n_cells = solid->n_cells() - solid->n_converted();
    summary.set("n_particles", n_particles);
    summary.set("n_scene_particles", n_scene_particles);
    summary.set("n_cells", solid->n_cells());
    summary.set("n_live_cells", n_cells);
    summary.set("n_converted_elements", solid->n_converted());
    summary.set("fe_extra_substeps", double(solid->n_extra_substeps()));
    summary.set("fe_max_fast_cells", solid->max_fast_cells());
    summary.set("converted_mass", solid->converted_mass());
    summary.set("n_eroded_cells", solid->n_eroded());
    summary.set("particles_per_element_edge", parameters.particles_per_edge);
    summary.set("n_threads", base::n_threads());
    summary.set("n_ranks", 1);
    summary.set("step_seconds", timings.loop_wall / std::max(1u, timings.n_steps));
    summary.set("dt", particles.data().n_real > 0 ? std::min(solid->stable_time_step().dt, particles.stable_time_step().dt) :
                                                    solid->stable_time_step().dt);
    summary.set("fe_kinetic_energy", e.kinetic);
    summary.set("fe_internal_energy", e.internal);
    summary.set("fe_hourglass_work", e.hourglass);
    summary.set("fe_contact_energy", e.contact);
    summary.set("fe_converted_energy", e.converted);
    summary.set("sph_energy", sph.energy);
    summary.set("sph_mass", sph.mass);
    summary.set("particle_contact_work", contact_work);
    summary.set("conversion_cost", conversion_cost);
    summary.set("max_particle_contacts", max_contacts);
    summary.set("n_ties_made", n_ties_made);
    summary.set("n_ties_broken", n_ties_broken);
    summary.set("n_ties", ties.size());
    summary.set("max_particle_contact_penetration", max_contact_penetration);
    summary.set("initial_energy", initial_energy);
    summary.set("energy_error", worst_energy);
    summary.set("final_energy_error", energy_error_now());
    summary.set("momentum_error", worst_momentum);
  }

  analysis::Record AdaptiveSolver::record() const
  {
    analysis::Record record;
    analysis::ParticleSample sample = sph::penetration_sample(particles.data());
    fem::append_cell_samples(*solid, blocks, sample); // converted cells: their particles are in it
    record.particles = sample;
    return record;
  }
} // namespace sphfem::coupling
