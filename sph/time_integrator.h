#pragma once
/**
 * @file sph/time_integrator.h
 * Second-order kick-drift-kick (velocity Verlet with a predicted evaluation state), one rate
 * evaluation per step:
 *
 *   v^{1/2} = v^n + dt/2 a^n                     (half kick)
 *   x^{n+1} = x^n + dt v^{1/2}                   (drift)
 *   evaluate a^{n+1} at x^{n+1} with v, rho, e predicted to t^{n+1} from the old rates
 *   v^{n+1} = v^{1/2} + dt/2 a^{n+1}             (half kick)
 *
 * Density takes the Padé update of Parshikov (2002), rho <- rho (2 + tau)/(2 - tau),
 * tau = (drho/dt) dt / rho, which stays positive for |tau| < 2. Internal energy is updated in each
 * kick as m_i de_i = -dt_k (vbar_i . F_i - Q_i), vbar the mean of the velocities before and after
 * that kick: the kinetic energy a kick adds is exactly what the internal energy loses, so total
 * energy is conserved to round-off (see sph/riemann_hydro.h).
 */
#include <base/parallel.h>
#include <sph/boundaries.h>
#include <sph/riemann_hydro.h>

namespace sphfem::sph
{
  template <int dim>
  class KickDriftKick
  {
  public:
    KickDriftKick(RiemannHydro<dim> &hydro, const Domain<dim> &domain)
      : hydro(hydro)
      , boundaries(domain)
    {}

    /// Bodies whose particles are held at rest (a clamp): they neither move nor accelerate,
    /// but their density, energy and stress evolve with their neighbours'.
    void set_fixed_bodies(const std::vector<bool> &fixed)
    {
      fixed_body = fixed;
    }

    /// External forces on the real particles for the next steps (empty: none): they act in
    /// both half kicks and in the evaluation's prediction, as the particles' own forces; their
    /// work goes to the kinetic energy only (external_work()). A reorder permutes them.
    void set_external_forces(std::vector<Vector<dim>> forces)
    {
      external = std::move(forces);
    }
    /// Zero external forces for particles appended since they were set.
    void extend_external_forces(const unsigned int n)
    {
      if (!external.empty())
        external.resize(n, Vector<dim>());
    }
    /// The external forces' work in the last step (sum over the particles of dt/2 vbar . f in
    /// each half kick, vbar the mean velocity of the kick: exactly the kinetic energy they gave).
    double external_work() const
    {
      return step_external_work;
    }

    /// Evaluates the rates of the initial state.
    void initialize(ParticleData<dim> &particles)
    {
      hydro.compute_rates(particles, rates);
    }

    TimeStep stable_time_step(const ParticleData<dim> &particles) const
    {
      return hydro.stable_time_step(particles, rates);
    }

    void step(ParticleData<dim> &particles, const double dt)
    {
      begin(particles, dt);
      finish(particles);
    }

    /// The step in two halves (step() is both), for a coupling whose forces depend on the
    /// positions at t_{n+1}: the first half kick (with the external forces of t_n) and the
    /// drift; then, after set_external_forces() with those of t_{n+1}, the evaluation and the
    /// second half kick.
    void begin(ParticleData<dim> &particles, const double dt)
    {
      const unsigned int n = particles.n_real;
      step_dt              = dt;
      step_external_work   = 0.0;
      AssertThrow(external.empty() || external.size() == n,
                  dealii::ExcMessage("external forces for another number of particles"));
      external_power.resize(external.size());
      kick(particles, 0.5 * dt);
      base::parallel_for(n, [&](const unsigned int i) { particles.position[i] += dt * particles.velocity[i]; }, 4096);
      hold(particles);
      {
        // The walls' reflections: their momentum (exact sums, over the ranks on MPI).
        std::vector<base::ExactSum> reflected = boundaries.enforce(particles);
        if (hydro.get_distribution())
          hydro.get_distribution()->sum(reflected);
        for (unsigned int d = 0; d < dim; ++d)
          impulse[d] += reflected[d].value();
      }
      boundaries.wrap(particles);
    }

    void finish(ParticleData<dim> &particles)
    {
      const unsigned int n  = particles.n_real;
      const double       dt = step_dt;
      AssertThrow(external.empty() || external.size() == n,
                  dealii::ExcMessage("external forces for another number of particles"));
      external_power.resize(external.size());

      // Predict v, rho, e to the end of the step for the evaluation; keep the half-step values.
      v_half   = particles.velocity;
      rho_half = particles.density;
      e_half   = particles.internal_energy;
      if (hydro.has_strength())
        s_half = particles.deviator;
      base::parallel_for(n, [&](const unsigned int i) {
          particles.velocity[i] += (0.5 * dt / particles.mass[i]) * rates.force[i];
          if (!external.empty())
            particles.velocity[i] += (0.5 * dt / particles.mass[i]) * external[i];
          particles.density[i] = pade(particles.density[i], rates.density_rate[i], 0.5 * dt);
          particles.internal_energy[i] += 0.5 * dt * rates.energy_rate[i];
        }, 2048);
      hold(particles);
      if (hydro.has_strength())
        {
          advance_deviators(particles, 0.5 * dt);
          return_map(particles, false);
        }
      hydro.compute_rates(particles, rates);
      particles.velocity.swap(v_half);
      particles.density.swap(rho_half);
      particles.internal_energy.swap(e_half);
      if (hydro.has_strength())
        particles.deviator.swap(s_half);

      kick(particles, 0.5 * dt);
      if (hydro.has_strength())
        return_map(particles, true);
      hydro.update_smoothing_lengths(particles);
      hydro.update_thermodynamics(particles);
      // Every few steps the particles (and their rates) are sorted by the cells of this step's
      // neighbour search, which keeps neighbours close in memory. Done here, at the end of the
      // step, the state between steps is complete: particles, rates, impulses and the count.
      if (++n_steps % reorder_interval == 0)
        {
          reorder(particles, hydro.cell_order(n));
          // On MPI the particles that left their rank's region move to their owner now.
          if (hydro.get_distribution())
            migrate(particles);
        }
    }

    /// The per-particle rates as rows (for a migration or a checkpoint), and back.
    static unsigned int row_width(const Rates<dim> &r)
    {
      return dim + 3 + (r.velocity_gradient.empty() ? 0 : dim * dim) + (r.hoop_strain_rate.empty() ? 0 : 1);
    }
    static std::vector<double> rows_of(const Rates<dim> &r, const unsigned int n)
    {
      std::vector<double> rows;
      rows.reserve(std::size_t(n) * row_width(r));
      for (unsigned int i = 0; i < n; ++i)
        {
          for (unsigned int d = 0; d < dim; ++d)
            rows.push_back(r.force[i][d]);
          rows.insert(rows.end(), {r.work[i], r.density_rate[i], r.energy_rate[i]});
          if (!r.velocity_gradient.empty())
            for (unsigned int a = 0; a < dim; ++a)
              for (unsigned int b = 0; b < dim; ++b)
                rows.push_back(r.velocity_gradient[i][a][b]);
          if (!r.hoop_strain_rate.empty())
            rows.push_back(r.hoop_strain_rate[i]);
        }
      return rows;
    }
    /// Fills r's per-particle arrays from rows of `width` numbers starting at `offset` (the
    /// width says which arrays there are: row_width()).
    static void from_rows(Rates<dim> &r, const std::vector<double> &rows, const unsigned int width,
                          const unsigned int offset = 0)
    {
      const std::size_t  n     = width > 0 ? rows.size() / width : 0;
      const unsigned int extra = width - offset - dim - 3;
      const bool gradient = extra >= dim * dim, hoop = extra == dim * dim + 1 || (dim > 1 && extra == 1);
      r.force.resize(n);
      r.work.resize(n);
      r.density_rate.resize(n);
      r.energy_rate.resize(n);
      r.velocity_gradient.resize(gradient ? n : 0);
      r.hoop_strain_rate.resize(hoop ? n : 0);
      for (std::size_t i = 0; i < n; ++i)
        {
          const double *x = rows.data() + i * width + offset;
          for (unsigned int d = 0; d < dim; ++d)
            r.force[i][d] = *x++;
          r.work[i]         = *x++;
          r.density_rate[i] = *x++;
          r.energy_rate[i]  = *x++;
          if (gradient)
            for (unsigned int a = 0; a < dim; ++a)
              for (unsigned int b = 0; b < dim; ++b)
                r.velocity_gradient[i][a][b] = *x++;
          if (hoop)
            r.hoop_strain_rate[i] = *x++;
        }
    }

    /// What the integrator carries between steps besides the particles (for a restart).
    struct State
    {
      Rates<dim>   rates;
      Vector<dim>  wall_impulse, axis_impulse;
      unsigned int n_steps = 0;
    };
    State state() const
    {
      return {rates, impulse, impulse_axis, n_steps};
    }
    /// Continues from a saved state (instead of initialize()).
    void restore(const State &saved)
    {
      rates        = saved.rates;
      impulse      = saved.wall_impulse;
      impulse_axis = saved.axis_impulse;
      n_steps      = saved.n_steps;
    }

    const Rates<dim> &current_rates() const
    {
      return rates;
    }

    /// The impulse the walls have given the particles so far (for the momentum balance).
    const Vector<dim> &wall_impulse() const
    {
      return impulse;
    }
    /// r-z: the impulse of the axis images so far (its z part is a momentum error).
    const Vector<dim> &axis_impulse() const
    {
      return impulse_axis;
    }

  private:
    /// The particles that left their rank's region go to their owner with their rates.
    void migrate(ParticleData<dim> &particles)
    {
      const unsigned int  width = row_width(rates);
      std::vector<double> rows  = rows_of(rates, particles.n_real);
      hydro.get_distribution()->migrate(particles, rows, width);
      from_rows(rates, rows, width);
      hydro.reset_neighbour_list();
    }

    /// Sorts particles (and the rates that belong to them) into the order `order`.
    void reorder(ParticleData<dim> &particles, const std::vector<unsigned int> &order)
    {
      if (order.size() != particles.n_real)
        return;
      particles.permute(order);
      hydro.reset_neighbour_list(); // its pairs name the particles by their old numbers
      if (external.size() == order.size())
        sph::permute(external, order);
      sph::permute(rates.force, order);
      sph::permute(rates.work, order);
      sph::permute(rates.density_rate, order);
      sph::permute(rates.energy_rate, order);
      if (!rates.velocity_gradient.empty())
        sph::permute(rates.velocity_gradient, order);
      if (!rates.hoop_strain_rate.empty())
        sph::permute(rates.hoop_strain_rate, order);
    }

    static double pade(const double rho, const double rate, const double dt)
    {
      const double tau = rate * dt / rho;
      return rho * (2.0 + tau) / (2.0 - tau);
    }

    void kick(ParticleData<dim> &particles, const double dt)
    {
      impulse += dt * rates.wall_force;
      impulse_axis += dt * rates.axis_force;
      const bool with_external = !external.empty();
      base::parallel_for(particles.n_real, [&](const unsigned int i) {
          const Vector<dim> v_old = particles.velocity[i];
          particles.velocity[i] += (dt / particles.mass[i]) * rates.force[i];
          if (with_external)
            particles.velocity[i] += (dt / particles.mass[i]) * external[i];
          const Vector<dim> v_bar = 0.5 * (v_old + particles.velocity[i]);
          // The internal energy takes the internal forces' work only; an external force's is
          // kinetic energy, booked as its work.
          particles.internal_energy[i] -=
            dt * (v_bar * rates.force[i] - rates.work[i]) / particles.mass[i];
          if (with_external)
            external_power[i] = dt * (v_bar * external[i]);
          particles.density[i] = pade(particles.density[i], rates.density_rate[i], dt);
        }, 2048);
      if (with_external)
        for (unsigned int i = 0; i < particles.n_real; ++i)
          step_external_work += external_power[i];
      hold(particles);
      if (hydro.has_strength())
        advance_deviators(particles, dt);
    }

    /// Fixed bodies' particles keep zero velocity.
    void hold(ParticleData<dim> &particles) const
    {
      if (fixed_body.empty())
        return;
      base::parallel_for(particles.n_real, [&](const unsigned int i) {
        if (fixed_body[particles.body[i]])
          particles.velocity[i] = Vector<dim>();
      }, 4096);
    }

    /// S += dt dS/dt with the Jaumann rate of the present velocity gradients (and, in r-z, the
    /// hoop strain rate as the out-of-plane component).
    void advance_deviators(ParticleData<dim> &particles, const double dt)
    {
      const bool rz = !rates.hoop_strain_rate.empty();
      base::parallel_for(particles.n_real, [&](const unsigned int i) {
          const auto &model = hydro.strength_of(particles.material[i]);
          if (!model.has_strength() || particles.failed[i])
            return;
          const Matrix<dim> &l = rates.velocity_gradient[i];
          materials::Deviator &s = particles.deviator[i];
          materials::Deviator  rate;
          // coupled damage: the stored deviator's elastic rate is 2 G (1 - D_C D) D'
          const double g = model.coupled_damage > 0.0 ?
                             model.shear_modulus * materials::damage_factor(model, particles.damage[i]) :
                             model.shear_modulus;
          if constexpr (dim == 1)
            rate = materials::jaumann_rate(s, l[0][0], 0.0, 0.0, 0.0, 0.0, g);
          else if constexpr (dim == 2)
            rate = materials::jaumann_rate(s, l[0][0], l[0][1], l[1][0], l[1][1],
                                           rz ? rates.hoop_strain_rate[i] : 0.0, g);
          else
            {
              const double l3[3][3] = {{l[0][0], l[0][1], l[0][2]},
                                       {l[1][0], l[1][1], l[1][2]},
                                       {l[2][0], l[2][1], l[2][2]}};
              rate = materials::jaumann_rate(s, l3, g);
            }
          s.xx += dt * rate.xx;
          s.yy += dt * rate.yy;
          s.zz += dt * rate.zz;
          s.xy += dt * rate.xy;
          if constexpr (dim == 3)
            {
              s.xz += dt * rate.xz;
              s.yz += dt * rate.yz;
            }
        }, 1024);
    }

    /// The equivalent strain rate of particle i from its velocity gradient.
    double strain_rate(const unsigned int i) const
    {
      const Matrix<dim> &l    = rates.velocity_gradient[i];
      const double       hoop = rates.hoop_strain_rate.empty() ? 0.0 : rates.hoop_strain_rate[i];
      if constexpr (dim == 1)
        return materials::equivalent_strain_rate(l[0][0], 0.0, 0.0, 0.0);
      else if constexpr (dim == 2)
        return materials::equivalent_strain_rate(l[0][0], l[1][1], hoop, 0.5 * (l[0][1] + l[1][0]));
      else
        return materials::equivalent_strain_rate(l[0][0], l[1][1], l[2][2], 0.5 * (l[0][1] + l[1][0]),
                                                 0.5 * (l[0][2] + l[2][0]), 0.5 * (l[1][2] + l[2][1]));
    }

    /**
     * The plastic correction (radial return, Johnson-Cook with the particle's rate and
     * temperature). At the end of a step (`accumulate`) it also adds the plastic strain, the
     * adiabatic heating and the damage, and fails the particles that reach the failure limit:
     * they keep no deviator (and carry no tension from then on).
     */
    void return_map(ParticleData<dim> &particles, const bool accumulate)
    {
      base::parallel_for(particles.n_real, [&](const unsigned int i) {
          const auto &model = hydro.strength_of(particles.material[i]);
          if (!model.is_plastic() || particles.failed[i])
            return;
          // The particle's size for the crack-band regularization: its spacing h / eta.
          const double size = particles.smoothing_length[i] / hydro.get_parameters().smoothing_factor;
          const auto u = materials::plastic_correction(model, particles.deviator[i],
                                                       particles.plastic_strain[i], strain_rate(i),
                                                       particles.temperature[i],
                                                       particles.pressure[i], particles.density[i],
                                                       size, particles.damage[i]);
          particles.deviator[i] = u.stress;
          if (!accumulate)
            return;
          particles.plastic_strain[i] += u.plastic_strain_increment;
          particles.temperature[i] += u.temperature_increment;
          particles.damage[i] = std::min(particles.damage[i] + u.damage_increment, 1.0);
          if (materials::has_failed(model, particles.plastic_strain[i], particles.damage[i], size))
            {
              particles.failed[i]   = 1;
              particles.deviator[i] = materials::Deviator();
            }
        }, 256);
    }

    RiemannHydro<dim> &      hydro;
    WallGhosts<dim>          boundaries;
    Rates<dim>               rates;
    std::vector<Vector<dim>> external;        ///< set_external_forces()
    std::vector<double>      external_power;  ///< per particle, the kick's
    double                   step_external_work = 0.0, step_dt = 0.0;
    std::vector<Vector<dim>> v_half;
    std::vector<double>      rho_half, e_half;
    std::vector<materials::Deviator> s_half;
    Vector<dim>              impulse, impulse_axis;
    unsigned int             n_steps = 0;
    std::vector<bool>        fixed_body;
    /// Steps between reorderings of the particles by cell.
    static constexpr unsigned int reorder_interval = 25;
  };
} // namespace sphfem::sph
