#include <base/parallel.h>
#include <base/simd.h>
#include <sph/kernel.h>
#include <sph/pair_kernels.h>
#include <sph/riemann_contact.h>
#include <sph/riemann_hydro.h>

#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <type_traits>

namespace sphfem::sph
{
  namespace
  {
    /// S e for the deviator and a unit vector e (in 2D in the plane: xz = yz = 0 there).
    template <int dim>
    Vector<dim> traction_of(const materials::Deviator &s, const Vector<dim> &e)
    {
      Vector<dim> t;
      if constexpr (dim == 1)
        t[0] = s.xx * e[0];
      else if constexpr (dim == 2)
        {
          t[0] = s.xx * e[0] + s.xy * e[1];
          t[1] = s.xy * e[0] + s.yy * e[1];
        }
      else
        {
          t[0] = s.xx * e[0] + s.xy * e[1] + s.xz * e[2];
          t[1] = s.xy * e[0] + s.yy * e[1] + s.yz * e[2];
          t[2] = s.xz * e[0] + s.yz * e[1] + s.zz * e[2];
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
      {
        const materials::ShockLaw law = m.shock_law();
        shock_speeds.push_back({law.slope, law.quadratic ? 1.0 : 0.0});
        any_quadratic_shock_law = any_quadratic_shock_law || law.quadratic;
      }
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
    if (distribution)
      h_max = distribution->max(h_max);
    const double       support     = CubicSpline<dim>::support;
    const unsigned int n_interface = interface ? interface->size() : 0;
    const bool         search      = !neighbour_list_valid(particles, n_interface);
    if (search)
      skin_length = skin_for(h_max);
    // On MPI the other ranks' particles within reach (a new halo at a search, else the same
    // particles' present state): twice the list's radius, so that the gradients of a halo
    // particle next to an owned one come out of a complete support (sph/distribution.h).
    owned_end = particles.n_real;
    if (distribution)
      {
        if (search)
          distribution->build_halo(particles, 2.0 * (support * h_max + skin_length));
        else
          distribution->update_halo(particles);
      }
    physical_end = particles.size();
    if (search)
      {
        // Images of every particle that can come within the support of a wall before the
        // next search.
        ghosts.create(particles, support * h_max + skin_length, physical_end);
      }
    else
      ghosts.refresh(particles);
    interface_begin = particles.size();
    if (interface)
      for (unsigned int k = 0; k < interface->size(); ++k)
        particles.add_prescribed(interface->position[k], interface->velocity[k],
                                 interface->density[k], interface->pressure[k],
                                 interface->sound_speed[k], interface->volume[k],
                                 interface->smoothing_length[k], interface->deviator[k],
                                 interface->material[k], interface->body[k]);

    const unsigned int n = particles.size();
    if (search)
      {
        cells.find_pairs(particles.position, particles.smoothing_length, n, support, periodicity,
                         pairs, skin_length);
        build_incidence(particles);
        list_valid       = true;
        list_n_real      = particles.n_real;
        list_n_interface = n_interface;
        reference_position.assign(particles.position.begin(), particles.position.begin() + particles.n_real);
        reference_h.assign(particles.smoothing_length.begin(),
                           particles.smoothing_length.begin() + particles.n_real);
        for (unsigned int k = 0; k < n_interface; ++k)
          {
            reference_position.push_back(interface->position[k]);
            reference_h.push_back(interface->smoothing_length[k]);
          }
        ++n_searches;
      }

    geometry.resize(pairs.size());
    pair_active.resize(pairs.size());
    {
      // Position and smoothing length packed per particle: one cache line a particle.
      site.resize(n);
      base::parallel_for(n, [&](const unsigned int s) {
          site[s] = {particles.position[s], particles.smoothing_length[s]};
        }, 4096);
      // Two pairs at a time (base/simd.h: the same bits as one at a time).
      const auto store = [&](const std::size_t k, const std::array<double, dim> &e, const double d,
                             const double g) {
        PairGeometry &out = geometry[k];
        for (unsigned int c = 0; c < dim; ++c)
          out.e[c] = e[c];
        out.d          = d;
        out.g          = g;
        pair_active[k] = g > 0.0;
      };
      base::for_each_block(pairs.size(), 2048, [&](const std::size_t begin, const std::size_t end) {
          std::size_t k = begin;
          if constexpr (base::have_pack2)
            for (; k + 1 < end; k += 2)
              {
                const Site &a = site[pairs[k].i], &b = site[pairs[k].j];
                const Site &c = site[pairs[k + 1].i], &f = site[pairs[k + 1].j];
                std::array<base::Pack2, dim> r, e;
                for (unsigned int q = 0; q < dim; ++q)
                  r[q] = base::from_lanes<base::Pack2>(b.x[q], f.x[q]) - base::from_lanes<base::Pack2>(a.x[q], c.x[q]);
                base::Pack2 d, g;
                pair_geometry<dim>(r, base::from_lanes<base::Pack2>(a.h, c.h) + base::from_lanes<base::Pack2>(b.h, f.h),
                                   periodicity, e, d, g);
                for (unsigned int lane = 0; lane < 2; ++lane)
                  {
                    std::array<double, dim> el;
                    for (unsigned int q = 0; q < dim; ++q)
                      el[q] = base::lane(e[q], lane);
                    store(k + lane, el, base::lane(d, lane), base::lane(g, lane));
                  }
              }
          for (; k < end; ++k)
            {
              const Site &            si = site[pairs[k].i], &sj = site[pairs[k].j];
              std::array<double, dim> r, e;
              for (unsigned int q = 0; q < dim; ++q)
                r[q] = sj.x[q] - si.x[q];
              double d, g;
              pair_geometry<dim>(r, si.h + sj.h, periodicity, e, d, g);
              store(k, e, d, g);
            }
        });
    }
    select_active_pairs();

    // Per-particle factors of the solid contact and of the tensile remedy (ghosts included).
    if (any_strength)
      {
        // Packed per particle (as PairNode): the deviator, its gradients (compute_gradients())
        // and the shear impedance.
        solid_node.resize(n);
        base::parallel_for(n, [&](const unsigned int i) {
            const auto &model   = strength[particles.material[i]];
            SolidNode & sn      = solid_node[i];
            sn.s                = particles.deviator[i];
            sn.gs               = DeviatorGradient();
            sn.shear_impedance  = model.has_strength() && !particles.failed[i] ?
                                    std::sqrt(particles.density[i] * model.shear_modulus) : 0.0;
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

    pack_nodes(particles);
    if (parameters.reconstruction == Reconstruction::second_order)
      {
        compute_gradients(particles);
        if (any_strength)
          compute_pair_fluxes<true, true>(particles);
        else
          compute_pair_fluxes<true, false>(particles);
      }
    else if (any_strength)
      compute_pair_fluxes<false, true>(particles);
    else
      compute_pair_fluxes<false, false>(particles);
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
            if (i >= physical_end && (!own_stress || i < interface_begin))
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
      gather_interface_rates();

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
  bool RiemannHydro<dim>::neighbour_list_valid(const ParticleData<dim> &particles,
                                               const unsigned int       n_interface) const
  {
    bool changed = !list_valid || skin_length <= 0.0 || particles.n_real != list_n_real ||
                   n_interface != list_n_interface || particles.size() != particles.n_real;
    if (distribution)
      changed = distribution->any(changed);
    if (changed)
      return false;
    // The particles' displacements dx since the search and the growth of their supports
    // (maxima: the same for any number of threads). Two particles' distance has changed by at
    // most |dx_i - dx_j|, which is bounded by 2 max |dx| and by the diagonal of the box that
    // holds all dx (a body that moves as a whole keeps its list).
    struct Motion
    {
      double      dx2 = 0.0, dh = 0.0;
      Vector<dim> lo, hi;
      Motion()
      {
        for (unsigned int d = 0; d < dim; ++d)
          {
            lo[d] = std::numeric_limits<double>::max();
            hi[d] = -std::numeric_limits<double>::max();
          }
      }
    };
    const unsigned int n_real = particles.n_real;
    const Motion       motion = base::blocked_reduce(
      n_real + n_interface, 4096, Motion(),
      [&](const std::size_t begin, const std::size_t end, Motion &m) {
        for (std::size_t i = begin; i < end; ++i)
          {
            const bool         real = i < n_real;
            const Vector<dim> &x    = real ? particles.position[i] : interface->position[i - n_real];
            const double       h = real ? particles.smoothing_length[i] : interface->smoothing_length[i - n_real];
            const Vector<dim>  dx = periodicity.separation(reference_position[i], x);
            m.dx2 = std::max(m.dx2, dx.norm_square());
            m.dh  = std::max(m.dh, h - reference_h[i]);
            for (unsigned int d = 0; d < dim; ++d)
              {
                m.lo[d] = std::min(m.lo[d], dx[d]);
                m.hi[d] = std::max(m.hi[d], dx[d]);
              }
          }
      },
      [](Motion &total, const Motion &m) {
        total.dx2 = std::max(total.dx2, m.dx2);
        total.dh  = std::max(total.dh, m.dh);
        for (unsigned int d = 0; d < dim; ++d)
          {
            total.lo[d] = std::min(total.lo[d], m.lo[d]);
            total.hi[d] = std::max(total.hi[d], m.hi[d]);
          }
      });
    double dx = std::sqrt(motion.dx2), dh = motion.dh;
    Vector<dim> lo = motion.lo, hi = motion.hi;
    if (distribution)
      {
        // The maxima and minima of all ranks (exact: the decision of one rank).
        dx = distribution->max(dx);
        dh = distribution->max(dh);
        for (unsigned int d = 0; d < dim; ++d)
          {
            lo[d] = distribution->min(lo[d]);
            hi[d] = distribution->max(hi[d]);
          }
      }
    const double approach = std::min(2.0 * dx, (hi - lo).norm());
    return approach + CubicSpline<dim>::support * dh < skin_length;
  }

  template <int dim>
  double RiemannHydro<dim>::skin_for(const double h_max) const
  {
    double skin = parameters.neighbour_skin * h_max;
    for (unsigned int d = 0; d < dim; ++d)
      if (periodicity.period[d] > 0.0)
        skin = std::min(skin, std::max(0.0, 0.49 * periodicity.period[d] - CubicSpline<dim>::support * h_max));
    return skin;
  }

  template <int dim>
  void RiemannHydro<dim>::restore_neighbour_list(const ParticleData<dim> &particles)
  {
    if (!list_valid)
      return;
    const unsigned int n_real = particles.n_real;
    AssertThrow(reference_position.size() == reference_h.size() && reference_h.size() >= n_real,
                dealii::ExcMessage("the checkpoint's neighbour list does not fit its particles"));
    // The particles as they were at the search: their positions and smoothing lengths then.
    ParticleData<dim> at_search = particles;
    double            h_max     = 0.0;
    for (unsigned int i = 0; i < n_real; ++i)
      {
        at_search.position[i]         = reference_position[i];
        at_search.smoothing_length[i] = reference_h[i];
        h_max                         = std::max(h_max, reference_h[i]);
      }
    if (distribution)
      h_max = distribution->max(h_max);
    skin_length = skin_for(h_max);
    owned_end   = n_real;
    if (distribution)
      distribution->build_halo(at_search, 2.0 * (CubicSpline<dim>::support * h_max + skin_length));
    physical_end = at_search.size();
    ghosts.create(at_search, CubicSpline<dim>::support * h_max + skin_length, physical_end);
    for (std::size_t k = n_real; k < reference_position.size(); ++k)
      at_search.add_prescribed(reference_position[k], Vector<dim>(), 1.0, 0.0, 0.0, 0.0, reference_h[k],
                               materials::Deviator(), 0, 0);
    cells.find_pairs(at_search.position, at_search.smoothing_length, at_search.size(),
                     CubicSpline<dim>::support, periodicity, pairs, skin_length);
    build_incidence(at_search);
    list_n_real      = n_real;
    list_n_interface = static_cast<unsigned int>(reference_position.size() - n_real);
  }

  template <int dim>
  void RiemannHydro<dim>::build_incidence(const ParticleData<dim> &particles)
  {
    // Every particle's key (see the file's documentation): a real particle's id, a wall
    // image's (1, source id, walls), an interface particle's (2, index). A pair is oriented
    // key_i < key_j and a particle's pairs are summed in the order of the other particles'
    // keys: the same bits on any number of threads or ranks and for any numbering.
    const unsigned int n = particles.size();
    key.resize(n);
    for (unsigned int s = 0; s < physical_end; ++s)
      key[s] = particles.id[s];
    const auto &images = ghosts.images();
    for (unsigned int k = 0; k < images.size(); ++k)
      key[physical_end + k] = (std::uint64_t(1) << 62) | (std::uint64_t(particles.id[images[k].source]) << 8) |
                              (std::uint64_t(images[k].upper_mask) << 4) | images[k].mirror_mask;
    for (unsigned int s = physical_end + images.size(); s < n; ++s)
      key[s] = (std::uint64_t(2) << 62) | (s - physical_end - images.size());

    // The list sorted by the lower index (a counting sort), for the pair loop's locality.
    cursor.assign(n + 1, 0);
    for (auto &pair : pairs)
      {
        if (key[pair.i] > key[pair.j])
          std::swap(pair.i, pair.j);
        ++cursor[std::min(pair.i, pair.j) + 1];
      }
    for (unsigned int i = 0; i < n; ++i)
      cursor[i + 1] += cursor[i];
    {
      std::vector<Pair> sorted(pairs.size());
      for (const auto &pair : pairs)
        sorted[cursor[std::min(pair.i, pair.j)]++] = pair;
      pairs.swap(sorted);
    }
    // For every particle the pairs it belongs to, in the order of the other particles' keys.
    incidence_start.assign(n + 1, 0);
    for (const auto &pair : pairs)
      {
        ++incidence_start[pair.i + 1];
        ++incidence_start[pair.j + 1];
      }
    for (unsigned int i = 0; i < n; ++i)
      incidence_start[i + 1] += incidence_start[i];
    incidence.resize(2 * pairs.size());
    active_incidence.resize(2 * pairs.size());
    n_active.assign(n, 0);
    n_lower.assign(n, 0);
    cursor.assign(incidence_start.begin(), incidence_start.end() - 1);
    for (std::size_t k = 0; k < pairs.size(); ++k)
      {
        const unsigned int kk = static_cast<unsigned int>(k);
        incidence[cursor[pairs[k].i]++] = {kk | 0x80000000u, pairs[k].j};
        incidence[cursor[pairs[k].j]++] = {kk, pairs[k].i};
      }
    // Sorted with the keys beside the records (no lookup per comparison); the keys are
    // distinct, so the order is unique.
    base::for_each_block(n, 1024, [&](const std::size_t begin, const std::size_t end) {
        std::vector<std::pair<std::uint64_t, Incidence>> keyed;
        for (std::size_t s = begin; s < end; ++s)
          {
            keyed.clear();
            for (unsigned int a = incidence_start[s]; a < incidence_start[s + 1]; ++a)
              keyed.emplace_back(key[incidence[a].other], incidence[a]);
            std::sort(keyed.begin(), keyed.end(),
                      [](const auto &a, const auto &b) { return a.first < b.first; });
            for (unsigned int a = incidence_start[s]; a < incidence_start[s + 1]; ++a)
              incidence[a] = keyed[a - incidence_start[s]].second;
          }
      });
  }

  template <int dim>
  void RiemannHydro<dim>::select_active_pairs()
  {
    base::parallel_for(n_active.size(), [&](const unsigned int s) {
        unsigned int c = incidence_start[s], lower = 0;
        for (unsigned int a = incidence_start[s]; a < incidence_start[s + 1]; ++a)
          {
            active_incidence[c] = incidence[a];
            const unsigned int active = pair_active[incidence[a].k()];
            c += active;
            lower += active & !incidence[a].i_side();
          }
        n_active[s] = c - incidence_start[s];
        n_lower[s]  = lower;
      }, 2048);
  }

  template <int dim>
  void RiemannHydro<dim>::compute_moments(const ParticleData<dim> &particles)
  {
    moment.resize(particles.size());
    const bool own_stress = interface && interface->own_stress;
    base::parallel_for(particles.size(), [&](const unsigned int s) {
        Matrix<dim> m;
        for (unsigned int a = incidence_start[s]; a < incidence_start[s] + n_active[s]; ++a)
          {
            const unsigned int k     = active_incidence[a].k();
            const unsigned int other = active_incidence[a].other;
            if (own_stress && s >= interface_begin && other >= physical_end && other < interface_begin)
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
    return invert_moment(moment[i], inverse);
  }

  template <int dim>
  bool RiemannHydro<dim>::invert_moment(const Matrix<dim> &m, Matrix<dim> &inverse)
  {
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
  void RiemannHydro<dim>::pack_nodes(const ParticleData<dim> &particles)
  {
    // What the pair loops read of a particle, packed (one or two cache lines instead of one
    // from each of a dozen arrays); the gradients are added by compute_gradients().
    node.resize(particles.size());
    base::parallel_for(particles.size(), [&](const unsigned int s) {
        PairNode &n = node[s];
        n.v         = particles.velocity[s];
        n.p         = particles.pressure[s];
        n.c         = particles.sound_speed[s];
        n.rho       = particles.density[s];
        n.vol       = particles.volume[s];
        n.grad_p    = Vector<dim>();
        n.grad_v    = Matrix<dim>();
        n.material  = particles.material[s];
        n.body      = particles.body[s];
        n.failed    = particles.failed[s];
      }, 4096);

  }

  template <int dim>
  void RiemannHydro<dim>::compute_gradients(const ParticleData<dim> &particles)
  {
    const unsigned int n = particles.size();
    moment.resize(n);

    // Gathered per particle over its pairs (in pair order), so particles are independent; the
    // kernel-gradient moment M in the same pass.
    // Interface particles with their own stress leave out their pairs with ghosts (which
    // carry no force): their sums see the layer's particles and the real ones only.
    const bool own_stress = interface && interface->own_stress;
    base::parallel_for(n, [&](const unsigned int s) {
        Vector<dim>      gp;
        Matrix<dim>      gv, m;
        DeviatorGradient gs;
        const bool       skip_ghosts = own_stress && s >= interface_begin;
        for (unsigned int a = incidence_start[s]; a < incidence_start[s] + n_active[s]; ++a)
          {
            const unsigned int k = active_incidence[a].k(), other = active_incidence[a].other;
            const bool         s_is_i = active_incidence[a].i_side();
            const unsigned int i = s_is_i ? s : other, j = s_is_i ? other : s;
            if (skip_ghosts && other >= physical_end && other < interface_begin)
              continue;
            const PairNode &   no = node[other];
            const double       vo = no.vol;
            const Vector<dim>  gw = geometry[k].g * geometry[k].e; // grad_i W_ij = -grad_j W_ij
            // The moment M (as compute_moments() sums it).
            m += vo * (dealii::outer_product(geometry[k].e, geometry[k].e) * (geometry[k].d * geometry[k].g));

            // The differences as the pair (i < j) sees them: p_j - p_i on both sides.
            const PairNode &ns = node[s];
            const double    dp = s_is_i ? no.p - ns.p : ns.p - no.p;
            gp += (vo * dp) * gw;
            gv += vo * dealii::outer_product(s_is_i ? Vector<dim>(no.v - ns.v) : Vector<dim>(ns.v - no.v), gw);
            if (any_strength)
              {
                const auto &si = solid_node[i].s, &sj = solid_node[j].s;
                gs.xx += (vo * (sj.xx - si.xx)) * gw;
                gs.yy += (vo * (sj.yy - si.yy)) * gw;
                gs.xy += (vo * (sj.xy - si.xy)) * gw;
                if constexpr (dim == 3)
                  {
                    gs.zz += (vo * (sj.zz - si.zz)) * gw;
                    gs.xz += (vo * (sj.xz - si.xz)) * gw;
                    gs.yz += (vo * (sj.yz - si.yz)) * gw;
                  }
              }
          }
        moment[s]      = m;
        node[s].grad_p = gp;
        node[s].grad_v = gv;
        if (any_strength)
          solid_node[s].gs = gs;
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
        if (i >= physical_end && i < interface_begin)
          return; // wall ghosts: mirrored below
        Matrix<dim> inv;
        const double trace = dealii::trace(moment[i]);
        if (corrected && i < corrected_end && !particles.failed[i] && trace > 0.0 &&
            dealii::determinant(moment[i]) > 0.25 * std::pow(trace / dim, dim))
          correction[i] = dealii::invert(moment[i]);
        if (invert_moment(i, inv))
          {
            node[i].grad_p = inv * node[i].grad_p;
            node[i].grad_v = node[i].grad_v * inv;
            if (any_strength)
              {
                DeviatorGradient &gs = solid_node[i].gs;
                gs.xx                = inv * gs.xx;
                gs.yy                = inv * gs.yy;
                gs.xy                = inv * gs.xy;
                if constexpr (dim == 3)
                  {
                    gs.zz = inv * gs.zz;
                    gs.xz = inv * gs.xz;
                    gs.yz = inv * gs.yz;
                  }
              }
          }
      });
    // Ghosts carry the mirrored gradients of their sources.
    const auto &images = ghosts.images();
    for (unsigned int k = 0; k < images.size(); ++k)
      {
        const unsigned int g = physical_end + k;
        node[g].grad_p = WallGhosts<dim>::mirror(node[images[k].source].grad_p, images[k].mirror_mask);
        node[g].grad_v = WallGhosts<dim>::mirror_velocity_gradient(node[images[k].source].grad_v, images[k]);
        if (corrected)
          correction[g] = WallGhosts<dim>::mirror(correction[images[k].source], images[k].mirror_mask);
        if (any_strength)
          {
            const unsigned int mask = images[k].mirror_mask;
            const auto &       src  = solid_node[images[k].source].gs;
            DeviatorGradient & dst  = solid_node[g].gs;
            dst.xx                  = WallGhosts<dim>::mirror(src.xx, mask);
            dst.yy                  = WallGhosts<dim>::mirror(src.yy, mask);
            // S_ab flips sign under a mirror in one of a, b (as the ghost's S_ab does; a
            // clamped image keeps it).
            const bool clamped = images[k].clamped;
            const auto sign    = [&](const unsigned int a, const unsigned int b) {
              return dim >= 2 && !clamped && mirror_flips(mask, a, b) ? -1.0 : 1.0;
            };
            dst.xy = sign(0, 1) * WallGhosts<dim>::mirror(src.xy, mask);
            if constexpr (dim == 3)
              {
                dst.zz = WallGhosts<dim>::mirror(src.zz, mask);
                dst.xz = sign(0, 2) * WallGhosts<dim>::mirror(src.xz, mask);
                dst.yz = sign(1, 2) * WallGhosts<dim>::mirror(src.yz, mask);
              }
          }
      }
  }

  template <int dim>
  template <bool second_order, bool with_strength>
  void RiemannHydro<dim>::compute_pair_fluxes(const ParticleData<dim> &particles)
  {
    // A compile-time copy of the member (it is true exactly when with_strength is): the
    // fluid loop carries none of the solids' code.
    constexpr bool any_strength = with_strength;
    const auto &x = particles.position;
    const auto &h = particles.smoothing_length;

    const bool   shock_impedance = parameters.impedance == Impedance::shock;
    const bool   low_dissipation = parameters.dissipation == Dissipation::low;
    const bool   use_minmod      = parameters.limiter == Limiter::minmod;
    const bool   rz              = dim == 2 && parameters.axisymmetric;
    const bool   remedy          = parameters.artificial_stress > 0.0;
    const double eta             = parameters.smoothing_factor;
    const double shock_switch    = parameters.shock_switch;
    // Real here: owned and halo particles (the halo's fluxes are not used, but its pairs
    // with owned particles are exactly those of their owner).
    const unsigned int n_real    = physical_end;
    const unsigned int interface_begin = this->interface_begin;
    const auto &       images          = ghosts.images();
    // Pairs of two interface particles carry force when these keep a stress of their own.
    const bool own_stress = interface && interface->own_stress;

    const bool corrected_continuity = second_order && parameters.corrected_continuity;
    pair_flux.resize(pairs.size());
    if (any_strength)
      pair_velocity.resize(pairs.size());
    // The contact solution of the pair k within the support.
    const auto flux_of = [&](const unsigned int k) __attribute__((always_inline)) {
        const unsigned int i = pairs[k].i, j = pairs[k].j;
        const PairNode &   ni = node[i], &nj = node[j];
        const Vector<dim> &e  = geometry[k].e;
        const double       g  = geometry[k].g;
        const Vector<dim>  r = geometry[k].d * e; // r_j - r_i

        const double ui = ni.v * e, uj = nj.v * e;
        double       ul = ui, ur = uj, pl = ni.p, pr = nj.p;
        materials::Deviator dev_l, dev_r;
        if (any_strength)
          {
            dev_l = solid_node[i].s;
            dev_r = solid_node[j].s;
          }
        Vector<dim>         vel_l = ni.v, vel_r = nj.v; // for the tangential problem
        if constexpr (second_order)
          {
            const bool strong = shock_switch > 0.0 && (ui - uj) > shock_switch * std::min(ni.c, nj.c);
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
                const DeviatorGradient &gsi = solid_node[i].gs, &gsj = solid_node[j].gs;
                reconstruct(dev_l.xx, dev_r.xx, gsi.xx, gsj.xx);
                // The velocity vector too: at first order the tangential velocity jump
                // Z_s (w_j - w_i) / 2 is a shear viscosity of order h (it halved, not divided
                // by eight, when the spacing was halved).
                const Vector<dim> gvi = ni.grad_v * r, gvj = nj.grad_v * r;
                for (unsigned int c = 0; c < dim; ++c)
                  {
                    const double d = nj.v[c] - ni.v[c];
                    vel_l[c] += 0.5 * (use_minmod ? minmod(gvi[c], d) : van_leer(gvi[c], d));
                    vel_r[c] -= 0.5 * (use_minmod ? minmod(gvj[c], d) : van_leer(gvj[c], d));
                  }
                if constexpr (dim >= 2)
                  {
                    reconstruct(dev_l.yy, dev_r.yy, gsi.yy, gsj.yy);
                    reconstruct(dev_l.xy, dev_r.xy, gsi.xy, gsj.xy);
                  }
                if constexpr (dim == 3)
                  {
                    reconstruct(dev_l.zz, dev_r.zz, gsi.zz, gsj.zz);
                    reconstruct(dev_l.xz, dev_r.xz, gsi.xz, gsj.xz);
                    reconstruct(dev_l.yz, dev_r.yz, gsi.yz, gsj.yz);
                  }
              }
            if (!strong)
              {
                const double dp  = nj.p - ni.p;
                const double du  = uj - ui;
                const double spi = ni.grad_p * r, spj = nj.grad_p * r;
                const double sui = e * (ni.grad_v * r), suj = e * (nj.grad_v * r);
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
                  {
                    sigma_bar[2][2] += 0.5 * (dev_l.zz + dev_r.zz);
                    sigma_bar[0][2] += 0.5 * (dev_l.xz + dev_r.xz);
                    sigma_bar[1][2] += 0.5 * (dev_l.yz + dev_r.yz);
                    sigma_bar[2][0] = sigma_bar[0][2];
                    sigma_bar[2][1] = sigma_bar[1][2];
                  }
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
            star = shock_contact(ul, pl, ni.rho, ni.c, shock_speeds[ni.material], ur, pr, nj.rho, nj.c,
                                 shock_speeds[nj.material], parameters.shock_passes,
                                 any_quadratic_shock_law, zi, zj);
          }
        else
          {
            zi   = ni.rho * ni.c;
            zj   = nj.rho * nj.c;
            star = acoustic_contact(ul, pl, zi, ur, pr, zj);
          }
        if (low_dissipation)
          star.pressure = low_dissipation_pressure(ul, pl, zi, ur, pr, zj, 0.5 * (ni.c + nj.c));
        if (remedy)
          {
            const double h_ij = 0.5 * (h[i] + h[j]);
            const double f    = CubicSpline<dim>::value(geometry[k].d, h_ij) /
                             CubicSpline<dim>::value(h_ij / eta, h_ij);
            star.pressure += (artificial[i] + artificial[j]) * std::pow(f, parameters.artificial_stress_exponent);
          }

        // Different bodies, or a failed particle: compression only, no shear.
        const unsigned int bi = ni.body, bj = nj.body;
        const bool unbonded = (bi != bj && (bond_group.empty() || bond_group[bi] != bond_group[bj])) ||
                              ni.failed || nj.failed;
        if (unbonded && star.pressure < 0.0)
          star.pressure = 0.0;

        Vector<dim> traction = -star.pressure * e;
        Vector<dim> v_star   = star.velocity * e;
        if (any_strength)
          {
            const Vector<dim> wi = vel_l - (vel_l * e) * e, wj = vel_r - (vel_r * e) * e;
            const double      zsi = solid_node[i].shear_impedance, zsj = solid_node[j].shear_impedance;
            if (!unbonded && zsi + zsj > 0.0)
              {
                const double inv = 1.0 / (zsi + zsj);
                v_star += (zsi * wi + zsj * wj + tau_j - tau_i) * inv;
                traction += (zsj * tau_i + zsi * tau_j + zsi * zsj * (wj - wi)) * inv;
              }
            else
              v_star += 0.5 * (wi + wj);
          }

        double weight = 2.0 * ni.vol * nj.vol * g;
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
        const unsigned int other = j; // the pair's image or interface particle, if any (keys)
        PairFlux &         out   = pair_flux[k];
        out.force                = f;
        if (other >= interface_begin)
          out.power = own_stress ? f * v_star : f * interface->work_velocity[other - interface_begin];
        else if (other >= n_real && images[other - n_real].clamped)
          out.power = 0.0;
        else
          out.power = f * v_star;
        if (any_strength)
          pair_velocity[k] = v_star;

        // The continuity equation's terms of both sides (summed by gather_rates()).
        if (corrected_continuity)
          {
            // drho_s/dt = -rho_s tr(L_s B_s), L_s = 2 sum_j V_j g (v*_sj - v_s) (x) e_sj:
            // the divergence of the contact velocities with the corrected kernel gradient
            // B_s e g, exact for a linear velocity field. The plain sum is off by the kernel's
            // moment on a lattice (1 - 1.2 % in 1D at eta 1.2 - 1.5), a relative error in the
            // volume change that does not shrink with the spacing: on Sod the contact and the
            // shock lagged 0.004 - 0.005 at every resolution. v*'s tangential part: the solid
            // contact's, else the mean of the two particles'.
            const Vector<dim> vs =
              any_strength ? v_star :
                             Vector<dim>(star.velocity * e + 0.5 * ((ni.v + nj.v) - ((ni.v + nj.v) * e) * e));
            out.density_rate_i = -2.0 * ni.rho * nj.vol * g * ((vs - ni.v) * (correction[i] * e));
            out.density_rate_j = 2.0 * nj.rho * ni.vol * g * ((vs - nj.v) * (correction[j] * e));
          }
        else
          {
            out.density_rate_i = 2.0 * ni.rho * nj.vol * (ui - star.velocity) * g;
            out.density_rate_j = 2.0 * nj.rho * ni.vol * (star.velocity - uj) * g;
          }
      };
    // The fluid without the artificial stress has a faster form: fluid_pair_flux(), two pairs
    // at once (acoustic or two-shock impedances, plain or corrected forces and continuity).
    const bool plain_fluid = !any_strength && !remedy;
    const bool corrected_forces = second_order && parameters.corrected_forces;
    const FluidFluxOptions fluid_options{use_minmod,       low_dissipation,         rz,
                                         shock_switch,     shock_impedance,         parameters.shock_passes,
                                         any_quadratic_shock_law, corrected_forces, corrected_continuity};
    // The kernel corrections of the pair's particles, where the options take them.
    const bool with_correction = corrected_forces || corrected_continuity;
    // The FluidPair of the pairs kk[0] (lane 0) and kk[1] (lane 1), of type T (that of tag);
    // T = double takes kk[0].
    const auto pack_fluid_pair = [&](const auto tag, const std::array<unsigned int, 2> &kk)
      __attribute__((always_inline)) {
        using T                   = std::decay_t<decltype(tag)>;
        const auto          two   = [](const double a, const double b) { return base::from_lanes<T>(a, b); };
        const Pair &        p0    = pairs[kk[0]], &p1 = pairs[kk[1]];
        const PairNode &    a     = node[p0.i], &b = node[p0.j], &c = node[p1.i], &f = node[p1.j];
        const PairGeometry &g0    = geometry[kk[0]], &g1 = geometry[kk[1]];
        const auto          loose = [&](const PairNode &ni, const PairNode &nj) {
          return (ni.body != nj.body && (bond_group.empty() || bond_group[ni.body] != bond_group[nj.body])) ||
                 ni.failed || nj.failed;
        };
        FluidPair<dim, T> q;
        for (unsigned int m = 0; m < dim; ++m)
          {
            q.e[m]   = two(g0.e[m], g1.e[m]);
            q.v_i[m] = two(a.v[m], c.v[m]);
            q.v_j[m] = two(b.v[m], f.v[m]);
          }
        q.d     = two(g0.d, g1.d);
        q.g     = two(g0.g, g1.g);
        q.p_i   = two(a.p, c.p);
        q.p_j   = two(b.p, f.p);
        q.c_i   = two(a.c, c.c);
        q.c_j   = two(b.c, f.c);
        q.rho_i = two(a.rho, c.rho);
        q.rho_j = two(b.rho, f.rho);
        q.vol_i = two(a.vol, c.vol);
        q.vol_j = two(b.vol, f.vol);
        if constexpr (second_order)
          for (unsigned int m = 0; m < dim; ++m)
            {
              q.grad_p_i[m] = two(a.grad_p[m], c.grad_p[m]);
              q.grad_p_j[m] = two(b.grad_p[m], f.grad_p[m]);
              for (unsigned int n = 0; n < dim; ++n)
                {
                  q.grad_v_i[m * dim + n] = two(a.grad_v[m][n], c.grad_v[m][n]);
                  q.grad_v_j[m * dim + n] = two(b.grad_v[m][n], f.grad_v[m][n]);
                }
            }
        q.contact_radius = rz ? two(0.5 * (x[p0.i][0] + x[p0.j][0]), 0.5 * (x[p1.i][0] + x[p1.j][0])) : T(1.0);
        q.unbonded       = two(loose(a, b) ? 1.0 : 0.0, loose(c, f) ? 1.0 : 0.0);
        if (shock_impedance)
          {
            const ShockSpeed<double> &la = shock_speeds[a.material], &lb = shock_speeds[b.material],
                                     &lc = shock_speeds[c.material], &lf = shock_speeds[f.material];
            q.shock_i = {two(la.slope, lc.slope), two(la.quadratic, lc.quadratic)};
            q.shock_j = {two(lb.slope, lf.slope), two(lb.quadratic, lf.quadratic)};
          }
        if (with_correction)
          for (unsigned int m = 0; m < dim; ++m)
            for (unsigned int n = 0; n < dim; ++n)
              {
                q.b_i[m * dim + n] = two(correction[p0.i][m][n], correction[p1.i][m][n]);
                q.b_j[m * dim + n] = two(correction[p0.j][m][n], correction[p1.j][m][n]);
              }
        return q;
      };
    // The same for two pairs of one first particle s, whose side is already packed in q_s
    // (broadcast): only the second particles, the geometry and the bonds vary.
    const auto pack_fluid_pair_of = [&](const FluidPair<dim, base::Pack2> &q_s,
                                        const std::array<unsigned int, 2> &kk) __attribute__((always_inline)) {
        using T                   = base::Pack2;
        const auto          two   = [](const double a, const double b) { return base::from_lanes<T>(a, b); };
        const Pair &        p0    = pairs[kk[0]], &p1 = pairs[kk[1]];
        const PairNode &    a     = node[p0.i], &b = node[p0.j], &f = node[p1.j];
        const PairGeometry &g0    = geometry[kk[0]], &g1 = geometry[kk[1]];
        const auto          loose = [&](const PairNode &nj) {
          return (a.body != nj.body && (bond_group.empty() || bond_group[a.body] != bond_group[nj.body])) ||
                 a.failed || nj.failed;
        };
        FluidPair<dim, T> q = q_s;
        for (unsigned int m = 0; m < dim; ++m)
          {
            q.e[m]   = two(g0.e[m], g1.e[m]);
            q.v_j[m] = two(b.v[m], f.v[m]);
          }
        q.d     = two(g0.d, g1.d);
        q.g     = two(g0.g, g1.g);
        q.p_j   = two(b.p, f.p);
        q.c_j   = two(b.c, f.c);
        q.rho_j = two(b.rho, f.rho);
        q.vol_j = two(b.vol, f.vol);
        if constexpr (second_order)
          for (unsigned int m = 0; m < dim; ++m)
            {
              q.grad_p_j[m] = two(b.grad_p[m], f.grad_p[m]);
              for (unsigned int n = 0; n < dim; ++n)
                q.grad_v_j[m * dim + n] = two(b.grad_v[m][n], f.grad_v[m][n]);
            }
        q.contact_radius = rz ? two(0.5 * (x[p0.i][0] + x[p0.j][0]), 0.5 * (x[p1.i][0] + x[p1.j][0])) : T(1.0);
        q.unbonded       = two(loose(b) ? 1.0 : 0.0, loose(f) ? 1.0 : 0.0);
        if (shock_impedance)
          {
            const ShockSpeed<double> &lb = shock_speeds[b.material], &lf = shock_speeds[f.material];
            q.shock_j = {two(lb.slope, lf.slope), two(lb.quadratic, lf.quadratic)};
          }
        if (with_correction)
          for (unsigned int m = 0; m < dim; ++m)
            for (unsigned int n = 0; n < dim; ++n)
              q.b_j[m * dim + n] = two(correction[p0.j][m][n], correction[p1.j][m][n]);
        return q;
      };
    // The solid in 2D likewise (without the artificial stress): solid_pair_flux().
    const bool plain_solid = any_strength && dim == 2 && !remedy;
    // The SolidPair of the pairs kk[0] and kk[1] (type T as pack_fluid_pair()).
    const auto pack_solid_pair = [&](const auto tag, const std::array<unsigned int, 2> &kk)
      __attribute__((always_inline)) {
        using T         = std::decay_t<decltype(tag)>;
        const auto two  = [](const double a, const double b) { return base::from_lanes<T>(a, b); };
        SolidPair<T> q;
        if constexpr (dim == 2)
          {
            static_cast<FluidPair<2, T> &>(q) = pack_fluid_pair(tag, kk);
            const Pair &     p0 = pairs[kk[0]], &p1 = pairs[kk[1]];
            const SolidNode &a = solid_node[p0.i], &b = solid_node[p0.j], &c = solid_node[p1.i],
                            &f = solid_node[p1.j];
            q.s_i  = {two(a.s.xx, c.s.xx), two(a.s.yy, c.s.yy), two(a.s.xy, c.s.xy)};
            q.s_j  = {two(b.s.xx, f.s.xx), two(b.s.yy, f.s.yy), two(b.s.xy, f.s.xy)};
            q.zs_i = two(a.shear_impedance, c.shear_impedance);
            q.zs_j = two(b.shear_impedance, f.shear_impedance);
            if constexpr (second_order)
              for (unsigned int m = 0; m < 2; ++m)
                {
                  q.gs_i[m]     = two(a.gs.xx[m], c.gs.xx[m]);
                  q.gs_i[2 + m] = two(a.gs.yy[m], c.gs.yy[m]);
                  q.gs_i[4 + m] = two(a.gs.xy[m], c.gs.xy[m]);
                  q.gs_j[m]     = two(b.gs.xx[m], f.gs.xx[m]);
                  q.gs_j[2 + m] = two(b.gs.yy[m], f.gs.yy[m]);
                  q.gs_j[4 + m] = two(b.gs.xy[m], f.gs.xy[m]);
                }
          }
        return q;
      };
    // Lane `lane` of a solid flux into the pair k's records.
    const auto store_solid_flux = [&](const auto &flux, const unsigned int lane, const unsigned int k)
      __attribute__((always_inline)) {
        if constexpr (dim == 2)
          {
            PairFlux &out = pair_flux[k];
            for (unsigned int c = 0; c < 2; ++c)
              {
                out.force[c]         = base::lane(flux.force[c], lane);
                pair_velocity[k][c] = base::lane(flux.v_star[c], lane);
              }
            out.power          = base::lane(flux.power, lane);
            out.density_rate_i = base::lane(flux.density_rate_i, lane);
            out.density_rate_j = base::lane(flux.density_rate_j, lane);
          }
      };
    // Every pair within the support by its first particle (the lower key: its pairs are the
    // last of its active incidences), so no pair outside the support is visited. Only pairs
    // with a real particle carry force: a wall image's pairs as first particle are with
    // images and interface particles, an interface particle's with interface particles
    // (force only when these keep a stress of their own); those get zero fluxes.
    base::parallel_for(node.size(), [&](const unsigned int s) {
        const unsigned int begin = incidence_start[s] + n_lower[s];
        const unsigned int end   = incidence_start[s] + n_active[s];
        if (s >= n_real && !(own_stress && s >= interface_begin))
          {
            for (unsigned int a = begin; a < end; ++a)
              {
                pair_flux[active_incidence[a].k()] = {Vector<dim>(), 0.0, 0.0, 0.0};
                if (any_strength)
                  pair_velocity[active_incidence[a].k()] = Vector<dim>();
              }
            return;
          }
        if constexpr (any_strength && dim == 2)
          if (plain_solid)
            {
              // The solid's pairs of two real particles two at a time through
              // solid_pair_flux() (one at a time for the last of an odd count), the others
              // through flux_of().
              unsigned int a = begin;
              while (a < end)
                {
                  if (active_incidence[a].other >= n_real)
                    {
                      flux_of(active_incidence[a].k());
                      ++a;
                      continue;
                    }
                  const unsigned int k0 = active_incidence[a].k();
                  if (base::have_pack2 && a + 1 < end && active_incidence[a + 1].other < n_real)
                    {
                      const unsigned int k1   = active_incidence[a + 1].k();
                      const auto         flux = solid_pair_flux<second_order>(
                        pack_solid_pair(base::Pack2(0.0), {k0, k1}), fluid_options);
                      store_solid_flux(flux, 0, k0);
                      store_solid_flux(flux, 1, k1);
                      a += 2;
                    }
                  else
                    {
                      store_solid_flux(solid_pair_flux<second_order>(pack_solid_pair(0.0, {k0, k0}), fluid_options),
                                       0, k0);
                      ++a;
                    }
                }
              return;
            }
        if (!plain_fluid)
          {
            for (unsigned int a = begin; a < end; ++a)
              flux_of(active_incidence[a].k());
            return;
          }
        // Plain fluid: the pairs of two real particles (the first of s's, by their keys) two
        // at a time through fluid_pair_flux(), the same bits as one at a time; the pairs with
        // wall images and interface particles (other contact powers) through flux_of().
        unsigned int a = begin;
        if constexpr (base::have_pack2)
          {
            // s is the first particle of all these pairs: its side of the packs, once.
            FluidPair<dim, base::Pack2> q_s{};
            const PairNode &            ns = node[s];
            for (unsigned int m = 0; m < dim; ++m)
              {
                q_s.v_i[m]    = base::Pack2(ns.v[m]);
                q_s.grad_p_i[m] = base::Pack2(ns.grad_p[m]);
                for (unsigned int n = 0; n < dim; ++n)
                  q_s.grad_v_i[m * dim + n] = base::Pack2(ns.grad_v[m][n]);
              }
            q_s.p_i   = base::Pack2(ns.p);
            q_s.c_i   = base::Pack2(ns.c);
            q_s.rho_i = base::Pack2(ns.rho);
            q_s.vol_i = base::Pack2(ns.vol);
            q_s.shock_i = {base::Pack2(shock_speeds[ns.material].slope),
                           base::Pack2(shock_speeds[ns.material].quadratic)};
            if (with_correction)
              for (unsigned int m = 0; m < dim; ++m)
                for (unsigned int n = 0; n < dim; ++n)
                  q_s.b_i[m * dim + n] = base::Pack2(correction[s][m][n]);
            for (; a + 1 < end && active_incidence[a + 1].other < n_real; a += 2)
            {
              const unsigned int k0 = active_incidence[a].k(), k1 = active_incidence[a + 1].k();
              const auto         flux = fluid_pair_flux<second_order, dim>(
                pack_fluid_pair_of(q_s, {k0, k1}), fluid_options);
              for (unsigned int lane = 0; lane < 2; ++lane)
                {
                  PairFlux &out = pair_flux[lane == 0 ? k0 : k1];
                  for (unsigned int c = 0; c < dim; ++c)
                    out.force[c] = base::lane(flux.force[c], lane);
                  out.power          = base::lane(flux.power, lane);
                  out.density_rate_i = base::lane(flux.density_rate_i, lane);
                  out.density_rate_j = base::lane(flux.density_rate_j, lane);
                }
            }
          }
        for (; a < end; ++a)
          {
            const unsigned int k = active_incidence[a].k();
            if (active_incidence[a].other >= n_real)
              {
                flux_of(k);
                continue;
              }
            const auto flux = fluid_pair_flux<second_order, dim>(pack_fluid_pair(0.0, {k, k}), fluid_options);
            PairFlux & out  = pair_flux[k];
            for (unsigned int c = 0; c < dim; ++c)
              out.force[c] = flux.force[c];
            out.power          = flux.power;
            out.density_rate_i = flux.density_rate_i;
            out.density_rate_j = flux.density_rate_j;
          }
      }, 256);
  }

  template <int dim>
  void RiemannHydro<dim>::gather_rates(const ParticleData<dim> &particles, Rates<dim> &rates) const
  {
    const unsigned int n_real = physical_end; // owned and halo
    const bool         own_stress = interface && interface->own_stress;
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
        for (unsigned int a = incidence_start[s]; a < incidence_start[s] + n_active[s]; ++a)
          {
            const unsigned int k = active_incidence[a].k(), other = active_incidence[a].other;
            const PairFlux &   pf     = pair_flux[k];
            const bool         i_side = active_incidence[a].i_side();
            if (i_side)
              {
                force += pf.force;
                work += pf.power;
                density_rate += pf.density_rate_i;
              }
            else
              {
                force -= pf.force;
                work -= pf.power;
                density_rate += pf.density_rate_j;
              }
            // An interface particle with its own stress: not its pairs with ghosts (see
            // compute_gradients(); their fluxes are zero).
            if (!any_strength || !real || (s >= interface_begin && other >= n_real && other < interface_begin))
              continue;
            const Vector<dim> &e = geometry[k].e;
            const double       g = geometry[k].g;
            const double       w = i_side ? 2.0 * node[other].vol * g : -2.0 * node[other].vol * g;
            l += w * outer_product(pair_velocity[k] - node[s].v, e);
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
    // the axis images' likewise. On MPI every rank takes the images of its own particles.
    // Exact sums, so that the impulses do not depend on the numbering or the ranks.
    const auto &                images = ghosts.images();
    std::vector<base::ExactSum> total(2 * dim); // wall, axis
    for (unsigned int k = 0; k < images.size(); ++k)
      if (images[k].source < owned_end)
        for (unsigned int d = 0; d < dim; ++d)
          total[(images[k].axis_only ? dim : 0) + d] += -rates.force[n_real + k][d];
    if (distribution)
      distribution->sum(total);
    for (unsigned int d = 0; d < dim; ++d)
      {
        rates.wall_force[d] = total[d].value();
        rates.axis_force[d] = total[dim + d].value();
      }
  }

  template <int dim>
  void RiemannHydro<dim>::gather_interface_rates()
  {
    // On every rank the whole layer sits after the images; its pairs with this rank's halo
    // are its owner's, and every rank sees the pairs of two interface particles: counted here
    // are the pairs with owned particles and, on the first rank, those of two interface
    // particles. Exact sums, added over the ranks digit by digit.
    const unsigned int n_interface = interface->size();
    const bool         own_stress  = interface->own_stress;
    const bool         gradient    = own_stress && any_strength;
    const bool         first       = !distribution || distribution->this_rank() == 0;
    // force (dim), power, [continuity rate, [L (dim x dim), M (dim x dim)]], pair count
    const unsigned int width = dim + 1 + (own_stress ? 1 : 0) + (gradient ? 2 * dim * dim : 0) + 1;
    std::vector<base::ExactSum> sums(std::size_t(n_interface) * width);
    base::parallel_for(n_interface, [&](const unsigned int k) {
        const unsigned int s   = interface_begin + k;
        base::ExactSum *   out = &sums[std::size_t(k) * width];
        for (unsigned int a = incidence_start[s]; a < incidence_start[s] + n_active[s]; ++a)
          {
            const unsigned int p = active_incidence[a].k(), other = active_incidence[a].other;
            const bool         with_interface = other >= interface_begin;
            if (!(other < owned_end || (own_stress && first && with_interface)))
              continue; // halo (its owner counts it), images (no force), the layer elsewhere
            const PairFlux &pf     = pair_flux[p];
            const bool      i_side = active_incidence[a].i_side();
            const double    sign   = i_side ? 1.0 : -1.0;
            for (unsigned int d = 0; d < dim; ++d)
              out[d] += sign * pf.force[d];
            out[dim] += sign * pf.power;
            if (!with_interface)
              out[width - 1] += 1.0;
            if (!own_stress)
              continue;
            out[dim + 1] += i_side ? pf.density_rate_i : pf.density_rate_j;
            if (!gradient)
              continue;
            // As gather_rates() and compute_gradients() sum them for a real particle.
            const Vector<dim> &e = geometry[p].e;
            const double       g = geometry[p].g;
            const double       w = sign * 2.0 * node[other].vol * g;
            const Matrix<dim>  l = w * outer_product(pair_velocity[p] - node[s].v, e);
            const Matrix<dim>  m = node[other].vol * (outer_product(e, e) * (geometry[p].d * g));
            for (unsigned int r = 0; r < dim; ++r)
              for (unsigned int c = 0; c < dim; ++c)
                {
                  out[dim + 2 + r * dim + c] += l[r][c];
                  out[dim + 2 + dim * dim + r * dim + c] += m[r][c];
                }
          }
      }, 64);
    if (distribution)
      distribution->sum(sums);

    interface->force.assign(n_interface, Vector<dim>());
    interface->work.assign(n_interface, 0.0);
    if (own_stress)
      interface->density_rate.assign(n_interface, 0.0);
    if (gradient)
      interface->velocity_gradient.assign(n_interface, Matrix<dim>());
    else
      interface->velocity_gradient.clear();
    double n_pairs = 0.0;
    for (unsigned int k = 0; k < n_interface; ++k)
      {
        const base::ExactSum *in = &sums[std::size_t(k) * width];
        for (unsigned int d = 0; d < dim; ++d)
          interface->force[k][d] = in[d].value();
        interface->work[k] = in[dim].value();
        n_pairs += in[width - 1].value();
        if (!own_stress)
          continue;
        interface->density_rate[k] = in[dim + 1].value();
        if (!gradient)
          continue;
        Matrix<dim> l, m, inverse;
        for (unsigned int r = 0; r < dim; ++r)
          for (unsigned int c = 0; c < dim; ++c)
            {
              l[r][c] = in[dim + 2 + r * dim + c].value();
              m[r][c] = in[dim + 2 + dim * dim + r * dim + c].value();
            }
        // The kernel correction L M^-1, as a real particle's.
        interface->velocity_gradient[k] = invert_moment(m, inverse) ? Matrix<dim>(l * inverse) : l;
      }
    interface->n_pairs = static_cast<std::size_t>(n_pairs);
  }

  template <int dim>
  TimeStep RiemannHydro<dim>::stable_time_step(const ParticleData<dim> &particles,
                                               const Rates<dim> &       rates) const
  {
    // The smallest of each limit and the particle that sets it, the one of smallest id
    // among equals (the same particle for any number of threads or ranks, any numbering).
    struct Limits
    {
      double       dt_cfl = std::numeric_limits<double>::max(), dt_rho = dt_cfl;
      unsigned int i_cfl = 0, i_rho = 0;
    };
    const auto &id = particles.id;
    auto better = [&](const double dt, const unsigned int i, const double best, const unsigned int i_best) {
      return dt < best || (dt == best && id[i] < id[i_best]);
    };
    const Limits limits = base::blocked_reduce(
      particles.n_real, 4096, Limits(),
      [&](const std::size_t begin, const std::size_t end, Limits &l) {
        for (unsigned int i = begin; i < end; ++i)
          {
            const double signal = particles.sound_speed[i] + particles.velocity[i].norm();
            const double dt = parameters.cfl * particles.smoothing_length[i] / std::max(signal, 1e-300);
            if (better(dt, i, l.dt_cfl, l.i_cfl))
              {
                l.dt_cfl = dt;
                l.i_cfl  = i;
              }
            const double rate = std::abs(rates.density_rate[i]) / particles.density[i];
            if (rate > 0.0 && better(parameters.density_change / rate, i, l.dt_rho, l.i_rho))
              {
                l.dt_rho = parameters.density_change / rate;
                l.i_rho  = i;
              }
          }
      },
      [&](Limits &total, const Limits &l) {
        if (better(l.dt_cfl, l.i_cfl, total.dt_cfl, total.i_cfl))
          {
            total.dt_cfl = l.dt_cfl;
            total.i_cfl  = l.i_cfl;
          }
        if (better(l.dt_rho, l.i_rho, total.dt_rho, total.i_rho))
          {
            total.dt_rho = l.dt_rho;
            total.i_rho  = l.i_rho;
          }
      });
    double       dt_cfl = limits.dt_cfl, dt_rho = limits.dt_rho;
    const bool   have   = particles.n_real > 0;
    if (distribution)
      {
        dt_cfl = distribution->min(dt_cfl);
        dt_rho = distribution->min(dt_rho);
      }
    const bool         cfl = dt_cfl <= dt_rho;
    const unsigned int i   = cfl ? limits.i_cfl : limits.i_rho;
    const double       dt  = cfl ? dt_cfl : dt_rho;
    std::ostringstream reason;
    if (have)
      reason << (cfl ? "CFL (c + |v|)" : "density change") << " at particle " << particles.id[i]
             << " x = (" << particles.position[i] << ")";
    if (!distribution)
      return {dt, reason.str()};
    // The rank whose particle of smallest id sets the step tells why.
    const bool   mine   = have && (cfl ? limits.dt_cfl : limits.dt_rho) == dt;
    const double id_min = distribution->min(mine ? double(particles.id[i]) : std::numeric_limits<double>::max());
    return {dt, distribution->first(reason.str(), mine && double(particles.id[i]) == id_min)};
  }

  template class RiemannHydro<1>;
  template class RiemannHydro<2>;
  template class RiemannHydro<3>;
} // namespace sphfem::sph
