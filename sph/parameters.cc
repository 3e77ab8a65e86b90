#include <base/patterns.h>
#include <scene/bodies.h>
#include <sph/parameters.h>

#include <deal.II/base/mpi.h>

#include <sstream>

namespace sphfem::sph
{
  using namespace base::patterns;

  void SchemeEntries::declare(base::ParameterRegistry &r)
  {
    r.add("Reconstruction", reconstruction,
          "first-order: particle values meet at the contact; second-order: p and U are "
          "reconstructed linearly to the contact point with a limiter.",
          Selection("first-order|second-order"));
    r.add("Limiter", limiter, "Slope limiter of the second-order reconstruction.",
          Selection("minmod|van-leer"));
    r.add("Dissipation", dissipation,
          "full: the Riemann solution's dissipation; low: the low-dissipation limiter of Zhang, "
          "Hu & Adams (2017), dissipation only in compression.",
          Selection("full|low"));
    r.add("Impedance", impedance,
          "acoustic: Z = rho c; shock: Z = rho W(du) from each EOS's shock speed (two-shock "
          "approximation).",
          Selection("acoustic|shock"));
    r.add("Shock impedance passes", shock_passes,
          "Fixed-point passes of the shock impedance (-), >= 1.", Integer(1, 20));
    r.add("Shock switch", shock_switch,
          "Pairs approaching faster than this many sound speeds use first order (-), >= 0; "
          "0 switches it off.",
          non_negative);
    r.add("Smoothing factor", smoothing_factor,
          "eta in h = eta (m/rho)^(1/dim) (-), > 0. 1.2 gives about 20 neighbours in 2D.",
          any_double);
    r.add("CFL number", cfl, "C in dt = C min h / (c + |v|) (-), in (0, 1].", any_double);
    r.add("Density change", density_change,
          "Largest relative density change allowed in one step (-), in (0, 0.5].", any_double);
    r.add("Artificial stress", artificial_stress,
          "Tensile-instability remedy (Monaghan 2000): eps of the artificial pressure "
          "(R_i + R_j) f^n added to the contact pressure, R = eps max(sigma_1, 0) (-), >= 0; "
          "0 switches it off, 0.3 is the usual value.",
          non_negative);
    r.add("Artificial stress exponent", artificial_stress_exponent,
          "n of the artificial stress, f = W(d, h) / W(h / eta, h) (-), > 0.", non_negative);
    r.add("Corrected forces", corrected_forces,
          "Second order, solids: the pair forces with the kernel correction (the pair stress on "
          "(B_i + B_j) e / 2, B = M^-1 the inverse kernel moment), so the particles next to a "
          "free surface transmit their full stress: a plate of 8 rows bends 5 % too softly "
          "without it, an axial wave runs 5 % slow (cases/oscillating_plate/sph.prm). Momentum "
          "stays conserved pair by pair; default false (the published cases were run without).",
          Bool());
    r.add("Corrected continuity", corrected_continuity,
          "Second order: the continuity equation with the kernel correction (drho/dt = -rho "
          "tr(L B), B = M^-1 the inverse kernel moment, the identity where M is ill-conditioned), "
          "exact for a linear velocity field. Without it the volume change is off by the "
          "kernel's lattice moment (-1.2 % in 1D at a smoothing factor 1.5), an error that does "
          "not shrink with the spacing (cases/sod/sod_1d.prm). Mass, momentum and energy stay "
          "conserved as without; default false.",
          Bool());
    r.add("Neighbour skin", neighbour_skin,
          "The Verlet list's skin in units of the largest smoothing length (-), >= 0: a "
          "neighbour search finds the pairs closer than 2 h_ij + skin, and its list serves the "
          "evaluations until a pair could have come into the kernel support from beyond it "
          "(twice the largest displacement plus twice the largest growth of h reach the skin). "
          "The results do not depend on it beyond round-off; 0: a search every evaluation.",
          non_negative);
    r.add("Rebalance threshold", rebalance_threshold,
          "On MPI (mpirun -np N): the particles are partitioned again (recursive coordinate "
          "bisection by count) when the largest rank holds more than (1 + this) times the mean "
          "number of particles, checked every 25 steps (-), >= 0. The results do not depend on "
          "the partition; default 0.1.",
          non_negative);
  }

  sph::SchemeParameters SchemeEntries::to_scheme() const
  {
    sph::SchemeParameters s;
    s.reconstruction   = reconstruction == "first-order" ? sph::Reconstruction::first_order :
                                                           sph::Reconstruction::second_order;
    s.limiter          = limiter == "minmod" ? sph::Limiter::minmod : sph::Limiter::van_leer;
    s.dissipation      = dissipation == "low" ? sph::Dissipation::low : sph::Dissipation::full;
    s.impedance        = impedance == "shock" ? sph::Impedance::shock : sph::Impedance::acoustic;
    s.shock_passes     = shock_passes;
    s.shock_switch     = shock_switch;
    s.smoothing_factor = smoothing_factor;
    s.cfl              = cfl;
    s.density_change   = density_change;
    s.artificial_stress          = artificial_stress;
    s.artificial_stress_exponent = artificial_stress_exponent;
    s.corrected_forces           = corrected_forces;
    s.corrected_continuity       = corrected_continuity;
    s.neighbour_skin             = neighbour_skin;
    return s;
  }

  std::string SchemeEntries::describe() const
  {
    std::string d = reconstruction;
    if (reconstruction == "second-order")
      d += "/" + limiter;
    d += "/" + dissipation + "-dissipation/" + impedance + "-impedance";
    if (artificial_stress > 0.0)
      d += "/artificial-stress";
    if (corrected_forces)
      d += "/corrected-forces";
    if (corrected_continuity)
      d += "/corrected-continuity";
    return d;
  }

  void Parameters::declare(base::ParameterRegistry &r, const scene::Scene &scene)
  {
    r.enter_subsection("SPH");
    scheme.declare(r);
    r.leave_subsection();
    position_noise.assign(scene.bodies.size(), 0.0);
  }

  void Parameters::declare_body(base::ParameterRegistry &r, const unsigned int body)
  {
    r.add("Position noise", position_noise[body],
          "SPH: each particle is moved off its lattice node by a uniform random amount of up to "
          "this fraction of the spacing in every direction (-), in [0, 0.25) (a fixed seed: the "
          "same scene gives the same particles). 0: the perfect lattice.",
          non_negative);
  }

  void check_one_rank(const scene::Scene &scene, const base::SceneFile &file)
  {
    if (!dealii::Utilities::MPI::job_supports_mpi())
      return;
    const unsigned int n_ranks = dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD);
    if (n_ranks == 1)
      return;
    if (scene.mode == "sph" || scene.mode == "hybrid")
      {
        // Every rank needs particles (the partition is checked again on the particles; the
        // hybrid's in its SPH zone).
        double n_points = 0;
        for (unsigned int b = 0; b < scene.bodies.size(); ++b)
          n_points += scene::lattice_box_points(scene, b);
        if (n_points < n_ranks)
          file.fail("Mode", "Mode = " + scene.mode + " on " + std::to_string(n_ranks) +
                              " MPI ranks: the scene has at most " +
                              std::to_string(static_cast<long>(n_points)) +
                              " particles, and every rank needs some: use fewer ranks");
        return;
      }
    file.fail("Mode", "Mode = " + scene.mode + " runs on one MPI rank (its particles are not "
                      "distributed yet), not on " + std::to_string(n_ranks) +
                      ": run it without mpirun (threads: --threads N)");
  }

  void Parameters::check_settings(const scene::Scene &scene, const base::SceneFile &file) const
  {
    if (scene.mode == "fem")
      return;
    check_one_rank(scene, file);
    const auto &domain = scene.domain;
    if (scene.axisymmetric() && scene.dimension == 2)
      {
        if (domain.lower_boundary[0] != "axis")
          file.fail("Domain/Lower boundary", "axisymmetric SPH needs 'axis' on the lower x face");
        if (domain.lower_corner[0] != 0.0)
          file.fail("Domain/Lower corner", "the axis of axisymmetric SPH is at x = 0");
      }
    for (unsigned int k = 0; k < scene.dimension; ++k)
      if ((domain.lower_boundary[k] == "axis" && (k != 0 || !scene.axisymmetric())) ||
          domain.upper_boundary[k] == "axis")
        file.fail("Domain/Lower boundary",
                  "'axis' is the lower x face of an axisymmetric scene only");
    file.require_positive("SPH/Smoothing factor", scheme.smoothing_factor);
    if (scheme.smoothing_factor > 4.0)
      file.fail("SPH/Smoothing factor", "must be <= 4 (h = factor x spacing; 1 to 2 is usual; got " +
                                          std::to_string(scheme.smoothing_factor) + ")");
    file.require_positive("SPH/CFL number", scheme.cfl);
    if (scheme.cfl > 1.0)
      file.fail("SPH/CFL number", "must be <= 1 (got " + std::to_string(scheme.cfl) + ")");
    file.require_positive("SPH/Density change", scheme.density_change);
    if (scheme.density_change > 0.5)
      file.fail("SPH/Density change", "must be <= 0.5");
    if (scheme.corrected_forces && scheme.reconstruction != "second-order")
      file.fail("SPH/Corrected forces", "needs 'Reconstruction = second-order'");
    if (scheme.corrected_continuity && scheme.reconstruction != "second-order")
      file.fail("SPH/Corrected continuity", "needs 'Reconstruction = second-order'");
  }

  void Parameters::check_bodies(const scene::Scene &scene, const base::SceneFile &file) const
  {
    if (scene.mode == "fem")
      return;
    for (unsigned int k = 0; k < scene.bodies.size(); ++k)
      {
        const auto &b = scene.bodies[k];
        const auto &m = scene.material_of(b);
        if (position_noise[k] >= 0.25)
          file.fail(b.path("Position noise"),
                    "must be below 0.25 (got " + std::to_string(position_noise[k]) + ")");
        if (position_noise[k] != 0.0 && scene.mode == "hybrid")
          file.fail(b.path("Position noise"), "the hybrid's particles sit on the lattice of its FE "
                                              "nodes (the interface layer): no noise");
        if (!(position_noise[k] >= 0.0))
          file.fail(b.path("Position noise"),
                    "must be >= 0 (got " + std::to_string(position_noise[k]) + ")");
        if (!b.velocity_function.empty() && scene.dimension != 2)
          file.fail(b.path("Velocity function"), "is 2D (expressions of x and y); in " +
                                                   std::to_string(scene.dimension) +
                                                   "D give the constant 'Velocity'");
        if (m.equation_of_state == "ideal-gas" && !(b.pressure > 0.0))
          file.fail(b.path("Pressure"), "an ideal gas needs a pressure > 0");
        if (b.shape == "mesh")
          file.fail(b.path("Shape"), "mesh bodies are for Mode = fem (SPH fills box or ball)");
        for (unsigned int d = 0; d < scene.dimension; ++d)
          if (scene.domain.lower_boundary[d] == "periodic")
            {
              // The neighbour search needs a period of at least two kernel supports (2 h each).
              const double period  = scene.domain.upper_corner[d] - scene.domain.lower_corner[d];
              const double support = 2.0 * scheme.smoothing_factor * b.spacing;
              if (period < 2.0 * support)
                file.fail("Domain/Upper corner",
                          "the periodic length " + std::to_string(period) + " m of direction " +
                            std::to_string(d) + " is shorter than two kernel supports of body '" +
                            b.name + "' (4 x Smoothing factor x Spacing = " +
                            std::to_string(2.0 * support) + " m)");
            }
        // Mode = hybrid: coupling/ checks the points of its SPH zone.
        if (scene.mode == "sph")
          check_inside_domain(scene, file, k, scene::fill_body(scene, k));
      }
  }

  void check_inside_domain(const scene::Scene &scene, const base::SceneFile &file,
                           const unsigned int body, const std::vector<scene::Point3> &points)
  {
    const auto &domain = scene.domain;
    // Free faces too: the guard takes a particle for escaped by the domain's extent, and the
    // neighbour search's cells cover the domain.
    for (const auto &x : points)
      for (unsigned int k = 0; k < scene.dimension; ++k)
        if (x[k] < domain.lower_corner[k] || x[k] > domain.upper_corner[k])
          {
            std::ostringstream where;
            where << "the body does not fit inside the domain (a particle at " << x[k]
                  << " m in direction " << k << ", the domain spans " << domain.lower_corner[k]
                  << " to " << domain.upper_corner[k] << " m)";
            const auto &b = scene.bodies[body];
            file.fail(b.path(b.shape == "ball" ? "Center" :
                             x[k] < domain.lower_corner[k] ? "Lower corner" : "Upper corner"),
                      where.str());
          }
  }
} // namespace sphfem::sph
