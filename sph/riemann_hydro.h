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
 * Second order: p and U^R are reconstructed from each particle to the contact point with the
 * particle's (kernel-corrected) gradients, limited against the pair difference (minmod or van
 * Leer); the continuity and energy equations keep the particle velocities, only (U*, p*) see the
 * reconstruction.
 */
#include <materials/eos.h>
#include <sph/boundaries.h>
#include <sph/neighbour_search.h>
#include <sph/particles.h>

#include <string>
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
  };

  /// A proposed time step and the reason that set it (for the log).
  struct TimeStep
  {
    double      dt;
    std::string reason;
  };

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

    /// h_i = eta (m_i / rho_i)^(1/dim) for the real particles.
    void update_smoothing_lengths(ParticleData<dim> &particles) const;

    /// Pressure and sound speed of the real particles from their EOS; for a material with
    /// strength the sound speed is the longitudinal c_L = sqrt(c_B^2 + 4 G / (3 rho)), which
    /// sets the acoustic impedance and the time step.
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

    std::size_t n_pairs() const
    {
      return pairs.size();
    }
    const SchemeParameters &get_parameters() const
    {
      return parameters;
    }

  private:
    void compute_gradients(const ParticleData<dim> &particles);
    template <bool second_order>
    void compute_forces(const ParticleData<dim> &particles, Rates<dim> &rates) const;

    SchemeParameters                        parameters;
    std::vector<materials::EquationOfState> materials;
    std::vector<materials::ShockLaw>         shock_laws; ///< per material
    std::vector<materials::StrengthModel>    strength;   ///< per material
    bool                                    any_strength = false;
    Domain<dim>                             domain;
    Periodicity<dim>                        periodicity;
    WallGhosts<dim>                         ghosts;
    CellList<dim>                           cells;
    std::vector<Pair>                       pairs;
    /// Per pair: unit vector e, distance d, g = -dW/dr(d, h_ij), computed once per evaluation.
    struct PairGeometry
    {
      Vector<dim> e;
      double      d;
      double      g;
    };
    std::vector<PairGeometry> geometry;
    std::vector<Vector<dim>>                grad_p;
    std::vector<Matrix<dim>>                grad_v; ///< grad_v[a][b] = d v_a / d x_b
    std::vector<Matrix<dim>>                moment; ///< kernel-gradient correction matrix
  };
} // namespace sphfem::sph
