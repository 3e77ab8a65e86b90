#pragma once
/**
 * @file sph/riemann_hydro.h
 * Riemann-SPH hydrodynamics (Parshikov & Medin 2002; DESIGN.md §3) as a physics package: given the
 * particle state it computes the rates, and it proposes a stable time step with its reason.
 *
 * For each pair (i, j), e = (r_j - r_i)/|r_j - r_i|, g = -dW/dr(|r_ij|, h_ij) >= 0, the contact
 * solution (U*, p*) of sph/riemann_contact.h replaces the pair averages of velocity and pressure:
 *
 *   drho_i/dt = 2 sum_j m_j (rho_i/rho_j) (U_i - U*) g,
 *   m_i dv_i/dt = sum_j F_ij e,   F_ij = -2 m_i m_j p* g / (rho_i rho_j),
 *   m_i de_i/dt = -(v_i . F_i - Q_i),   F_i = sum_j F_ij e,   Q_i = sum_j F_ij U*_ij.
 *
 * F_ij is symmetric and e antisymmetric, so momentum is conserved pair by pair; U* is
 * antisymmetric, so sum_i Q_i = 0 and the work done on the kinetic energy is exactly returned to
 * the internal energy. The integrator uses F_i and Q_i with its own time-centred velocity, which
 * makes the discrete total energy conserved to round-off (a "compatible" energy update).
 *
 * Second order: p, U^R and (solids) the deviator's components are reconstructed from each
 * particle to the contact point with the particle's (kernel-corrected) gradients, limited against the pair difference (minmod or van
 * Leer); the continuity and energy equations keep the particle velocities, only (U*, p*) see the
 * reconstruction.
 *
 * Solids (DESIGN.md §3). The stress is sigma = -p I + S. The normal stress e.S.e - p meets the
 * longitudinal impedance rho c_L in the normal Riemann problem; the tangential traction
 * tau = S e - (e.S.e) e and the tangential velocity w = v - (v.e) e meet the shear impedance
 * Z_s = rho c_s = sqrt(rho G) in the tangential one:
 *
 *   w*   = (Z_si w_i + Z_sj w_j + tau_j - tau_i) / (Z_si + Z_sj),
 *   tau* = (Z_sj tau_i + Z_si tau_j + Z_si Z_sj (w_j - w_i)) / (Z_si + Z_sj).
 *
 * The pair force is f_ij = 2 V_i V_j g t*, t* = -p* e + tau* the contact traction, the work term
 * Q_i = sum_j f_ij . v*, v* = U* e + w*, and the velocity gradient for the Jaumann rate is
 * L_i = 2 sum_j V_j g (v* - v_i) (x) e (its trace is the continuity equation's divergence). A pair
 * of different bodies, or with a failed particle, carries no tension and no shear (the bodies may
 * separate and slide; they cannot interpenetrate, since compression is carried).
 *
 * Axisymmetric (r-z) geometry, x = r, y = z (DESIGN.md §5). A particle's mass is per radian,
 * m = rho r A with A its area in the r-z plane; V_i = A_i = m_i / (rho_i max(r_i, h_i/4)). The
 * momentum equation per radian is m dv/dt = div_rz(r sigma) - A sigma_thth e_r: the pair forces
 * take the contact radius r* = (r_i + r_j)/2 as a factor, and a hoop force A_i (p_i - S_thth,i)
 * acts along r. Continuity gains -rho v_r / max(r, h/4), the Jaumann rate the hoop strain rate
 * d_thth = v_r / max(r, h/4). Mirror images across the axis extend the fields with their
 * symmetry (v_r, S_rz odd; r sigma_rr odd through the signed r*), which makes the sums near the
 * axis as accurate as inside. z-momentum is conserved except for the (small) flux the axis
 * images carry, which the rates report as `axis_force`.
 *
 * Order. Every particle of an evaluation has a key: a real particle (owned, or on MPI a halo
 * copy of another rank's) its id, a wall image (1, its source's id, its walls), an interface
 * particle (2, its index). Every pair is oriented key_i < key_j and every particle sums its
 * pairs in the order of the other particles' keys, so the rates are the same bits however the
 * particles are numbered (renumbered for locality, read from a checkpoint, distributed over
 * ranks: sph/distribution.h) and on any number of threads.
 *
 * Tensile instability remedy (Monaghan 2000; Gray, Monaghan & Swift 2001), off by default: an
 * artificial pressure (R_i + R_j) (W(d, h)/W(h/eta, h))^n is added to p*, R_i = eps max(sigma_1, 0)
 * with sigma_1 the largest principal stress, so that particles under tension repel at short
 * range instead of clumping.
 */
#include <base/time_step.h>
#include <materials/eos.h>
#include <sph/boundaries.h>
#include <sph/distribution.h>
#include <sph/interface_particles.h>
#include <sph/neighbour_search.h>
#include <sph/particles.h>
#include <sph/riemann_contact.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace sphfem::sph
{
  enum class Reconstruction
  {
    first_order,
    second_order
  };
  enum class Limiter
  {
    minmod,
    van_leer
  };
  enum class Dissipation
  {
    full, ///< the Riemann solution's own dissipation
    low   ///< Zhang, Hu & Adams (2017) low-dissipation limiter
  };
  enum class Impedance
  {
    acoustic, ///< Z = rho c
    shock     ///< Z = rho W(du), two-shock approximation
  };

  struct SchemeParameters
  {
    Reconstruction reconstruction   = Reconstruction::second_order;
    Limiter        limiter          = Limiter::van_leer;
    Dissipation    dissipation      = Dissipation::full;
    Impedance      impedance        = Impedance::acoustic;
    unsigned int   shock_passes     = 3;
    double         shock_switch     = 0.0; ///< pairs with (U_i - U_j)/c > this go first order; 0: off
    double         smoothing_factor = 1.2; ///< eta in h = eta (m/rho)^(1/dim)
    double         cfl              = 0.3;
    double         density_change   = 0.05; ///< largest |drho/rho| allowed in one step
    bool           axisymmetric     = false; ///< 2D r-z (x = r) instead of plane strain
    double         artificial_stress = 0.0;  ///< eps of the tensile-instability remedy; 0: off
    double         artificial_stress_exponent = 4.0; ///< n
    /// Pair forces with the kernel correction (second order only; see compute_pair_fluxes()).
    bool corrected_forces = false;
    /// The continuity equation with the kernel correction (second order only; see gather_rates()).
    bool corrected_continuity = false;
    /// The Verlet list's skin, in units of the largest smoothing length: the pair list of a
    /// search holds the pairs closer than 2 h_ij + skin and serves every evaluation until two
    /// particles can have come into each other's support (see compute_rates()); 0: a search
    /// every evaluation.
    double neighbour_skin = 0.3;
  };

  template <int dim>
  struct Rates
  {
    std::vector<Vector<dim>> force;        ///< F_i = m_i dv_i/dt
    std::vector<double>      work;         ///< Q_i
    std::vector<double>      density_rate; ///< drho_i/dt
    std::vector<double>      energy_rate;  ///< de_i/dt at the evaluation velocity
    Vector<dim>              wall_force;   ///< total force of the walls (ghosts) on the particles
    /// L_i = d v / d x from the contact velocities (only with strength), for the Jaumann rate.
    std::vector<Matrix<dim>> velocity_gradient;
    /// r-z: the hoop strain rate v_r / max(r, h/4) (only with strength).
    std::vector<double> hoop_strain_rate;
    /// r-z: the total force the axis images exert (its z part is the axis' momentum error).
    Vector<dim> axis_force;
  };

  using TimeStep = base::TimeStep;

  template <int dim>
  class RiemannHydro
  {
  public:
    /// `strength[m]` is material m's strength model (empty: all hydrodynamic).
    RiemannHydro(const SchemeParameters &                       parameters,
                 const std::vector<materials::EquationOfState> &materials,
                 const Domain<dim> &                            domain,
                 const std::vector<materials::StrengthModel> &  strength = {});

    /// Material m's strength model.
    const materials::StrengthModel &strength_of(const unsigned int m) const
    {
      return strength[m];
    }
    /// Whether any material has strength (then the rates carry velocity gradients).
    bool has_strength() const
    {
      return any_strength;
    }

    /**
     * Particles whose state another solver prescribes (the hybrid's interface layer; see
     * sph/interface_particles.h), or nullptr. They join every evaluation after the wall ghosts;
     * the evaluation writes the force and contact power of their pairs with real particles
     * back into `*layer`.
     */
    void set_interface(InterfaceParticles<dim> *layer)
    {
      interface = layer;
    }

    /**
     * The particles on MPI (sph/distribution.h), or nullptr (one rank). Every evaluation then
     * appends the halo (the other ranks' particles within reach, refreshed) behind the real
     * particles, and the time step, the neighbour list's decisions and h_max are global.
     */
    void set_distribution(ParticleDistribution<dim> *d)
    {
      distribution = d;
    }
    ParticleDistribution<dim> *get_distribution() const
    {
      return distribution;
    }

    /// The bond group of every body (index: body): particles of different groups touch in
    /// compression only. Default: every body its own group.
    void set_bond_groups(const std::vector<unsigned int> &groups)
    {
      bond_group = groups;
    }

    /// V_i (m_i / rho_i, or in r-z m_i / (rho_i max(r_i, h_i / 4))) and h_i = eta V_i^(1/dim)
    /// for the real particles.
    void update_smoothing_lengths(ParticleData<dim> &particles) const;

    /// Pressure and sound speed of the real particles from their EOS; for a material with
    /// strength the sound speed is the longitudinal c_L = sqrt(c_B^2 + 4 G / (3 rho)), which
    /// sets the acoustic impedance and the time step. A failed particle's pressure is >= 0.
    void update_thermodynamics(ParticleData<dim> &particles) const;

    /**
     * All rates of the real particles for the present state: smoothing lengths, EOS, wall
     * ghosts, neighbour pairs, gradients (second order), pair forces. Ghosts are removed again
     * before returning.
     */
    void compute_rates(ParticleData<dim> &particles, Rates<dim> &rates);

    /// CFL step min_i C h_i / (c_i + |v_i|) and the density-change limit, with the reason.
    TimeStep stable_time_step(const ParticleData<dim> &particles, const Rates<dim> &rates) const;

    /**
     * The real particles in the cell order of the last neighbour search: reordering the
     * particles by it keeps neighbours close in memory.
     */
    std::vector<unsigned int> cell_order(unsigned int n_real) const
    {
      std::vector<unsigned int> order;
      order.reserve(n_real);
      for (const unsigned int i : cells.sorted_order())
        if (i < n_real)
          order.push_back(i);
      return order;
    }

    /// The interacting pairs of the last evaluation (the Verlet list's candidates within the
    /// kernel support) whose first particle (in id order) is a real one of this rank: every
    /// pair once over the ranks; the pairs among wall images are not counted. None before the
    /// first evaluation (see min_pair_distance()).
    std::size_t n_pairs() const
    {
      std::size_t n = 0;
      for (std::size_t k = 0; k < std::min(pairs.size(), geometry.size()); ++k)
        n += geometry[k].g > 0.0 && pairs[k].i < owned_end;
      return n;
    }
    /// How many neighbour searches the evaluations have made (one per Verlet list).
    std::size_t n_neighbour_searches() const
    {
      return n_searches;
    }
    /// The next evaluation searches anew (after the particles were renumbered).
    void reset_neighbour_list()
    {
      list_valid = false;
    }
    /**
     * The Verlet list's state for a checkpoint: whether there is one, and the positions and
     * smoothing lengths of the real particles, then the interface particles, at its search.
     * After reading them back, restore_neighbour_list() searches again at those positions: the
     * same list, so a continued run is the uninterrupted one bit for bit.
     */
    bool &neighbour_list_exists()
    {
      return list_valid;
    }
    std::vector<Vector<dim>> &neighbour_reference_position()
    {
      return reference_position;
    }
    std::vector<double> &neighbour_reference_smoothing_length()
    {
      return reference_h;
    }
    /// Rebuilds the list from its checkpointed state for the (ghost-free) particles.
    void restore_neighbour_list(const ParticleData<dim> &particles);
    /// The smallest distance of two real particles in the last evaluation (a measure of the
    /// clumping the tensile instability causes); infinite before the first (a run continued
    /// from a checkpoint at its end time has its pair list back but no pair geometry).
    double min_pair_distance() const
    {
      double d = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < std::min(pairs.size(), geometry.size()); ++k)
        if (pairs[k].i < physical_end && pairs[k].j < physical_end &&
            std::min(pairs[k].i, pairs[k].j) < owned_end)
          d = std::min(d, geometry[k].d);
      return d;
    }
    const SchemeParameters &get_parameters() const
    {
      return parameters;
    }

  private:
    /// Whether the pair list of the last search still holds every pair within the support: no
    /// particle has moved, nor its support grown, enough to bring a pair from beyond the list's
    /// radius 2 h_ij + skin into the support (2 max |dx| + 2 max dh < skin).
    bool neighbour_list_valid(const ParticleData<dim> &particles, unsigned int n_interface) const;
    /// The skin of a list searched with the largest smoothing length h_max: the scheme's, or
    /// less where a periodic period is shorter than two interaction radii with it.
    double skin_for(double h_max) const;
    /// The particles' PairNode records (without gradients).
    void pack_nodes(const ParticleData<dim> &particles);
    void compute_gradients(const ParticleData<dim> &particles);
    /// M_i = sum_j V_j g d e (x) e, the kernel-gradient moment (the identity for exact sums).
    void compute_moments(const ParticleData<dim> &particles);
    /// M_i^-1, or (dim / tr M) I where M is near singular; false where particle i is alone.
    bool invert_moment(unsigned int i, Matrix<dim> &inverse) const;
    static bool invert_moment(const Matrix<dim> &m, Matrix<dim> &inverse);
    /// Orients every pair of a search by the particles' keys (key_i < key_j) and sorts the
    /// list by i, then makes the per-particle lists of pairs (incidence_start, incidence) for
    /// n particles, each in the order of the other particles' keys.
    void build_incidence(const ParticleData<dim> &particles);
    /// Per particle its pairs within the support (active_incidence, n_active, n_lower).
    void select_active_pairs();
    /// The contact solution of every pair: its force, power and contact velocities (with
    /// with_strength == any_strength).
    template <bool second_order, bool with_strength>
    void compute_pair_fluxes(const ParticleData<dim> &particles);
    /// Every particle's rates from its pairs' fluxes.
    void gather_rates(const ParticleData<dim> &particles, Rates<dim> &rates) const;
    /// The interface particles' force, power, and with their own stress continuity rate and
    /// kernel-corrected velocity gradient: exact sums over their pairs with the owned real
    /// particles of every rank (and, counted on the first rank, with each other), the same
    /// bits on any number of ranks; into `interface`.
    void gather_interface_rates();

    SchemeParameters                        parameters;
    std::vector<materials::EquationOfState> materials;
    std::vector<ShockSpeed<double>>         shock_speeds; ///< per material, its shock law
    bool                                    any_quadratic_shock_law = false;
    std::vector<materials::StrengthModel>    strength;   ///< per material
    bool                                    any_strength = false;
    Domain<dim>                             domain;
    Periodicity<dim>                        periodicity;
    WallGhosts<dim>                         ghosts;
    CellList<dim>                           cells;
    /// The Verlet list: the pairs of the last search (within 2 h_ij + skin), the skin it was
    /// made with, and the real and interface particles' positions and smoothing lengths then.
    std::vector<Pair>                       pairs;
    double                                  skin_length = 0.0;
    bool                                    list_valid  = false;
    unsigned int                            list_n_real = 0, list_n_interface = 0;
    std::vector<Vector<dim>>                reference_position;
    std::vector<double>                     reference_h;
    std::size_t                             n_searches = 0;
    /// Per pair: unit vector e, distance d, g = -dW/dr(d, h_ij), computed once per evaluation
    /// (g = 0 for a candidate outside the support: its contributions vanish exactly).
    struct PairGeometry
    {
      Vector<dim> e;
      double      d;
      double      g;
    };
    std::vector<PairGeometry> geometry;
    std::vector<unsigned char> pair_active; ///< per pair: g > 0 (a compact copy for the lists)
    struct Site
    {
      Vector<dim> x;
      double      h;
    };
    std::vector<Site> site; ///< per particle: position and smoothing length
    /// Per particle s: its pairs incidence[incidence_start[s] .. incidence_start[s + 1]), in
    /// the order of the other particles' keys, as the pair k, the side s takes in it and the
    /// other particle; the first n_active[s] of them, in the same order, are the pairs within
    /// the support at this evaluation, the first n_lower[s] of those the pairs in which s is
    /// the second particle (the other's key is lower).
    struct Incidence
    {
      unsigned int k_side, other; ///< the pair k, and (top bit) whether s is its i side
      unsigned int k() const
      {
        return k_side & 0x7fffffffu;
      }
      bool i_side() const
      {
        return (k_side >> 31) != 0;
      }
    };
    std::vector<unsigned int> incidence_start, cursor, n_active, n_lower;
    std::vector<std::uint64_t> key; ///< per particle of the last search (build_incidence())
    std::vector<Incidence>    incidence, active_incidence;
    /// Per pair, what the particles' sums take: the force on i (f_ij = 2 V_i V_j g t*), the
    /// contact power, and each side's term of the continuity equation.
    struct PairFlux
    {
      Vector<dim> force;
      double      power;
      double      density_rate_i, density_rate_j;
    };
    std::vector<PairFlux> pair_flux;
    /// Per particle, what the pair loop reads of it (compute_pair_fluxes()).
    struct PairNode
    {
      Vector<dim>   v;
      double        p, c, rho, vol;
      Vector<dim>   grad_p; ///< (second order) the kernel-corrected pressure gradient
      Matrix<dim>   grad_v; ///< grad_v[a][b] = d v_a / d x_b
      unsigned int  material, body;
      unsigned char failed;
    };
    std::vector<PairNode> node;
    /// Per pair (solids): the contact velocity v*.
    std::vector<Vector<dim>> pair_velocity;
    std::vector<Matrix<dim>>                moment; ///< kernel-gradient correction matrix
    /// Per particle B_i = M_i^-1 (I where it cannot be inverted), for the corrected forces.
    std::vector<Matrix<dim>> correction;
    /// Gradients of the deviator components (solids, second order): xx, yy, xy in 1D and 2D
    /// (zz is the hoop or out-of-plane part there, not reconstructed), all six in 3D.
    struct PlaneDeviatorGradient
    {
      Vector<dim> xx, yy, xy;
    };
    struct FullDeviatorGradient : PlaneDeviatorGradient
    {
      Vector<dim> zz, xz, yz;
    };
    using DeviatorGradient = std::conditional_t<dim == 3, FullDeviatorGradient, PlaneDeviatorGradient>;
    /// Per particle (solids), what the pair loops read: the deviator, its gradients, and the
    /// shear impedance Z_s = sqrt(rho G) (0 if fluid or failed).
    struct SolidNode
    {
      materials::Deviator s;
      DeviatorGradient    gs;
      double              shear_impedance;
    };
    std::vector<SolidNode> solid_node;
    std::vector<double> artificial;     ///< R_i of the tensile-instability remedy
    InterfaceParticles<dim> *interface       = nullptr;
    ParticleDistribution<dim> *distribution  = nullptr;
    /// The particles of the last evaluation: owned [0, owned_end), real (owned and halo)
    /// [0, physical_end), then the wall images, then the interface particles.
    unsigned int owned_end = 0, physical_end = 0;
    std::vector<unsigned int> bond_group;
    unsigned int             interface_begin = 0; ///< index of the first interface particle
  };
} // namespace sphfem::sph
