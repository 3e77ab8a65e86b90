#include <sph/kernel.h>
#include <sph/particle_system.h>

#include <deal.II/base/mpi.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>

namespace sphfem::sph
{
  namespace
  {
    /// The SPH equation of state of every material (a linear-elastic one as the equivalent
    /// Mie-Gruneisen form: p = K (1 - rho0 / rho), the small-strain bulk response; the shear
    /// part is the elastic strength model of materials::strength_model()).
    std::vector<materials::EquationOfState> make_equations_of_state(const scene::Scene &scene)
    {
      std::vector<materials::EquationOfState> eos;
      for (const auto &m : scene.materials)
        if (m.equation_of_state == "ideal-gas")
          eos.emplace_back(materials::IdealGas{m.gamma});
        else if (m.equation_of_state == "linear-elastic")
          {
            double rho0 = 0.0;
            for (const auto &b : scene.bodies)
              if (b.material == m.name && rho0 == 0.0)
                rho0 = b.density;
            const double bulk = materials::elastic_constants(m).bulk_modulus();
            eos.emplace_back(materials::MieGruneisen{rho0 > 0.0 ? rho0 : 1.0,
                                                     std::sqrt(bulk / (rho0 > 0.0 ? rho0 : 1.0)),
                                                     0.0, 0.0});
          }
        else
          eos.emplace_back(materials::MieGruneisen{m.reference_density, m.bulk_sound_speed,
                                                   m.hugoniot_slope, m.grueneisen});
      return eos;
    }

    std::vector<materials::StrengthModel> strength_models(const scene::Scene &scene)
    {
      std::vector<materials::StrengthModel> strength;
      for (const auto &m : scene.materials)
        strength.push_back(materials::strength_model(m));
      return strength;
    }

    template <int dim>
    Domain<dim> make_domain(const scene::Scene &scene)
    {
      Domain<dim> domain;
      for (unsigned int d = 0; d < dim; ++d)
        {
          domain.lower[d]   = scene.domain.lower_corner[d];
          domain.upper[d]   = scene.domain.upper_corner[d];
          domain.type[d][0] = boundary_type_from_string(scene.domain.lower_boundary[d]);
          domain.type[d][1] = boundary_type_from_string(scene.domain.upper_boundary[d]);
        }
      return domain;
    }

    SchemeParameters scheme_of(const scene::Scene &scene, const Parameters &parameters)
    {
      SchemeParameters scheme = parameters.scheme.to_scheme();
      scheme.axisymmetric     = scene.dimension == 2 && scene.axisymmetric();
      return scheme;
    }

    template <int dim>
    std::vector<double> flatten(const std::vector<Vector<dim>> &v)
    {
      std::vector<double> out;
      out.reserve(v.size() * dim);
      for (const auto &x : v)
        for (unsigned int d = 0; d < dim; ++d)
          out.push_back(x[d]);
      return out;
    }
    template <int dim>
    std::vector<double> flatten(const std::vector<Matrix<dim>> &v)
    {
      std::vector<double> out;
      out.reserve(v.size() * dim * dim);
      for (const auto &m : v)
        for (unsigned int a = 0; a < dim; ++a)
          for (unsigned int b = 0; b < dim; ++b)
            out.push_back(m[a][b]);
      return out;
    }
    std::vector<double> flatten(const std::vector<materials::Deviator> &v)
    {
      std::vector<double> out;
      out.reserve(6 * v.size());
      for (const auto &s : v)
        out.insert(out.end(), {s.xx, s.yy, s.zz, s.xy, s.xz, s.yz});
      return out;
    }
    template <int dim>
    void unflatten(const std::vector<double> &in, std::vector<Vector<dim>> &v)
    {
      v.resize(in.size() / dim);
      for (std::size_t i = 0; i < v.size(); ++i)
        for (unsigned int d = 0; d < dim; ++d)
          v[i][d] = in[dim * i + d];
    }
    template <int dim>
    void unflatten(const std::vector<double> &in, std::vector<Matrix<dim>> &v)
    {
      v.resize(in.size() / (dim * dim));
      for (std::size_t i = 0; i < v.size(); ++i)
        for (unsigned int a = 0; a < dim; ++a)
          for (unsigned int b = 0; b < dim; ++b)
            v[i][a][b] = in[dim * dim * i + dim * a + b];
    }
    void unflatten(const std::vector<double> &in, std::vector<materials::Deviator> &v)
    {
      v.resize(in.size() / 6);
      for (std::size_t i = 0; i < v.size(); ++i)
        v[i] = {in[6 * i], in[6 * i + 1], in[6 * i + 2], in[6 * i + 3], in[6 * i + 4], in[6 * i + 5]};
    }

    /// Registers a vector of tensors (flattened row-major).
    template <typename T>
    void add_flattened(base::StateRegistry &registry, const std::string &name, std::vector<T> &v)
    {
      registry.add<std::vector<double>>(
        name, [&v]() { return flatten(v); }, [&v](const std::vector<double> &x) { unflatten(x, v); });
    }
    /// The real particles' indices in id order (the order of the records' sums: the same
    /// figures whatever the particles' numbering).
    template <int dim>
    std::vector<unsigned int> id_order(const ParticleData<dim> &p)
    {
      std::vector<unsigned int> order(p.n_real);
      std::iota(order.begin(), order.end(), 0u);
      std::sort(order.begin(), order.end(), [&](unsigned int a, unsigned int b) { return p.id[a] < p.id[b]; });
      return order;
    }

    /// Per particle for a checkpoint: its search position and smoothing length (zeros without a
    /// neighbour list), then its rates (KickDriftKick::rows_of()).
    template <int dim>
    std::vector<double> checkpoint_rows(const Rates<dim> &r, const unsigned int n, const bool has_reference,
                                        const std::vector<Vector<dim>> &x, const std::vector<double> &h)
    {
      const unsigned int  n_rates = KickDriftKick<dim>::row_width(r);
      const unsigned int  width   = dim + 1 + n_rates;
      const auto          rates   = KickDriftKick<dim>::rows_of(r, n);
      std::vector<double> rows(std::size_t(n) * width, 0.0);
      for (unsigned int i = 0; i < n; ++i)
        {
          double *row = rows.data() + std::size_t(i) * width;
          if (has_reference)
            {
              for (unsigned int d = 0; d < dim; ++d)
                row[d] = x[i][d];
              row[dim] = h[i];
            }
          std::copy(rates.begin() + std::size_t(i) * n_rates, rates.begin() + std::size_t(i + 1) * n_rates,
                    row + dim + 1);
        }
      return rows;
    }

    /// Registers one tensor.
    template <int dim>
    void add_vector(base::StateRegistry &registry, const std::string &name, Vector<dim> &x)
    {
      registry.add<std::vector<double>>(
        name, [&x]() { return std::vector<double>(x.begin_raw(), x.end_raw()); },
        [&x](const std::vector<double> &v) {
          for (unsigned int d = 0; d < dim && d < v.size(); ++d)
            x[d] = v[d];
        });
    }
  } // namespace

  template <int dim>
  ParticleSystem<dim>::ParticleSystem(const scene::Scene &                               scene,
                                      const Parameters &                                 parameters,
                                      const std::function<bool(const scene::Point3 &)> &keep)
    : scene(scene)
    , equations_of_state(make_equations_of_state(scene))
    , strength(strength_models(scene))
    , domain(make_domain<dim>(scene))
    , hydro(scheme_of(scene, parameters), equations_of_state, domain, strength)
    , integrator(hydro, domain)
  {
    hydro.set_bond_groups(scene.bond_groups());
    std::vector<bool> fixed;
    for (const auto &b : scene.bodies)
      fixed.push_back(b.fixed);
    integrator.set_fixed_bodies(fixed);

    const bool axisymmetric = dim == 2 && scene.axisymmetric();
    for (unsigned int b = 0; b < scene.bodies.size(); ++b)
      {
        const auto &       body     = scene.bodies[b];
        const unsigned int material = scene.material_index(body.material);
        // Plane: mass per unit length/area; r-z: per radian, rho r spacing^2. The hybrid's SPH
        // zone (a system restricted by `keep`) has always rounded its masses as (rho s) s, pure
        // SPH as rho (s s): one rounding apart, kept so that both continue bit for bit.
        const double mass = keep ? body.density * body.spacing * body.spacing :
                                   body.density * std::pow(body.spacing, dim);
        const double e    = equations_of_state[material].internal_energy(body.density, body.pressure);
        const double room = scene.materials[material].room_temperature;
        Vector<dim>  v;
        const scene::Point3 v0 = body.initial_velocity(dim); // turned with the body
        for (unsigned int d = 0; d < dim; ++d)
          v[d] = v0[d];
        // 2D: 'Velocity function' (x, y) overrides the constant velocity.
        std::unique_ptr<dealii::FunctionParser<2>> velocity_function;
        if (dim == 2 && !body.velocity_function.empty())
          velocity_function = scene::parse_vector_function(body.velocity_function, false);
        const double                           noise = parameters.position_noise[b];
        std::mt19937                           random(12345u + b);
        std::uniform_real_distribution<double> offset(-noise, noise);
        for (const auto &point : scene::fill_body(scene, b))
          {
            // The noise of every lattice point, kept or not: a particle of the hybrid's SPH
            // zone lies where the pure-SPH run has it.
            Vector<dim> x;
            for (unsigned int d = 0; d < dim; ++d)
              x[d] = point[d] + (noise > 0.0 ? offset(random) * body.spacing : 0.0);
            if (keep && !keep(point))
              continue;
            if (velocity_function)
              for (unsigned int d = 0; d < dim; ++d)
                v[d] = velocity_function->value(dealii::Point<2>(x[0], x[dim - 1]), d);
            particles.add(x, v, axisymmetric ? mass * x[0] : mass, body.density, e, material, b);
            particles.temperature.back() = room;
          }
      }
    n_of_scene = particles.n_real;

    // On MPI every rank keeps its share (of the hybrid's SPH zone too).
    if (dealii::Utilities::MPI::job_supports_mpi() &&
        dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) > 1)
      {
        mpi = std::make_unique<ParticleDistribution<dim>>(MPI_COMM_WORLD, domain,
                                                          parameters.scheme.rebalance_threshold);
        std::vector<double> none;
        try
          {
            mpi->distribute(particles, none, 0);
          }
        catch (const std::runtime_error &e)
          {
            // Every rank fails alike (the partition is collective): bad input, one line.
            throw base::InputError(scene.scene_file + ": Mode: Mode = " + scene.mode + " on " +
                                   std::to_string(mpi->n_ranks()) +
                                   " MPI ranks: the particles cannot be partitioned: " + e.what());
          }
        hydro.set_distribution(mpi.get());
      }
  }

  template <int dim>
  const ParticleData<dim> &ParticleSystem<dim>::all_particles() const
  {
    // In id order on one rank too: the analyses' sums come out the same on any number.
    if (!mpi)
      {
        gathered = particles;
        gathered.permute(id_order(particles));
        return gathered;
      }
    std::vector<double> none;
    gathered = mpi->gather(particles, {}, 0, none);
    return gathered;
  }

  template <int dim>
  std::array<double, 5> ParticleSystem<dim>::shepard(const Vector<dim> &x) const
  {
    std::array<double, 5> out{{0, 0, 0, 0, 0}};
    if constexpr (dim == 2)
      {
        std::vector<base::ExactSum> sums = shepard_sums(particles, x);
        if (mpi)
          mpi->sum(sums);
        const double w = sums[5].value();
        if (w > 0.0)
          for (unsigned int k = 0; k < 5; ++k)
            out[k] = sums[k].value() / w;
      }
    else
      (void)x;
    return out;
  }

  template <int dim>
  std::string ParticleSystem<dim>::check_state() const
  {
    const auto &p      = particles;
    double      extent = 0;
    for (unsigned int d = 0; d < dim; ++d)
      extent = std::max(extent, domain.upper[d] - domain.lower[d]);
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        std::string what;
        bool        finite = std::isfinite(p.density[i]) && std::isfinite(p.internal_energy[i]);
        for (unsigned int d = 0; d < dim; ++d)
          finite = finite && std::isfinite(p.position[i][d]) && std::isfinite(p.velocity[i][d]);
        if (!finite)
          what = "a non-finite value (NaN or Inf)";
        else if (!(p.density[i] > 0.0))
          what = "density " + std::to_string(p.density[i]) + " <= 0";
        else if (scene.materials[p.material[i]].equation_of_state == "ideal-gas" &&
                 p.internal_energy[i] < 0.0)
          what = "internal energy " + std::to_string(p.internal_energy[i]) + " < 0";
        else
          for (unsigned int d = 0; d < dim; ++d)
            if (p.position[i][d] < domain.lower[d] - 10.0 * extent ||
                p.position[i][d] > domain.upper[d] + 10.0 * extent)
              what = "escaped far outside the domain";
        if (!what.empty())
          {
            std::ostringstream s;
            s << "particle " << p.id[i] << " (body '" << scene.bodies[p.body[i]].name
              << "') at x = (" << p.position[i] << ") has " << what;
            return mpi ? mpi->first(s.str(), true) : s.str();
          }
      }
    return mpi ? mpi->first("", false) : "";
  }

  template <int dim>
  void ParticleSystem<dim>::inject_nan()
  {
    if (!mpi || mpi->this_rank() == 0)
      particles.density[particles.n_real / 2] = std::nan("");
  }

  template <int dim>
  Totals<dim> ParticleSystem<dim>::totals() const
  {
    // Exact sums: the same totals for any numbering of the particles and number of ranks.
    const auto &               p = particles;
    std::vector<base::ExactSum> sums(3 + dim); // mass, energy, momentum scale, momentum
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        sums[0] += p.mass[i];
        sums[1] += p.mass[i] * (p.internal_energy[i] + 0.5 * p.velocity[i].norm_square());
        sums[2] += p.mass[i] * p.velocity[i].norm();
        for (unsigned int d = 0; d < dim; ++d)
          sums[3 + d] += p.mass[i] * p.velocity[i][d];
      }
    if (mpi)
      mpi->sum(sums);
    Totals<dim> t;
    t.mass           = sums[0].value();
    t.energy         = sums[1].value();
    t.momentum_scale = sums[2].value();
    for (unsigned int d = 0; d < dim; ++d)
      t.momentum[d] = sums[3 + d].value();
    return t;
  }

  template <int dim>
  std::string ParticleSystem<dim>::snapshot_text() const
  {
    return snapshot_text("", {});
  }

  template <int dim>
  std::string ParticleSystem<dim>::snapshot_text(const std::string &field,
                                                 const std::function<double(unsigned int)> &value) const
  {
    const auto &        p = all_particles();
    const unsigned int  n = p.n_real;
    std::vector<double> xyz(3 * n, 0.0);
    base::PointField    rho{"density", 1, {}}, pres{"pressure", 1, {}}, e{"internal_energy", 1, {}},
      h{"smoothing_length", 1, {}}, m{"mass", 1, {}}, id{"id", 1, {}}, body{"body", 1, {}},
      vel{"velocity", 3, std::vector<double>(3 * n, 0.0)}, sxx{"deviator_xx", 1, {}},
      eps{"plastic_strain", 1, {}}, vm{"von_mises", 1, {}}, temp{"temperature", 1, {}},
      dmg{"damage", 1, {}}, fail{"failed", 1, {}};
    for (unsigned int i = 0; i < n; ++i)
      {
        for (unsigned int d = 0; d < dim; ++d)
          {
            xyz[3 * i + d]        = p.position[i][d];
            vel.values[3 * i + d] = p.velocity[i][d];
          }
        rho.values.push_back(p.density[i]);
        pres.values.push_back(p.pressure[i]);
        e.values.push_back(p.internal_energy[i]);
        h.values.push_back(p.smoothing_length[i]);
        m.values.push_back(p.mass[i]);
        id.values.push_back(p.id[i]);
        body.values.push_back(p.body[i]);
        sxx.values.push_back(p.deviator[i].xx);
        eps.values.push_back(p.plastic_strain[i]);
        vm.values.push_back(p.deviator[i].von_mises());
        temp.values.push_back(p.temperature[i]);
        dmg.values.push_back(p.damage[i]);
        fail.values.push_back(p.failed[i]);
      }
    std::vector<base::PointField> fields{rho, pres, e, vel, h, m, id, body, sxx, eps, vm, temp, dmg, fail};
    if (value)
      {
        base::PointField extra{field, 1, {}};
        for (unsigned int i = 0; i < n; ++i)
          extra.values.push_back(value(p.id[i]));
        fields.push_back(extra);
      }
    return base::vtu_points(xyz, fields);
  }

  template <int dim>
  void ParticleSystem<dim>::add_distribution_figures(base::Summary &summary) const
  {
    if (!mpi)
      return;
    const auto &stats = mpi->statistics();
    summary.set("n_halo_particles", global_sum(double(mpi->n_halo())));
    summary.set("max_halo_particles_per_rank", global_max(double(mpi->n_halo())));
    summary.set("halo_bytes_per_evaluation", global_sum(stats.halo_bytes));
    summary.set("max_particles_per_rank", global_max(double(particles.n_real)));
    summary.set("min_particles_per_rank", global_min(double(particles.n_real)));
    summary.set("n_migrated_particles", static_cast<double>(stats.n_migrated));
    summary.set("n_repartitions", static_cast<double>(stats.n_repartitions));
    summary.set("largest_load_imbalance", stats.largest_imbalance);
  }

  template <int dim>
  analysis::Profile ParticleSystem<dim>::profile() const
  {
    const auto &      p = all_particles();
    analysis::Profile profile;
    profile.bin_width = dim == 1 ? 0.0 : 2.0 * scene.max_spacing();
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        profile.x.push_back(p.position[i][0]);
        profile.density.push_back(p.density[i]);
        profile.velocity.push_back(p.velocity[i][0]);
        profile.pressure.push_back(p.pressure[i]);
        profile.stress_xx.push_back(p.pressure[i] - p.deviator[i].xx);
        profile.volume.push_back(p.mass[i] / p.density[i]);
      }
    return profile;
  }

  template <int dim>
  void ParticleSystem<dim>::register_state(base::StateRegistry &r)
  {
    // The checkpoint holds a copy of all particles in id order (gather_for_checkpoint()), so
    // that a run continues on any number of ranks and in any numbering.
    auto &p = stored;
    r.add("particles/n_real", p.n_real);
    add_flattened(r, "particles/position", p.position);
    add_flattened(r, "particles/velocity", p.velocity);
    r.add("particles/density", p.density);
    r.add("particles/internal_energy", p.internal_energy);
    add_flattened(r, "particles/deviator", p.deviator);
    r.add("particles/plastic_strain", p.plastic_strain);
    r.add("particles/temperature", p.temperature);
    r.add("particles/damage", p.damage);
    r.add<std::vector<unsigned int>>(
      "particles/failed", [&p]() { return std::vector<unsigned int>(p.failed.begin(), p.failed.end()); },
      [&p](const std::vector<unsigned int> &f) { p.failed.assign(f.begin(), f.end()); });
    r.add("particles/mass", p.mass);
    r.add("particles/material", p.material);
    r.add("particles/body", p.body);
    r.add("particles/id", p.id);
    r.add("particles/smoothing_length", p.smoothing_length);
    r.add("particles/pressure", p.pressure);
    r.add("particles/sound_speed", p.sound_speed);
    r.add("particles/volume", p.volume);

    // The integrator's state: its rates, impulses and step count.
    r.before_writing([this]() { gather_for_checkpoint(); });
    auto &rates = saved.rates;
    r.add("integrator_steps", saved.n_steps);
    add_vector<dim>(r, "wall_impulse", saved.wall_impulse);
    add_vector<dim>(r, "axis_impulse", saved.axis_impulse);
    add_flattened(r, "rates/force", rates.force);
    r.add("rates/work", rates.work);
    r.add("rates/density_rate", rates.density_rate);
    r.add("rates/energy_rate", rates.energy_rate);
    add_flattened(r, "rates/velocity_gradient", rates.velocity_gradient);
    r.add("rates/hoop_strain_rate", rates.hoop_strain_rate);
    add_vector<dim>(r, "rates/wall_force", rates.wall_force);
    add_vector<dim>(r, "rates/axis_force", rates.axis_force);
    // The neighbour list (sph/riemann_hydro.h): searched again where it was searched.
    r.add<unsigned int>(
      "neighbours/exists", [this]() { return hydro.neighbour_list_exists() ? 1u : 0u; },
      [this](const unsigned int v) { hydro.neighbour_list_exists() = v != 0; });
    add_flattened(r, "neighbours/reference_position", stored_reference_position);
    r.add("neighbours/reference_smoothing_length", stored_reference_h);
    r.after_reading([this]() { scatter_from_checkpoint(); });
  }

  template <int dim>
  void ParticleSystem<dim>::gather_for_checkpoint()
  {
    saved                  = integrator.state();
    const unsigned int n   = particles.n_real;
    const auto &       ref = hydro.neighbour_reference_position();
    const auto &       rh  = hydro.neighbour_reference_smoothing_length();
    const bool         has_reference = hydro.neighbour_list_exists();
    AssertThrow(!has_reference || (ref.size() >= n && rh.size() >= n), dealii::ExcInternalError());
    const unsigned int  width = dim + 1 + KickDriftKick<dim>::row_width(saved.rates);
    std::vector<double> rows  = checkpoint_rows(saved.rates, n, has_reference, ref, rh);
    std::vector<double> sorted_rows;
    if (mpi)
      stored = mpi->gather(particles, rows, width, sorted_rows);
    else
      {
        const auto order = id_order(particles);
        stored           = particles;
        stored.permute(order);
        sorted_rows.resize(rows.size());
        for (unsigned int k = 0; k < n; ++k)
          std::copy(rows.begin() + std::size_t(order[k]) * width,
                    rows.begin() + std::size_t(order[k] + 1) * width,
                    sorted_rows.begin() + std::size_t(k) * width);
      }
    const unsigned int n_all = stored.n_real;
    stored_reference_position.assign(n_all, Vector<dim>());
    stored_reference_h.assign(n_all, 0.0);
    for (unsigned int i = 0; i < n_all; ++i)
      {
        for (unsigned int d = 0; d < dim; ++d)
          stored_reference_position[i][d] = sorted_rows[std::size_t(i) * width + d];
        stored_reference_h[i] = sorted_rows[std::size_t(i) * width + dim];
      }
    if (!has_reference)
      {
        stored_reference_position.clear();
        stored_reference_h.clear();
      }
    else
      // The interface particles' (the hybrid's, on one rank) after the real ones.
      for (std::size_t k = n; k < ref.size(); ++k)
        {
          stored_reference_position.push_back(ref[k]);
          stored_reference_h.push_back(rh[k]);
        }
    KickDriftKick<dim>::from_rows(saved.rates, sorted_rows, width, dim + 1);
  }

  template <int dim>
  void ParticleSystem<dim>::add_particles(const ParticleData<dim> &fresh)
  {
    if (mpi)
      throw std::runtime_error("particles made during a run (conversion) are not distributed on MPI yet: run on one rank");
    if (fresh.n_real == 0)
      return;
    AssertThrow(particles.size() == particles.n_real, dealii::ExcInternalError()); // no ghosts between steps
    for (unsigned int i = 0; i < fresh.n_real; ++i)
      {
        particles.add(fresh.position[i], fresh.velocity[i], fresh.mass[i], fresh.density[i],
                      fresh.internal_energy[i], fresh.material[i], fresh.body[i]);
        particles.id.back()             = fresh.id[i];
        particles.deviator.back()       = fresh.deviator[i];
        particles.plastic_strain.back() = fresh.plastic_strain[i];
        particles.temperature.back()    = fresh.temperature[i];
        particles.damage.back()         = fresh.damage[i];
        particles.failed.back()         = fresh.failed[i];
      }
    integrator.extend_external_forces(particles.n_real);
    integrator.initialize(particles);
  }

  template <int dim>
  void ParticleSystem<dim>::scatter_from_checkpoint()
  {
    const unsigned int n = stored.n_real;
    if (growing ? n < n_of_scene : n != n_of_scene)
      throw std::runtime_error("the checkpoint has " + std::to_string(n) + " particles, the scene " +
                               std::to_string(n_of_scene));
    if (stored.position.size() != n || stored.density.size() != n || stored.id.size() != n ||
        saved.rates.force.size() != n || saved.rates.work.size() != n ||
        saved.rates.density_rate.size() != n || saved.rates.energy_rate.size() != n ||
        (!saved.rates.velocity_gradient.empty() && saved.rates.velocity_gradient.size() != n) ||
        (!saved.rates.hoop_strain_rate.empty() && saved.rates.hoop_strain_rate.size() != n))
      throw std::runtime_error("inconsistent array sizes");
    const bool has_reference = hydro.neighbour_list_exists();
    if (has_reference && (stored_reference_position.size() < n ||
                          stored_reference_h.size() != stored_reference_position.size()))
      throw std::runtime_error("inconsistent array sizes of the neighbour list");
    const unsigned int  width = dim + 1 + KickDriftKick<dim>::row_width(saved.rates);
    std::vector<double> rows =
      checkpoint_rows(saved.rates, n, has_reference, stored_reference_position, stored_reference_h);
    stored.n_real = n;
    if (mpi)
      mpi->distribute(stored, rows, width);
    particles = std::move(stored);
    stored    = ParticleData<dim>();
    KickDriftKick<dim>::from_rows(saved.rates, rows, width, dim + 1);
    auto &ref = hydro.neighbour_reference_position();
    auto &rh  = hydro.neighbour_reference_smoothing_length();
    ref.clear();
    rh.clear();
    if (has_reference)
      {
        for (unsigned int i = 0; i < particles.n_real; ++i)
          {
            Vector<dim> x;
            for (unsigned int d = 0; d < dim; ++d)
              x[d] = rows[std::size_t(i) * width + d];
            ref.push_back(x);
            rh.push_back(rows[std::size_t(i) * width + dim]);
          }
        for (std::size_t k = n; k < stored_reference_position.size(); ++k)
          {
            ref.push_back(stored_reference_position[k]);
            rh.push_back(stored_reference_h[k]);
          }
      }
    stored_reference_position.clear();
    stored_reference_h.clear();
    integrator.restore(saved);
    hydro.restore_neighbour_list(particles);
  }

  template <int dim>
  void ParticleSystem<dim>::add_to_checksum(base::Checksum &hash) const
  {
    const auto &p = all_particles();
    for (const unsigned int i : id_order(p))
      {
        for (unsigned int d = 0; d < dim; ++d)
          {
            hash.add(p.position[i][d]);
            hash.add(p.velocity[i][d]);
          }
        for (const double x : {p.density[i], p.internal_energy[i], p.deviator[i].xx, p.deviator[i].yy,
                               p.deviator[i].zz, p.deviator[i].xy, p.plastic_strain[i],
                               p.temperature[i], p.damage[i], double(p.failed[i])})
          hash.add(x);
        if constexpr (dim == 3)
          {
            hash.add(p.deviator[i].xz);
            hash.add(p.deviator[i].yz);
          }
      }
  }

  analysis::ParticleSample penetration_sample(const ParticleData<2> &particles)
  {
    analysis::ParticleSample sample;
    for (unsigned int i = 0; i < particles.n_real; ++i)
      {
        sample.r.push_back(particles.position[i][0]);
        sample.z.push_back(particles.position[i][1]);
        sample.v_r.push_back(particles.velocity[i][0]);
        sample.v_z.push_back(particles.velocity[i][1]);
        sample.mass.push_back(particles.mass[i]);
        sample.body.push_back(particles.body[i]);
      }
    return sample;
  }

  analysis::ParticleSample penetration_sample(const ParticleData<3> &particles)
  {
    analysis::ParticleSample sample;
    for (unsigned int i = 0; i < particles.n_real; ++i)
      {
        const auto &x = particles.position[i];
        const auto &v = particles.velocity[i];
        const double r = std::hypot(x[0], x[1]);
        sample.r.push_back(r);
        sample.z.push_back(x[2]);
        sample.v_r.push_back(r > 0.0 ? (x[0] * v[0] + x[1] * v[1]) / r : 0.0);
        sample.v_z.push_back(v[2]);
        sample.mass.push_back(particles.mass[i]);
        sample.body.push_back(particles.body[i]);
        sample.position.push_back({x[0], x[1], x[2]});
        sample.velocity.push_back({v[0], v[1], v[2]});
      }
    return sample;
  }

  std::vector<base::ExactSum> shepard_sums(const ParticleData<2> &p, const Vector<2> &x)
  {
    std::vector<base::ExactSum> sums(6);
    for (unsigned int i = 0; i < p.n_real; ++i)
      {
        const double w = CubicSpline<2>::value((p.position[i] - x).norm(), p.smoothing_length[i]);
        if (w <= 0.0)
          continue;
        sums[5] += w;
        sums[0] += w * p.velocity[i][0];
        sums[1] += w * p.velocity[i][1];
        sums[2] += w * (p.deviator[i].xx - p.pressure[i]);
        sums[3] += w * (p.deviator[i].yy - p.pressure[i]);
        sums[4] += w * p.deviator[i].xy;
      }
    return sums;
  }

  std::array<double, 5> shepard_sample(const ParticleData<2> &p, const Vector<2> &x)
  {
    const std::vector<base::ExactSum> sums = shepard_sums(p, x);
    std::array<double, 5>             out{{0, 0, 0, 0, 0}};
    const double                      w    = sums[5].value();
    if (w > 0.0)
      for (unsigned int k = 0; k < 5; ++k)
        out[k] = sums[k].value() / w;
    return out;
  }

  template class ParticleSystem<1>;
  template class ParticleSystem<2>;
  template class ParticleSystem<3>;
} // namespace sphfem::sph
