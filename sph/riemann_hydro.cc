#include <sph/kernel.h>
#include <sph/riemann_contact.h>
#include <sph/riemann_hydro.h>

#include <deal.II/base/tensor.h>

#include <cmath>
#include <limits>
#include <sstream>

namespace sphfem::sph
{
  namespace
  {
    /// e . S . e of the 2D-form deviator (xx, yy, zz, xy) for a unit vector e.
    template <int dim>
    double normal_component(const materials::Deviator &s, const Vector<dim> &e)
    {
      if constexpr (dim == 1)
        return s.xx;
      else
        return e[0] * e[0] * s.xx + e[1] * e[1] * s.yy + 2.0 * e[0] * e[1] * s.xy;
    }
  } // namespace

  template <int dim>
  RiemannHydro<dim>::RiemannHydro(const SchemeParameters &                       parameters,
                                  const std::vector<materials::EquationOfState> &materials,
                                  const Domain<dim> &                            domain,
                                  const std::vector<materials::StrengthModel> &  strength)
    : parameters(parameters)
    , materials(materials)
    , strength(strength)
    , domain(domain)
    , periodicity(domain.periodicity())
    , ghosts(domain)
  {
    for (const auto &m : materials)
      shock_laws.push_back(m.shock_law());
    this->strength.resize(materials.size());
    for (const auto &s : this->strength)
      any_strength = any_strength || s.has_strength();
  }

  template <int dim>
  void RiemannHydro<dim>::update_smoothing_lengths(ParticleData<dim> &particles) const
  {
    const double eta = parameters.smoothing_factor;
    for (unsigned int i = 0; i < particles.n_real; ++i)
      {
        const double volume = particles.mass[i] / particles.density[i];
        double       dx;
        if constexpr (dim == 1)
          dx = volume;
        else if constexpr (dim == 2)
          dx = std::sqrt(volume);
        else
          dx = std::cbrt(volume);
        particles.smoothing_length[i] = eta * dx;
      }
  }

  template <int dim>
  void RiemannHydro<dim>::update_thermodynamics(ParticleData<dim> &particles) const
  {
    for (unsigned int i = 0; i < particles.n_real; ++i)
      {
        const auto &eos          = materials[particles.material[i]];
        particles.pressure[i]    = eos.pressure(particles.density[i], particles.internal_energy[i]);
        particles.sound_speed[i] = eos.sound_speed(particles.density[i], particles.internal_energy[i]);
        const auto &s = strength[particles.material[i]];
        if (s.has_strength())
          particles.sound_speed[i] = std::sqrt(particles.sound_speed[i] * particles.sound_speed[i] +
                                               4.0 * s.shear_modulus / (3.0 * particles.density[i]));
      }
  }

  template <int dim>
  void RiemannHydro<dim>::compute_rates(ParticleData<dim> &particles, Rates<dim> &rates)
  {
    update_smoothing_lengths(particles);
    update_thermodynamics(particles);

    double h_max = 0.0;
    for (unsigned int i = 0; i < particles.n_real; ++i)
      h_max = std::max(h_max, particles.smoothing_length[i]);
    ghosts.create(particles, CubicSpline<dim>::support * h_max);

    const unsigned int n = particles.size();
    cells.find_pairs(particles.position, particles.smoothing_length, n, CubicSpline<dim>::support,
                     periodicity, pairs);

    geometry.resize(pairs.size());
    {
      const auto &x = particles.position;
      const auto &h = particles.smoothing_length;
      for (std::size_t k = 0; k < pairs.size(); ++k)
        {
          const unsigned int i = pairs[k].i, j = pairs[k].j;
          const Vector<dim>  r = periodicity.separation(x[i], x[j]);
          const double       d = r.norm();
          geometry[k]          = {r / d, d, -CubicSpline<dim>::derivative(d, 0.5 * (h[i] + h[j]))};
        }
    }

    rates.force.assign(n, Vector<dim>());
    rates.work.assign(n, 0.0);
    rates.density_rate.assign(n, 0.0);
    rates.energy_rate.assign(n, 0.0);
    rates.wall_force = Vector<dim>();
    if (any_strength)
      rates.velocity_gradient.assign(n, Matrix<dim>());

    if (parameters.reconstruction == Reconstruction::second_order)
      {
        compute_gradients(particles);
        compute_forces<true>(particles, rates);
      }
    else
      compute_forces<false>(particles, rates);

    for (unsigned int i = 0; i < particles.n_real; ++i)
      rates.energy_rate[i] =
        -(particles.velocity[i] * rates.force[i] - rates.work[i]) / particles.mass[i];

    particles.remove_ghosts();
    rates.force.resize(particles.n_real);
    rates.work.resize(particles.n_real);
    rates.density_rate.resize(particles.n_real);
    rates.energy_rate.resize(particles.n_real);
  }

  template <int dim>
  void RiemannHydro<dim>::compute_gradients(const ParticleData<dim> &particles)
  {
    const unsigned int n = particles.size();
    grad_p.assign(n, Vector<dim>());
    grad_v.assign(n, Matrix<dim>());
    moment.assign(n, Matrix<dim>());

    const auto &v = particles.velocity;
    const auto &p = particles.pressure;
    for (std::size_t k = 0; k < pairs.size(); ++k)
      {
        const unsigned int i = pairs[k].i, j = pairs[k].j;
        const Vector<dim> &e  = geometry[k].e;
        const double       d  = geometry[k].d;
        const double       g  = geometry[k].g;
        const Vector<dim>  gw = g * e; // grad_i W_ij = -grad_j W_ij
        const double       vi = particles.mass[i] / particles.density[i];
        const double       vj = particles.mass[j] / particles.density[j];

        const Matrix<dim> ee = dealii::outer_product(e, e) * (d * g);
        moment[i] += vj * ee;
        moment[j] += vi * ee;
        const double dp = p[j] - p[i];
        grad_p[i] += (vj * dp) * gw;
        grad_p[j] += (vi * dp) * gw;
        const Matrix<dim> dv = dealii::outer_product(v[j] - v[i], gw);
        grad_v[i] += vj * dv;
        grad_v[j] += vi * dv;
      }

    for (unsigned int i = 0; i < particles.n_real; ++i)
      {
        const Matrix<dim> &m     = moment[i];
        const double       trace = dealii::trace(m);
        const double       det   = dealii::determinant(m);
        if (trace > 0.0 && std::abs(det) > 1e-3 * std::pow(trace / dim, dim))
          {
            const Matrix<dim> inv = dealii::invert(m);
            grad_p[i]             = inv * grad_p[i];
            grad_v[i]             = grad_v[i] * inv;
          }
        else if (trace > 0.0)
          {
            grad_p[i] *= dim / trace;
            grad_v[i] *= dim / trace;
          }
      }
    // Ghosts carry the mirrored gradients of their sources.
    const auto &images = ghosts.images();
    for (unsigned int k = 0; k < images.size(); ++k)
      {
        const unsigned int g = particles.n_real + k;
        grad_p[g]            = WallGhosts<dim>::mirror(grad_p[images[k].source], images[k].mirror_mask);
        grad_v[g]            = WallGhosts<dim>::mirror(grad_v[images[k].source], images[k].mirror_mask);
      }
  }

  template <int dim>
  template <bool second_order>
  void RiemannHydro<dim>::compute_forces(const ParticleData<dim> &particles, Rates<dim> &rates) const
  {
    const auto &v   = particles.velocity;
    const auto &p   = particles.pressure;
    const auto &c   = particles.sound_speed;
    const auto &rho = particles.density;
    const auto &m   = particles.mass;

    const bool   shock_impedance = parameters.impedance == Impedance::shock;
    const bool   low_dissipation = parameters.dissipation == Dissipation::low;
    const bool   use_minmod      = parameters.limiter == Limiter::minmod;
    const double shock_switch    = parameters.shock_switch;
    const unsigned int n_real    = particles.n_real;

    for (std::size_t k = 0; k < pairs.size(); ++k)
      {
        const unsigned int i = pairs[k].i, j = pairs[k].j;
        const Vector<dim> &e = geometry[k].e;
        const double       g = geometry[k].g;
        const Vector<dim>  r = geometry[k].d * e; // r_j - r_i

        const double ui = v[i] * e, uj = v[j] * e;
        double       ul = ui, ur = uj, pl = p[i], pr = p[j];
        if constexpr (second_order)
          {
            const bool strong = shock_switch > 0.0 && (ui - uj) > shock_switch * std::min(c[i], c[j]);
            if (!strong)
              {
                const double dp  = p[j] - p[i];
                const double du  = uj - ui;
                const double spi = grad_p[i] * r, spj = grad_p[j] * r;
                const double sui = e * (grad_v[i] * r), suj = e * (grad_v[j] * r);
                if (use_minmod)
                  {
                    pl += 0.5 * minmod(spi, dp);
                    pr -= 0.5 * minmod(spj, dp);
                    ul += 0.5 * minmod(sui, du);
                    ur -= 0.5 * minmod(suj, du);
                  }
                else
                  {
                    pl += 0.5 * van_leer(spi, dp);
                    pr -= 0.5 * van_leer(spj, dp);
                    ul += 0.5 * van_leer(sui, du);
                    ur -= 0.5 * van_leer(suj, du);
                  }
              }
          }

        // Solids: the normal stress -p + e.S.e meets at the contact, i.e. p - e.S.e plays the
        // pressure's part (the deviator enters at first order).
        if (any_strength)
          {
            pl -= normal_component(particles.deviator[i], e);
            pr -= normal_component(particles.deviator[j], e);
          }

        double          zi, zj;
        ContactSolution star;
        if (shock_impedance)
          {
            star = shock_contact(ul, pl, rho[i], c[i], shock_laws[particles.material[i]], ur, pr,
                                 rho[j], c[j], shock_laws[particles.material[j]],
                                 parameters.shock_passes, zi, zj);
          }
        else
          {
            zi   = rho[i] * c[i];
            zj   = rho[j] * c[j];
            star = acoustic_contact(ul, pl, zi, ur, pr, zj);
          }
        if (low_dissipation)
          star.pressure = low_dissipation_pressure(ul, pl, zi, ur, pr, zj, 0.5 * (c[i] + c[j]));

        const double      f  = -2.0 * m[i] * m[j] * star.pressure * g / (rho[i] * rho[j]);
        const Vector<dim> fe = f * e;
        rates.force[i] += fe;
        rates.force[j] -= fe;
        // A pair of a real particle and a mirror image is a wall force.
        if ((i < n_real) != (j < n_real))
          rates.wall_force += (i < n_real) ? fe : -fe;
        rates.work[i] += f * star.velocity;
        rates.work[j] -= f * star.velocity;
        rates.density_rate[i] += 2.0 * m[j] * (rho[i] / rho[j]) * (ui - star.velocity) * g;
        rates.density_rate[j] += 2.0 * m[i] * (rho[j] / rho[i]) * (star.velocity - uj) * g;
        if (any_strength)
          {
            // L_i = 2 sum_j (m_j / rho_j) (v*_ij - v_i) (x) e g, with v* = U* e + the mean
            // tangential velocity: its trace is the continuity equation's divergence.
            const Vector<dim> v_mean = 0.5 * (v[i] + v[j]);
            const Vector<dim> v_star = star.velocity * e + (v_mean - (v_mean * e) * e);
            const Matrix<dim> di     = outer_product(v_star - v[i], e);
            const Matrix<dim> dj     = outer_product(v_star - v[j], e);
            rates.velocity_gradient[i] += (2.0 * m[j] / rho[j] * g) * di;
            rates.velocity_gradient[j] -= (2.0 * m[i] / rho[i] * g) * dj;
          }
      }
  }

  template <int dim>
  TimeStep RiemannHydro<dim>::stable_time_step(const ParticleData<dim> &particles,
                                               const Rates<dim> &       rates) const
  {
    double       dt_cfl = std::numeric_limits<double>::max(), dt_rho = dt_cfl;
    unsigned int i_cfl = 0, i_rho = 0;
    for (unsigned int i = 0; i < particles.n_real; ++i)
      {
        const double signal = particles.sound_speed[i] + particles.velocity[i].norm();
        const double dt     = parameters.cfl * particles.smoothing_length[i] / std::max(signal, 1e-300);
        if (dt < dt_cfl)
          {
            dt_cfl = dt;
            i_cfl  = i;
          }
        const double rate = std::abs(rates.density_rate[i]) / particles.density[i];
        if (rate > 0.0 && parameters.density_change / rate < dt_rho)
          {
            dt_rho = parameters.density_change / rate;
            i_rho  = i;
          }
      }
    const bool         cfl = dt_cfl <= dt_rho;
    const unsigned int i   = cfl ? i_cfl : i_rho;
    std::ostringstream reason;
    reason << (cfl ? "CFL (c + |v|)" : "density change") << " at particle " << particles.id[i]
           << " x = (" << particles.position[i] << ")";
    return {cfl ? dt_cfl : dt_rho, reason.str()};
  }

  template class RiemannHydro<1>;
  template class RiemannHydro<2>;
  template class RiemannHydro<3>;
} // namespace sphfem::sph
