#include <base/parallel.h>
#include <sph/solver.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace sphfem::sph
{
  template <int dim>
  Solver<dim>::Solver(const scene::Scene &scene, const Parameters &parameters,
                      const run::RecordSettings &records)
    : scene(scene)
    , parameters(parameters)
    , records(records)
    , system(scene, parameters)
    , snapshots(records.directory, "particles")
    , n_history_columns(6 + dim * scene.bodies.size())
  {
    if (dim == 2 && !records.gauge_points.empty())
      gauges.samples.resize(records.gauge_points.size());
  }

  template <int dim>
  std::string Solver<dim>::scheme() const
  {
    return parameters.scheme.describe();
  }

  template <int dim>
  void Solver<dim>::start()
  {
    system.start();
    initial = system.totals();
    add_history_row(0.0, 0);
    sample_gauges(0.0);
  }

  template <int dim>
  base::TimeStep Solver<dim>::stable_time_step()
  {
    return system.stable_time_step();
  }

  template <int dim>
  void Solver<dim>::advance(const run::Step &step)
  {
    system.step(step.dt);
    if (step.number % records.history_every == 0 || step.last)
      add_history_row(step.time, step.number);
    sample_gauges(step.time);
  }

  template <int dim>
  std::string Solver<dim>::check_state() const
  {
    return system.check_state();
  }

  template <int dim>
  void Solver<dim>::inject_nan()
  {
    system.inject_nan();
  }

  template <int dim>
  double Solver<dim>::energy_error() const
  {
    // On MPI the value of the last history row: the progress line asks on the first rank
    // only, and the totals are collective.
    if (system.distribution())
      return history.empty() ? 0.0 : history[history.size() - n_history_columns + 5];
    return std::abs(system.totals().energy - initial.energy) / std::abs(initial.energy);
  }

  template <int dim>
  void Solver<dim>::add_history_row(const double t, const unsigned int step)
  {
    const auto &                  p = system.data();
    const unsigned int            n_bodies = scene.bodies.size();
    // Exact sums (the same for any numbering and number of ranks).
    std::vector<base::ExactSum> sums(2 + n_bodies * (1 + dim)); // kinetic, internal, masses, momenta
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        sums[0] += 0.5 * p.mass[i] * p.velocity[i].norm_square();
        sums[1] += p.mass[i] * p.internal_energy[i];
        sums[2 + p.body[i]] += p.mass[i];
        for (unsigned int d = 0; d < dim; ++d)
          sums[2 + n_bodies + dim * p.body[i] + d] += p.mass[i] * p.velocity[i][d];
      }
    if (const auto *mpi = system.distribution())
      mpi->sum(sums);
    const double             kinetic = sums[0].value(), internal = sums[1].value();
    std::vector<double>      mass(n_bodies);
    std::vector<Vector<dim>> momentum(n_bodies);
    for (unsigned int b = 0; b < n_bodies; ++b)
      {
        mass[b] = sums[2 + b].value();
        for (unsigned int d = 0; d < dim; ++d)
          momentum[b][d] = sums[2 + n_bodies + dim * b + d].value();
      }
    history.insert(history.end(),
                   {t, static_cast<double>(step), kinetic, internal, kinetic + internal,
                    std::abs(kinetic + internal - initial.energy) / std::abs(initial.energy)});
    for (unsigned int b = 0; b < n_bodies; ++b)
      for (unsigned int d = 0; d < dim; ++d)
        history.push_back(mass[b] > 0.0 ? momentum[b][d] / mass[b] : 0.0);
  }

  template <int dim>
  void Solver<dim>::sample_gauges(const double t)
  {
    if constexpr (dim == 2)
      {
        if (gauges.samples.empty())
          return;
        gauges.time.push_back(t);
        for (unsigned int g = 0; g < gauges.samples.size(); ++g)
          {
            const auto &x = records.gauge_points[g];
            const auto  a = system.shepard(Vector<dim>({x[0], x[1]}));
            gauges.samples[g].insert(gauges.samples[g].end(), a.begin(), a.end());
          }
      }
    else
      (void)t;
  }

  template <int dim>
  void Solver<dim>::write_snapshot(const double t, const bool)
  {
    const std::string text = system.snapshot_text(); // collective on MPI
    if (is_root())
      snapshots.write(t, text);
  }

  template <int dim>
  bool Solver<dim>::is_root() const
  {
    return !system.distribution() || system.distribution()->this_rank() == 0;
  }

  template <int dim>
  void Solver<dim>::write_records() const
  {
    if (!is_root())
      return;
    std::ostringstream csv;
    csv << "time,step,kinetic_energy,internal_energy,total_energy,energy_error";
    for (const auto &b : scene.bodies)
      for (unsigned int d = 0; d < dim; ++d)
        csv << ",velocity_" << b.name << "_" << "xyz"[d];
    csv << "\n" << std::setprecision(12);
    for (std::size_t k = 0; k < history.size(); k += n_history_columns)
      {
        for (unsigned int c = 0; c < n_history_columns; ++c)
          csv << (c ? "," : "") << history[k + c];
        csv << "\n";
      }
    base::write_file_atomically(records.directory + "/history.csv", csv.str());
    if (!gauges.time.empty())
      analysis::write_gauges(records.directory, gauges);
  }

  template <int dim>
  std::vector<std::string> Solver<dim>::write_failed_state() const
  {
    const std::string text = system.snapshot_text(); // collective on MPI
    if (is_root())
      base::write_file_atomically(records.directory + "/unstable_state.vtu", text);
    return {"unstable_state.vtu"};
  }

  template <int dim>
  std::string Solver<dim>::checkpoint_format() const
  {
    return "sphfem SPH checkpoint 2"; // 2: with the neighbour list's search positions
  }

  template <int dim>
  void Solver<dim>::register_state(base::StateRegistry &registry)
  {
    system.register_state(registry);
    registry.add("initial_mass", initial.mass);
    registry.add("initial_energy", initial.energy);
    registry.add("initial_momentum_scale", initial.momentum_scale);
    registry.add<std::vector<double>>(
      "initial_momentum",
      [this]() { return std::vector<double>(initial.momentum.begin_raw(), initial.momentum.end_raw()); },
      [this](const std::vector<double> &v) {
        for (unsigned int d = 0; d < dim && d < v.size(); ++d)
          initial.momentum[d] = v[d];
      });
    snapshots.register_state(registry, "snapshot_times");
    registry.add("history", history);
    registry.add("gauges/time", gauges.time);
    for (unsigned int g = 0; g < gauges.samples.size(); ++g)
      registry.add("gauges/samples_" + std::to_string(g), gauges.samples[g]);
  }

  template <int dim>
  void Solver<dim>::add_to_checksum(base::Checksum &hash) const
  {
    system.add_to_checksum(hash);
  }

  template <int dim>
  void Solver<dim>::add_figures(base::Summary &summary, const run::Timings &timings) const
  {
    const auto &      p     = system.data();
    const auto &      hydro = system.physics();
    const Totals<dim> final = system.totals();
    const double      n_particles = system.global_sum(p.n_real);
    const double      steps = n_particles * timings.n_steps;
    const unsigned int n_ranks = system.n_ranks();
    summary.set("n_particles", n_particles);
    summary.set("n_pairs", system.global_sum(static_cast<double>(hydro.n_pairs())));
    // Verlet lists made by this process (a continued run counts from its restart).
    summary.set("n_neighbour_searches", static_cast<double>(hydro.n_neighbour_searches()));
    const double d_min = system.global_min(hydro.min_pair_distance());
    summary.set("min_pair_distance", std::isfinite(d_min) ? d_min : 0.0);
    summary.set("min_pair_distance_per_spacing",
                std::isfinite(d_min) ? d_min / scene.min_spacing() : 0.0);
    summary.set("n_threads", base::n_threads());
    summary.set("n_ranks", n_ranks);
    summary.set("particle_steps_per_s", steps / timings.wall);
    summary.set("particle_steps_per_s_per_core", steps / timings.wall / (base::n_threads() * n_ranks));
    system.add_distribution_figures(summary);
    summary.set("mass_error", std::abs(final.mass - initial.mass) / initial.mass);
    // In r-z only the axial momentum is conserved; the axis images' axial impulse counts as
    // error (it is the flux the discretisation lets through r = 0).
    const Vector<dim> impulse = system.time_integrator().wall_impulse(); // all ranks' (the rates')
    Vector<dim> change = final.momentum - initial.momentum - impulse;
    if (dim == 2 && scene.axisymmetric())
      change[0] = 0.0;
    // Across a symmetry plane the momentum normal to it is the mirrored part's to exchange.
    for (unsigned int d = 0; d < dim; ++d)
      if (scene.domain.lower_boundary[d] == "symmetry" || scene.domain.upper_boundary[d] == "symmetry")
        change[d] = 0.0;
    summary.set("momentum_error", change.norm() / std::max({initial.momentum_scale,
                                                             final.momentum_scale, 1e-300}));
    summary.set("energy_error", std::abs(final.energy - initial.energy) / std::abs(initial.energy));
    if (hydro.has_strength())
      {
        double n_failed = 0, max_plastic_strain = 0, max_temperature = 0;
        for (unsigned int i = 0; i < p.n_real; ++i)
          {
            n_failed += p.failed[i];
            max_plastic_strain = std::max(max_plastic_strain, p.plastic_strain[i]);
            max_temperature    = std::max(max_temperature, p.temperature[i]);
          }
        n_failed           = system.global_sum(n_failed);
        max_plastic_strain = system.global_max(max_plastic_strain);
        max_temperature    = system.global_max(max_temperature);
        summary.set("n_failed", n_failed);
        summary.set("max_plastic_strain", max_plastic_strain);
        summary.set("max_temperature", max_temperature);
      }
  }

  template <int dim>
  analysis::Record Solver<dim>::record() const
  {
    analysis::Record record;
    record.profile = system.profile();
    if constexpr (dim >= 2)
      record.particles = penetration_sample(system.all_particles());
    if (!gauges.samples.empty())
      record.gauges = gauges;
    return record;
  }

  template class Solver<1>;
  template class Solver<2>;
  template class Solver<3>;
} // namespace sphfem::sph
