#include <base/parallel.h>
#include <sph/kernel.h>
#include <sph/riemann_contact.h>
#include <sph/riemann_hydro.h>

#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <cmath>
#include <limits>
#include <sstream>

namespace sphfem::sph
{
  namespace
  {
    /// S e for the 2D-form deviator (xx, yy, zz, xy) and a unit vector e in the plane.
    template <int dim>
    Vector<dim> traction_of(const materials::Deviator &s, const Vector<dim> &e)
    {
      Vector<dim> t;
      if constexpr (dim == 1)
        t[0] = s.xx * e[0];
      else
        {
          t[0] = s.xx * e[0] + s.xy * e[1];
          t[1] = s.xy * e[0] + s.yy * e[1];
          if constexpr (dim == 3)
            t[2] = s.zz * e[2];
        }
      return t;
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
    const bool   rz  = dim == 2 && parameters.axisymmetric;
    base::parallel_for(particles.n_real, [&](const unsigned int i) {
        double volume = particles.mass[i] / particles.density[i];
        if (rz)
          {
            // A = m / (rho max(r, h/4)) with h = eta sqrt(A): the floor r_min solves
            // r_min = eta sqrt(m / (rho r_min)) / 4.
            const double r_min = std::cbrt(0.0625 * eta * eta * volume);
            volume /= std::max(std::abs(particles.position[i][0]), r_min);
          }
        particles.volume[i] = volume;
        double dx;
        if constexpr (dim == 1)
          dx = volume;
        else if constexpr (dim == 2)
          dx = std::sqrt(volume);
        else
          dx = std::cbrt(volume);
        particles.smoothing_length[i] = eta * dx;
      });
  }

  template <int dim>
  void RiemannHydro<dim>::update_thermodynamics(ParticleData<dim> &particles) const
  {
    base::parallel_for(particles.n_real, [&](const unsigned int i) {
        const auto &eos          = materials[particles.material[i]];
        const auto &s            = strength[particles.material[i]];
        particles.pressure[i]    = std::max(eos.pressure(particles.density[i], particles.internal_energy[i]),
                                         particles.failed[i] ? 0.0 : s.minimum_pressure);
        particles.sound_speed[i] = eos.sound_speed(particles.density[i], particles.internal_energy[i]);
        if (s.has_strength())
          particles.sound_speed[i] = std::sqrt(particles.sound_speed[i] * particles.sound_speed[i] +
                                               4.0 * s.shear_modulus / (3.0 * particles.density[i]));
      });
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
    interface_begin = particles.size();
    if (interface)
      for (unsigned int k = 0; k < interface->size(); ++k)
        particles.add_prescribed(interface->position[k], interface->velocity[k],
                                 interface->density[k], interface->pressure[k],
                                 interface->sound_speed[k], interface->volume[k],
                                 interface->smoothing_length[k], interface->deviator[k],
                                 interface->material[k], interface->body[k]);

    const unsigned int n = particles.size();
    cells.find_pairs(particles.position, particles.smoothing_length, n, CubicSpline<dim>::support,
                     periodicity, pairs);

    geometry.resize(pairs.size());
    {
      const auto &x = particles.position;
      const auto &h = particles.smoothing_length;
      base::parallel_for(pairs.size(), [&](const std::size_t k) {
          const unsigned int i = pairs[k].i, j = pairs[k].j;
          const Vector<dim>  r = periodicity.separation(x[i], x[j]);
          const double       d = r.norm();
          geometry[k]          = {r / d, d, -CubicSpline<dim>::derivative(d, 0.5 * (h[i] + h[j]))};
        }, 2048);
    }
    build_incidence(n);

    // Per-particle factors of the solid contact and of the tensile remedy (ghosts included).
    if (any_strength)
      {
        shear_impedance.assign(n, 0.0);
        base::parallel_for(n, [&](const unsigned int i) {
            const auto &model = strength[particles.material[i]];
            if (model.has_strength() && !particles.failed[i])
              shear_impedance[i] = std::sqrt(particles.density[i] * model.shear_modulus);
          });
      }
    if (parameters.artificial_stress > 0.0)
      {
        artificial.assign(n, 0.0);
        for (unsigned int i = 0; i < n; ++i)
          {
            const auto & s  = particles.deviator[i];
            const double p  = particles.pressure[i];
            double       s1 = s.xx - p;
            if constexpr (dim >= 2)
              s1 = 0.5 * (s.xx + s.yy) - p + std::hypot(0.5 * (s.xx - s.yy), s.xy);
            artificial[i] = parameters.artificial_stress * std::max(s1, 0.0);
          }
      }

    rates.force.assign(n, Vector<dim>());
    rates.work.assign(n, 0.0);
    rates.density_rate.assign(n, 0.0);
    rates.energy_rate.assign(n, 0.0);
    rates.wall_force = Vector<dim>();
    rates.axis_force = Vector<dim>();
    if (any_strength)
      rates.velocity_gradient.assign(n, Matrix<dim>());

    if (parameters.reconstruction == Reconstruction::second_order)
      {
        compute_gradients(particles);
        compute_pair_fluxes<true>(particles);
      }
    else
      compute_pair_fluxes<false>(particles);
    gather_rates(particles, rates);

    // The velocity gradient of the Jaumann rate with the kernel correction L M^-1, so that a
    // linear velocity field gives its exact gradient on any particle arrangement (the lattice
    // sums are off by up to 1 % otherwise, which the deviator, a difference, doubles).
    if (any_strength)
      {
        if (parameters.reconstruction != Reconstruction::second_order)
          compute_moments(particles);
        const bool own_stress = interface && interface->own_stress;
        base::parallel_for(particles.size(), [&](const unsigned int i) {
            if (i >= particles.n_real && (!own_stress || i < interface_begin))
              return; // ghosts, and interface particles without a stress of their own
            Matrix<dim> inv;
            if (invert_moment(i, inv))
              rates.velocity_gradient[i] = rates.velocity_gradient[i] * inv;
          });
      }

    // r-z: the hoop force A (p - S_thth) e_r and the hoop terms of continuity and strain rate.
    if constexpr (dim == 2)
      if (parameters.axisymmetric)
        {
          if (any_strength)
            rates.hoop_strain_rate.assign(particles.n_real, 0.0);
          base::parallel_for(particles.n_real, [&](const unsigned int i) {
              const double r_eff = std::max(std::abs(particles.position[i][0]),
                                            0.25 * particles.smoothing_length[i]);
              const double hoop  = particles.velocity[i][0] / r_eff;
              rates.force[i][0] +=
                particles.volume[i] * (particles.pressure[i] - particles.deviator[i].zz);
              rates.density_rate[i] -= particles.density[i] * hoop;
              if (any_strength)
                rates.hoop_strain_rate[i] = hoop;
            });
        }

    // The interface particles' share: the forces of their pairs with real particles.
    if (interface)
      {
        std::fill(interface->force.begin(), interface->force.end(), Vector<dim>());
        std::fill(interface->work.begin(), interface->work.end(), 0.0);
        interface->force.resize(interface->size());
        interface->work.resize(interface->size());
        for (unsigned int k = 0; k < interface->size(); ++k)
          {
            interface->force[k] = rates.force[interface_begin + k];
            interface->work[k]  = rates.work[interface_begin + k];
          }
        if (interface->own_stress)
          {
            interface->density_rate.assign(rates.density_rate.begin() + interface_begin,
                                           rates.density_rate.begin() + interface_begin + interface->size());
            if (any_strength)
              interface->velocity_gradient.assign(rates.velocity_gradient.begin() + interface_begin,
                                                  rates.velocity_gradient.begin() + interface_begin +
                                                    interface->size());
            else
              interface->velocity_gradient.clear();
          }
        std::size_t n = 0;
        for (const auto &pair : pairs)
          n += (pair.i < particles.n_real) != (pair.j < particles.n_real) &&
               std::max(pair.i, pair.j) >= interface_begin;
        interface->n_pairs = n;
      }

    base::parallel_for(particles.n_real, [&](const unsigned int i) {
      rates.energy_rate[i] =
        -(particles.velocity[i] * rates.force[i] - rates.work[i]) / particles.mass[i];
    });

    particles.remove_ghosts();
    rates.force.resize(particles.n_real);
    rates.work.resize(particles.n_real);
    rates.density_rate.resize(particles.n_real);
    rates.energy_rate.resize(particles.n_real);
    if (any_strength)
      rates.velocity_gradient.resize(particles.n_real);
  }

  template <int dim>
  void RiemannHydro<dim>::build_incidence(const unsigned int n)
  {
    // For every particle the pairs it belongs to, in pair order: entry 2 k for the i side of
    // pair k, 2 k + 1 for the j side. A particle's sums over its pairs run in this order, the
    // order of the pair list, which is the same for any number of threads.
    incidence_start.assign(n + 1, 0);
    for (const auto &pair : pairs)
      {
        ++incidence_start[pair.i + 1];
        ++incidence_start[pair.j + 1];
      }
    for (unsigned int i = 0; i < n; ++i)
      incidence_start[i + 1] += incidence_start[i];
    incidence.resize(2 * pairs.size());
    cursor.assign(incidence_start.begin(), incidence_start.end() - 1);
    for (std::size_t k = 0; k < pairs.size(); ++k)
      {
        incidence[cursor[pairs[k].i]++] = 2 * k;
        incidence[cursor[pairs[k].j]++] = 2 * k + 1;
      }
  }

  template <int dim>
  void RiemannHydro<dim>::compute_moments(const ParticleData<dim> &particles)
  {
    moment.resize(particles.size());
    const bool own_stress = interface && interface->own_stress;
    base::parallel_for(particles.size(), [&](const unsigned int s) {
        Matrix<dim> m;
        for (unsigned int a = incidence_start[s]; a < incidence_start[s + 1]; ++a)
          {
            const std::size_t  k     = incidence[a] >> 1;
            const unsigned int other = (incidence[a] & 1) ? pairs[k].i : pairs[k].j;
            if (own_stress && s >= interface_begin && other >= particles.n_real && other < interface_begin)
              continue; // as compute_gradients()
            const Matrix<dim>  ee =
              dealii::outer_product(geometry[k].e, geometry[k].e) * (geometry[k].d * geometry[k].g);
            m += particles.volume[other] * ee;
          }
        moment[s] = m;
      });
  }

  template <int dim>
  bool RiemannHydro<dim>::invert_moment(const unsigned int i, Matrix<dim> &inverse) const
  {
    const Matrix<dim> &m     = moment[i];
    const double       trace = dealii::trace(m);
    if (!(trace > 0.0))
      return false;
    if (std::abs(dealii::determinant(m)) > 1e-3 * std::pow(trace / dim, dim))
      inverse = dealii::invert(m);
    else
      inverse = (dim / trace) * Matrix<dim>(dealii::unit_symmetric_tensor<dim>());
    return true;
  }

  template <int dim>
  void RiemannHydro<dim>::compute_gradients(const ParticleData<dim> &particles)
  {
    const unsigned int n = particles.size();
    grad_p.resize(n);
    grad_v.resize(n);
    if (any_strength)
      grad_s.resize(n);
    moment.resize(n);

    // Gathered per particle over its pairs (in pair order), so particles are independent; the
    // kernel-gradient moment M in the same pass.
    const auto &v = particles.velocity;
    const auto &p = particles.pressure;
    // Interface particles with their own stress leave out their pairs with ghosts (which
    // carry no force): their sums see the layer's particles and the real ones only.
    const bool own_stress = interface && interface->own_stress;
    base::parallel_for(n, [&](const unsigned int s) {
        Vector<dim>      gp;
        Matrix<dim>      gv, m;
        DeviatorGradient gs;
        const bool       skip_ghosts = own_stress && s >= interface_begin;
        for (unsigned int a = incidence_start[s]; a < incidence_start[s + 1]; ++a)
          {
            const std::size_t  k = incidence[a] >> 1;
            const unsigned int i = pairs[k].i, j = pairs[k].j;
            if (skip_ghosts)
              {
                const unsigned int other = (incidence[a] & 1) ? i : j;
                if (other >= particles.n_real && other < interface_begin)
                  continue;
              }
            const double       vo = particles.volume[(incidence[a] & 1) ? i : j];
            const Vector<dim>  gw = geometry[k].g * geometry[k].e; // grad_i W_ij = -grad_j W_ij
            // The moment M (as compute_moments() sums it).
            m += vo * (dealii::outer_product(geometry[k].e, geometry[k].e) * (geometry[k].d * geometry[k].g));

            const double dp = p[j] - p[i];
            gp += (vo * dp) * gw;
            gv += vo * dealii::outer_product(v[j] - v[i], gw);
            if (any_strength)
              {
                const auto &si = particles.deviator[i], &sj = particles.deviator[j];
                gs.xx += (vo * (sj.xx - si.xx)) * gw;
                gs.yy += (vo * (sj.yy - si.yy)) * gw;
                gs.xy += (vo * (sj.xy - si.xy)) * gw;
              }
          }
        moment[s] = m;
        grad_p[s] = gp;
        grad_v[s] = gv;
        if (any_strength)
          grad_s[s] = gs;
      });

    // Real and interface particles get kernel-corrected gradients (an interface particle's
    // support is one-sided at the layer's outer edge; the correction keeps it consistent).
    // With corrected forces, B_i = M_i^-1 where M_i is well conditioned (det M > (tr M / dim)^dim
    // / 4: a particle with a half-empty support, on a plane free surface, has det M ~ 1/2 of
    // that), the identity elsewhere (failed particles, spray, corners of a few neighbours).
    const bool corrected = parameters.corrected_forces || parameters.corrected_continuity;
    // Interface particles with a stress of their own keep B = I (sph/interface_particles.h).
    const unsigned int corrected_end = interface && interface->own_stress ? interface_begin : n;
    if (corrected)
      correction.assign(n, Matrix<dim>(dealii::unit_symmetric_tensor<dim>()));
    else
      correction.clear();
    base::parallel_for(n, [&](const unsigned int i) {
        if (i >= particles.n_real && i < interface_begin)
          return; // wall ghosts: mirrored below
        Matrix<dim> inv;
        const double trace = dealii::trace(moment[i]);
        if (corrected && i < corrected_end && !particles.failed[i] && trace > 0.0 &&
            dealii::determinant(moment[i]) > 0.25 * std::pow(trace / dim, dim))
          correction[i] = dealii::invert(moment[i]);
        if (invert_moment(i, inv))
          {
            grad_p[i] = inv * grad_p[i];
            grad_v[i] = grad_v[i] * inv;
            if (any_strength)
              {
                grad_s[i].xx = inv * grad_s[i].xx;
                grad_s[i].yy = inv * grad_s[i].yy;
                grad_s[i].xy = inv * grad_s[i].xy;
              }
          }
      });
    // Ghosts carry the mirrored gradients of their sources.
    const auto &images = ghosts.images();
    for (unsigned int k = 0; k < images.size(); ++k)
      {
        const unsigned int g = particles.n_real + k;
        grad_p[g]            = WallGhosts<dim>::mirror(grad_p[images[k].source], images[k].mirror_mask);
        grad_v[g]            = WallGhosts<dim>::mirror_velocity_gradient(grad_v[images[k].source], images[k]);
        if (corrected)
          correction[g] = WallGhosts<dim>::mirror(correction[images[k].source], images[k].mirror_mask);
        if (any_strength)
          {
            const unsigned int mask = images[k].mirror_mask;
            const auto &       src  = grad_s[images[k].source];
            grad_s[g].xx            = WallGhosts<dim>::mirror(src.xx, mask);
            grad_s[g].yy            = WallGhosts<dim>::mirror(src.yy, mask);
            // S_xy flips sign under a mirror in one of x, y (as the ghost's S_xy does; a
            // clamped image keeps it).
            const bool flip = dim >= 2 && !images[k].clamped && (((mask & 1u) != 0) != ((mask & 2u) != 0));
            grad_s[g].xy    = (flip ? -1.0 : 1.0) * WallGhosts<dim>::mirror(src.xy, mask);
          }
      }
  }

  template <int dim>
  template <bool second_order>
  void RiemannHydro<dim>::compute_pair_fluxes(const ParticleData<dim> &particles)
  {
    const auto &x   = particles.position;
    const auto &v   = particles.velocity;
    const auto &p   = particles.pressure;
    const auto &c   = particles.sound_speed;
    const auto &rho = particles.density;
    const auto &vol = particles.volume;
    const auto &h   = particles.smoothing_length;

    const bool   shock_impedance = parameters.impedance == Impedance::shock;
    const bool   low_dissipation = parameters.dissipation == Dissipation::low;
    const bool   use_minmod      = parameters.limiter == Limiter::minmod;
    const bool   rz              = dim == 2 && parameters.axisymmetric;
    const bool   remedy          = parameters.artificial_stress > 0.0;
    const double eta             = parameters.smoothing_factor;
    const double shock_switch    = parameters.shock_switch;
    const unsigned int n_real    = particles.n_real;
    const unsigned int interface_begin = this->interface_begin;
    const auto &       images          = ghosts.images();
    // Pairs of two interface particles carry force when these keep a stress of their own.
    const bool own_stress = interface && interface->own_stress;

    pair_force.resize(pairs.size());
    pair_power.resize(pairs.size());
    pair_normal_velocity.resize(pairs.size());
    if (any_strength)
      pair_velocity.resize(pairs.size());
    base::parallel_for(pairs.size(), [&](const std::size_t k) {
        const unsigned int i = pairs[k].i, j = pairs[k].j;
        // Only pairs with a real particle carry force (ghost-ghost, ghost-interface and,
        // unless the interface particles keep their own stress, interface-interface pairs do
        // not).
        if (i >= n_real && j >= n_real && !(own_stress && i >= interface_begin && j >= interface_begin))
          {
            pair_force[k]           = Vector<dim>();
            pair_power[k]           = 0.0;
            pair_normal_velocity[k] = 0.0;
            if (any_strength)
              pair_velocity[k] = Vector<dim>();
            return;
          }
        const Vector<dim> &e = geometry[k].e;
        const double       g = geometry[k].g;
        const Vector<dim>  r = geometry[k].d * e; // r_j - r_i

        const double ui = v[i] * e, uj = v[j] * e;
        double       ul = ui, ur = uj, pl = p[i], pr = p[j];
        materials::Deviator dev_l = particles.deviator[i], dev_r = particles.deviator[j];
        Vector<dim>         vel_l = v[i], vel_r = v[j]; // for the tangential problem
        if constexpr (second_order)
          {
            const bool strong = shock_switch > 0.0 && (ui - uj) > shock_switch * std::min(c[i], c[j]);
            if (!strong && any_strength)
              {
                // The deviator, too, is reconstructed to the contact (component by component);
                // at first order its jump between neighbours acts like a pressure jump in the
                // contact velocity and damps elastic waves (18 % over 50 particles measured
                // for a smooth pulse in steel).
                auto reconstruct = [&](double &left, double &right, const Vector<dim> &gi,
                                       const Vector<dim> &gj) {
                  const double d  = right - left;
                  const double si = gi * r, sj = gj * r;
                  left += 0.5 * (use_minmod ? minmod(si, d) : van_leer(si, d));
                  right -= 0.5 * (use_minmod ? minmod(sj, d) : van_leer(sj, d));
                };
                reconstruct(dev_l.xx, dev_r.xx, grad_s[i].xx, grad_s[j].xx);
                // The velocity vector too: at first order the tangential velocity jump
                // Z_s (w_j - w_i) / 2 is a shear viscosity of order h (it halved, not divided
                // by eight, when the spacing was halved).
                const Vector<dim> gvi = grad_v[i] * r, gvj = grad_v[j] * r;
                for (unsigned int c = 0; c < dim; ++c)
                  {
                    const double d = v[j][c] - v[i][c];
                    vel_l[c] += 0.5 * (use_minmod ? minmod(gvi[c], d) : van_leer(gvi[c], d));
                    vel_r[c] -= 0.5 * (use_minmod ? minmod(gvj[c], d) : van_leer(gvj[c], d));
                  }
                if constexpr (dim >= 2)
                  {
                    reconstruct(dev_l.yy, dev_r.yy, grad_s[i].yy, grad_s[j].yy);
                    reconstruct(dev_l.xy, dev_r.xy, grad_s[i].xy, grad_s[j].xy);
                  }
              }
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

        // Corrected forces: the pair's stress sigma* (the mean of the two reconstructed
        // stresses, its traction on the contact face e replaced by the contact solution's)
        // acts on e~ = (B_i + B_j) e / 2 instead of e: the kernel-corrected gradients of
        // Bonet & Lok (1999) in a form that keeps f_ij = -f_ji. In a full support B = I and
        // the force is the plain one; next to a free surface the pairs that are there carry
        // the stress the missing ones would have carried (the plain sum transmits too little
        // axial stress in the outer rows of a plate: a plate bends too softly).
        const bool  corrected = second_order && parameters.corrected_forces;
        Matrix<dim> sigma_bar;
        if (corrected)
          {
            for (unsigned int a = 0; a < dim; ++a)
              sigma_bar[a][a] = -0.5 * (pl + pr);
            if (any_strength)
              {
                sigma_bar[0][0] += 0.5 * (dev_l.xx + dev_r.xx);
                if constexpr (dim >= 2)
                  {
                    sigma_bar[1][1] += 0.5 * (dev_l.yy + dev_r.yy);
                    sigma_bar[0][1] += 0.5 * (dev_l.xy + dev_r.xy);
                    sigma_bar[1][0] = sigma_bar[0][1];
                  }
                if constexpr (dim == 3)
                  sigma_bar[2][2] += 0.5 * (dev_l.zz + dev_r.zz);
              }
          }
        // Solids: the normal stress -p + e.S.e meets at the contact, i.e. p - e.S.e plays the
        // pressure's part (the deviator reconstructed as above); tau = S e - (e.S.e) e.
        Vector<dim> tau_i, tau_j;
        if (any_strength)
          {
            const Vector<dim> se_i = traction_of(dev_l, e);
            const Vector<dim> se_j = traction_of(dev_r, e);
            const double      sn_i = se_i * e, sn_j = se_j * e;
            pl -= sn_i;
            pr -= sn_j;
            tau_i = se_i - sn_i * e;
            tau_j = se_j - sn_j * e;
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
        if (remedy)
          {
            const double h_ij = 0.5 * (h[i] + h[j]);
            const double f    = CubicSpline<dim>::value(geometry[k].d, h_ij) /
                             CubicSpline<dim>::value(h_ij / eta, h_ij);
            star.pressure += (artificial[i] + artificial[j]) * std::pow(f, parameters.artificial_stress_exponent);
          }

        // Different bodies, or a failed particle: compression only, no shear.
        const unsigned int bi = particles.body[i], bj = particles.body[j];
        const bool unbonded = (bi != bj && (bond_group.empty() || bond_group[bi] != bond_group[bj])) ||
                              particles.failed[i] || particles.failed[j];
        if (unbonded && star.pressure < 0.0)
          star.pressure = 0.0;

        Vector<dim> traction = -star.pressure * e;
        Vector<dim> v_star   = star.velocity * e;
        if (any_strength)
          {
            const Vector<dim> wi = vel_l - (vel_l * e) * e, wj = vel_r - (vel_r * e) * e;
            const double      zsi = shear_impedance[i], zsj = shear_impedance[j];
            if (!unbonded && zsi + zsj > 0.0)
              {
                const double inv = 1.0 / (zsi + zsj);
                v_star += (zsi * wi + zsj * wj + tau_j - tau_i) * inv;
                traction += (zsj * tau_i + zsi * tau_j + zsi * zsj * (wj - wi)) * inv;
              }
            else
              v_star += 0.5 * (wi + wj);
          }

        double weight = 2.0 * vol[i] * vol[j] * g;
        if (rz)
          weight *= 0.5 * (x[i][0] + x[j][0]); // the contact radius r*, signed across the axis
        if (corrected && !unbonded)
          {
            const Vector<dim> et = 0.5 * ((correction[i] + correction[j]) * e);
            const Vector<dim> se = sigma_bar * e;
            const Vector<dim> dt = traction - se;
            const double      ee = e * et;
            traction = sigma_bar * et + ee * dt + (dt * et) * e - ((dt * e) * ee) * e;
          }
        const Vector<dim> f = weight * traction;
        // The contact power; with an interface particle it is taken at the velocity where its
        // solver takes the force back: that solver receives exactly this power
        // (coupling/interface_layer.h), so the coupling does no work of its own, and the real
        // particle keeps the pair's whole dissipation (the interface particle has no internal
        // energy to hold its half) - unless the interface particles keep a stress (and an
        // internal energy) of their own: then at v*, as between real particles. With the image
        // across a clamped face it is taken at the clamp's velocity, zero: a rigid clamp does no
        // work.
        const unsigned int other = std::max(i, j);
        pair_force[k]            = f;
        if (other >= interface_begin)
          pair_power[k] = own_stress ? f * v_star : f * interface->work_velocity[other - interface_begin];
        else if (other >= n_real && images[other - n_real].clamped)
          pair_power[k] = 0.0;
        else
          pair_power[k] = f * v_star;
        pair_normal_velocity[k] = star.velocity;
        if (any_strength)
          pair_velocity[k] = v_star;
      }, 1024);
  }

  template <int dim>
  void RiemannHydro<dim>::gather_rates(const ParticleData<dim> &particles, Rates<dim> &rates) const
  {
    const auto &       v      = particles.velocity;
    const auto &       rho    = particles.density;
    const auto &       vol    = particles.volume;
    const unsigned int n_real = particles.n_real;
    const bool         own_stress = interface && interface->own_stress;
    const bool         corrected_continuity =
      parameters.corrected_continuity && parameters.reconstruction == Reconstruction::second_order;
    // Every particle sums its pairs' fluxes in pair order (see build_incidence()): f on the
    // i side, -f on the j side, and for the real particles the continuity equation and
    // L_i = 2 sum_j V_j (v*_ij - v_i) (x) e g (its trace is the continuity equation's
    // divergence).
    base::parallel_for(particles.size(), [&](const unsigned int s) {
        Vector<dim> force;
        double      work = 0.0, density_rate = 0.0;
        Matrix<dim> l;
        // Real particles, and interface particles that keep their own stress, take the
        // continuity and velocity-gradient sums.
        const bool  real = s < n_real || (own_stress && s >= interface_begin);
        for (unsigned int a = incidence_start[s]; a < incidence_start[s + 1]; ++a)
          {
            const std::size_t k      = incidence[a] >> 1;
            const bool        i_side = (incidence[a] & 1) == 0;
            if (i_side)
              {
                force += pair_force[k];
                work += pair_power[k];
              }
            else
              {
                force -= pair_force[k];
                work -= pair_power[k];
              }
            if (!real)
              continue;
            const unsigned int i = pairs[k].i, j = pairs[k].j;
            if (s >= interface_begin)
              {
                // An interface particle with its own stress: not its pairs with ghosts (see
                // compute_gradients()).
                const unsigned int other = i_side ? j : i;
                if (other >= n_real && other < interface_begin)
                  continue;
              }
            const Vector<dim> &e = geometry[k].e;
            const double       g = geometry[k].g;
            if (corrected_continuity)
              {
                // drho_s/dt = -rho_s tr(L_s B_s), L_s = 2 sum_j V_j g (v*_sj - v_s) (x) e_sj:
                // the divergence of the contact velocities with the corrected kernel gradient
                // B_s e g, exact for a linear velocity field. The plain sum is off by the
                // kernel's moment on a lattice (1 - 1.2 % in 1D at eta 1.2 - 1.5), a relative
                // error in the volume change that does not shrink with the spacing: on Sod the
                // contact and the shock lagged 0.004 - 0.005 at every resolution. v*'s
                // tangential part: the solid contact's, else the mean of the two particles'.
                const Vector<dim> v_star =
                  any_strength ? pair_velocity[k] :
                                 Vector<dim>(pair_normal_velocity[k] * e +
                                             0.5 * ((v[i] + v[j]) - ((v[i] + v[j]) * e) * e));
                const Vector<dim> be = correction[s] * e;
                if (i_side)
                  density_rate -= 2.0 * rho[i] * vol[j] * g * ((v_star - v[i]) * be);
                else
                  density_rate += 2.0 * rho[j] * vol[i] * g * ((v_star - v[j]) * be);
                if (any_strength)
                  {
                    if (i_side)
                      l += (2.0 * vol[j] * g) * outer_product(pair_velocity[k] - v[i], e);
                    else
                      l -= (2.0 * vol[i] * g) * outer_product(pair_velocity[k] - v[j], e);
                  }
                continue;
              }
            if (i_side)
              {
                density_rate += 2.0 * rho[i] * vol[j] * (v[i] * e - pair_normal_velocity[k]) * g;
                if (any_strength)
                  l += (2.0 * vol[j] * g) * outer_product(pair_velocity[k] - v[i], e);
              }
            else
              {
                density_rate += 2.0 * rho[j] * vol[i] * (pair_normal_velocity[k] - v[j] * e) * g;
                if (any_strength)
                  l -= (2.0 * vol[i] * g) * outer_product(pair_velocity[k] - v[j], e);
              }
          }
        rates.force[s] = force;
        rates.work[s]  = work;
        if (real)
          {
            rates.density_rate[s] = density_rate;
            if (any_strength)
              rates.velocity_gradient[s] = l;
          }
      }, 512);

    // The walls' (mirror images') force on the particles is what the images feel, reversed;
    // the axis images' likewise.
    const auto &images = ghosts.images();
    for (unsigned int k = 0; k < images.size(); ++k)
      (images[k].axis_only ? rates.axis_force : rates.wall_force) -= rates.force[n_real + k];
  }

  template <int dim>
  TimeStep RiemannHydro<dim>::stable_time_step(const ParticleData<dim> &particles,
                                               const Rates<dim> &       rates) const
  {
    // The smallest of each limit and the first particle that sets it (a blocked reduction:
    // the same particle for any number of threads).
    struct Limits
    {
      double       dt_cfl = std::numeric_limits<double>::max(), dt_rho = dt_cfl;
      unsigned int i_cfl = 0, i_rho = 0;
    };
    const Limits limits = base::blocked_reduce(
      particles.n_real, 4096, Limits(),
      [&](const std::size_t begin, const std::size_t end, Limits &l) {
        for (unsigned int i = begin; i < end; ++i)
          {
            const double signal = particles.sound_speed[i] + particles.velocity[i].norm();
            const double dt = parameters.cfl * particles.smoothing_length[i] / std::max(signal, 1e-300);
            if (dt < l.dt_cfl)
              {
                l.dt_cfl = dt;
                l.i_cfl  = i;
              }
            const double rate = std::abs(rates.density_rate[i]) / particles.density[i];
            if (rate > 0.0 && parameters.density_change / rate < l.dt_rho)
              {
                l.dt_rho = parameters.density_change / rate;
                l.i_rho  = i;
              }
          }
      },
      [](Limits &total, const Limits &l) {
        if (l.dt_cfl < total.dt_cfl)
          {
            total.dt_cfl = l.dt_cfl;
            total.i_cfl  = l.i_cfl;
          }
        if (l.dt_rho < total.dt_rho)
          {
            total.dt_rho = l.dt_rho;
            total.i_rho  = l.i_rho;
          }
      });
    const double       dt_cfl = limits.dt_cfl, dt_rho = limits.dt_rho;
    const unsigned int i_cfl = limits.i_cfl, i_rho = limits.i_rho;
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
