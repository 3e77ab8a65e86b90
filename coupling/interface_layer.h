#pragma once
/**
 * @file coupling/interface_layer.h
 * The adapter between the SPH zone and the finite-element far field (DESIGN.md §7), called by
 * the hybrid's main loop between the two solvers; neither solver knows about the other.
 *
 * The interface particles sit at fixed reference points X_p of the FE region next to the SPH
 * zone (the SPH lattice continued into the mesh, a layer at least one kernel support thick).
 * Each carries no mass; its state is the FE solution at X_p:
 *
 *   x_p = X_p + sum_a N_a(X_p) u_a,            v_p = sum_a N_a(X_p) v_a (predicted to t_{n+1}),
 *   eps_p = sum_a sym(u_a (x) grad N_a(X_p)),  sigma_p = C eps_p,  rho_p = rho_0 / (1 + tr eps_p),
 *   p_p = -tr sigma_p / 3,  S_p = sigma_p + p_p I,  c_p = sqrt((lambda + 2 G) / rho_p),
 *
 * and the SPH force f_p of its pairs with real particles goes back to the nodes with shape
 * functions at its force point P_p, F_a = sum_p N_a(P_p) f_p. With the partition of unity
 * sum_a N_a = 1 the nodes receive exactly the opposite of what the real particles got: momentum
 * is conserved to round-off. The SPH package takes the pairs' contact power at the velocity
 * v(P_p) gathered with the same N_a(P_p) (`work_velocity`), so the power the FE receives,
 * sum_a F_a . v_a = sum_p f_p . v(P_p), is exactly what the SPH side gives up: the coupling does
 * no work of its own (the real particle keeps the pair's whole dissipation). `interface_energy`
 * checks that balance (round-off).
 *
 * Where the force goes back (`Hybrid/Force return`):
 *  - face (default): P_p is the projection of X_p on the FE region's face, the elements keep
 *    their full stiffness. The pairs then carry stress only across the face, as SPH pairs do
 *    across any plane, and the coupling is second order: a smooth pulse in steel reflects
 *    0.9 % (29 particles per pulse width) and 0.7 % (58).
 *  - layer: P_p = X_p, the transpose of the gather itself, which makes the next point necessary.
 *
 * The overlap. A pair of a real particle and an interface particle at depth d inside the FE
 * region carries stress across every plane between them, also across the FE's own planes at
 * depths < d, where the elements carry the stress as well. Left alone, this counts the stress
 * of the layer twice: in a uniform state the FE next to the zone unloads (its free face gets the
 * pair forces spread over the layer's depth), the interface particles then report a stress that
 * is too low, and a plane wave sees a soft layer (R = -0.25 measured for steel, same material on
 * both sides). The remedy is a partition of the stress flux: the elements of the layer's row k
 * (depth k..k+1 spacings) keep the stiffness fraction
 *
 *   w_k = 1 - sum_{l > k} phi_l - phi_k / 2,
 *
 * phi_l the share of the pair flux that ends on interface row l (a lattice sum of the kernel
 * derivative). Then a uniform strain is an exact equilibrium of the coupled system (the patch
 * test, tests/coupling/), and the interface particles still take the full material stress
 * from the FE strain. It stays first order: the pairs that cross a plane inside the layer have
 * their midpoints on the SPH side of it, so the layer sees the stress a fraction of h late;
 * the same pulse reflects 5.9 % (29 per width) and 2.5 % (58).
 *
 * Where the interface particles' stress comes from (`Hybrid/Interface stress`, layer only):
 *  - fe (default): the FE stress at X_p, as above. The coupling is then not energy-consistent
 *    beyond a single passing wave: the FE's stress acts on the real particles through the
 *    element's shape-function gradients (sigma_p = C eps(X_p)), the real particles' stress on
 *    the FE through the shape functions, and the stiffness of the coupled system is not
 *    symmetric. Where the two discretizations' motions drift out of phase (Riemann dissipation
 *    in the SPH, none in the FE) the interface pairs do net work every cycle. Measured on the
 *    hybrid oscillating plate (cases/oscillating_plate/hybrid.prm): the real-interface pairs do
 *    +4e-5 J over two periods against 5e-5 J of motion (the real-real pairs dissipate 1.4e-5 J),
 *    concentrated in the rows next to the plate's surfaces, and the motion grows 5 % every half
 *    period (with a thicker layer it decays 22 %, without corrected forces 65 %).
 *  - sph: each interface particle keeps a stress of its own, advanced like a real particle's
 *    (Jaumann rate of the kernel-corrected velocity gradient of its pairs; pressure rate -K div v
 *    from the continuity sum; K, G the FE material's), and the pairs of two interface particles
 *    carry force too (sph/interface_particles.h). The particles of the SPH zone and of the layer
 *    form one SPH body whose layer part moves with the FE (x_p, v_p as above), and the FE takes
 *    the forces on the layer's particles back through N_a(X_p): the transpose of the gather of
 *    a potential system, so the coupling is conservative as SPH itself is (the interface
 *    particles' internal energy, `interface_energy`, holds their elastic energy and share of
 *    the dissipation). The SPH body now ends at the layer's outer edge, where its pairs pull on
 *    the rows near the edge as on a free surface: the elements keep the fractions
 *
 *      w_k = w_{k-1} + (F_{k-1} + F_k) / (2 sum_l F_l),   w_{-1} = F_{-1} = 0,
 *
 *    F_k the lattice sum of the missing pairs' normal force on particle row k (zero where the
 *    row's support lies inside the layer): node row k then balances (patch test, tests/coupling/).
 *    Elastic only (the FE region is). The pressure rate uses the trace of the corrected velocity
 *    gradient where the material has strength (the plain continuity sum misses part of the
 *    divergence in the rows cut by the layer's edge), the continuity sum otherwise. The
 *    interface particles' kernel correction of the pair forces is the identity. Measured: the
 *    hybrid plate keeps its motion (12 rows: tip peak 97 % of the first after two periods, the
 *    SPH's own Riemann dissipation; energy error 2e-6), a plane pulse in steel reflects 0.48 %
 *    (58 per width; 'fe' with layer: -2.5 %), steel into aluminium R = -0.4626, T = 0.5265.
 */
#include <fem/point_coupling.h>
#include <sph/interface_particles.h>

#include <array>
#include <vector>

namespace sphfem::coupling
{
  class InterfaceLayer
  {
  public:
    /// One interface particle's reference point and constants.
    struct Site
    {
      dealii::Point<2> x;
      double           volume;           ///< reference volume (area in 2D plane and r-z)
      double           smoothing_length; ///< h of the SPH lattice it continues
      unsigned int     sph_material;     ///< the SPH package's index of the same material
      unsigned int     body;             ///< the scene body it belongs to
      /// Where its force goes back to the FE: x itself (the transpose of the gather), or a
      /// point on the FE region's face (see `Hybrid/Force return`).
      dealii::Point<2> force_point;
    };

    /// Where the interface particles' stress comes from (see above).
    enum class StressSource
    {
      finite_element, ///< sigma_p = C eps(X_p)
      own             ///< a stress state of their own, advanced with the SPH rates
    };

    /// Locates every site in the mesh (std::runtime_error naming a site outside it; collective
    /// on MPI, where every rank holds the whole layer). In r-z
    /// (`axisymmetric`) x[0] is the radius (the hoop strain rate of an own stress).
    InterfaceLayer(fem::PointCoupling &fem, const std::vector<Site> &sites,
                   StressSource source = StressSource::finite_element, bool axisymmetric = false);

    /// The particles the SPH package sees (hand them to sph::RiemannHydro::set_interface()).
    sph::InterfaceParticles<2> &particles()
    {
      return layer;
    }
    unsigned int size() const
    {
      return layer.size();
    }

    /// Gather: the interface particles' state from the FE solution at t_{n+1} (call after the
    /// FE step, before the SPH step). An own stress is predicted to t_{n+1} with the rates of
    /// t_n, `dt` the step (as the SPH integrator predicts a real particle's for the evaluation).
    void update(const fem::PointCoupling &fem, double dt = 0.0);

    /**
     * Scatter: the forces the last SPH evaluation left on the interface particles become the
     * FE's point forces for its next step (replacing the previous ones). `dt` is the step that
     * led to this evaluation (0 for the initial one): the interface heat (and an own stress)
     * is integrated with the trapezoidal rule, as the kick-drift-kick integrator applies the
     * rates.
     */
    void apply_forces(fem::PointCoupling &fem, double dt);

    /**
     * The stiffness fractions w_k of the FE element rows k = 0, 1, ... (by depth below the SPH
     * zone's face, in lattice spacings) for a lattice with smoothing factor eta = h / spacing;
     * rows beyond the last one returned keep their full stiffness.
     */
    static std::vector<double> stiffness_weights(double eta);
    /// The same for interface particles with their own stress, `n_rows` particle rows in the
    /// layer (see above).
    static std::vector<double> own_stress_weights(double eta, unsigned int n_rows);

    StressSource stress_source() const
    {
      return layer.own_stress ? StressSource::own : StressSource::finite_element;
    }
    /// An own stress and its rates, flat (for checkpoints; empty for the FE stress).
    std::vector<double> stress_state() const;
    void                restore_stress_state(const std::vector<double> &state);

    /// The energy booked at the interface so far (J, or J/rad in r-z): the interface
    /// particles' share of their pairs' work (elastic energy of the layer and dissipation).
    /// The running interface heat and its last rate (for checkpoints).
    std::array<double, 2> heat_state() const
    {
      return {{heat, previous_heat_rate}};
    }
    void restore_heat_state(const std::array<double, 2> &state)
    {
      heat               = state[0];
      previous_heat_rate = state[1];
    }
    double interface_energy() const
    {
      return heat;
    }
    /// Sum of the forces on the interface particles in the last evaluation.
    dealii::Tensor<1, 2> total_force() const;
    /// The largest |x_p - X_p| over the layer (how far the FE region has moved).
    double max_displacement() const;

  private:
    /// The rates of an own stress from the last evaluation's velocity gradients and
    /// continuity rates, at the stress the evaluation saw.
    void own_stress_rates(const fem::PointCoupling &fem, std::vector<double> &pressure_rate,
                          std::vector<materials::Deviator> &deviator_rate) const;

    /// An own stress at t_n and its rates there.
    std::vector<double>                                       own_pressure, own_pressure_rate;
    std::vector<materials::Deviator>                          own_deviator, own_deviator_rate;
    bool                                                      axisymmetric = false;
    std::vector<Site>                                         sites;
    std::vector<fem::PointInterpolation> points, force_points;
    sph::InterfaceParticles<2>                                layer;
    double                                                    heat = 0.0, previous_heat_rate = 0.0;
  };
} // namespace sphfem::coupling
