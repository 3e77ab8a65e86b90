#pragma once
/**
 * @file analytic/riemann_exact.h
 * Exact solution of the Riemann problem of gas dynamics for an ideal gas (Toro, "Riemann Solvers
 * and Numerical Methods for Fluid Dynamics", ch. 4): the star pressure from Newton iteration on the
 * pressure function, then the self-similar solution sampled at x/t. Used as the reference of the
 * shock-tube verification cases.
 */
#include <stdexcept>

namespace sphfem::analytic
{
  struct GasState
  {
    double density;
    double velocity;
    double pressure;
  };

  class ExactRiemannSolver
  {
  public:
    /// Left and right states, ratio of specific heats, position x0 of the initial discontinuity.
    ExactRiemannSolver(const GasState &left, const GasState &right, double gamma, double x0 = 0.0);

    double star_pressure() const { return p_star; }
    double star_velocity() const { return u_star; }
    double star_density_left() const { return rho_star_left; }
    double star_density_right() const { return rho_star_right; }

    /// Position at time t of the contact, of the right and left waves' fronts (shock or head of
    /// rarefaction) and of the rarefaction tails (equal to the front for a shock).
    double contact_position(double t) const { return x0 + u_star * t; }
    double right_wave_position(double t) const;
    double left_wave_position(double t) const;
    double left_wave_tail_position(double t) const;
    double right_wave_tail_position(double t) const;
    bool   left_is_shock() const { return p_star > left.pressure; }
    bool   right_is_shock() const { return p_star > right.pressure; }

    /// The state at (x, t), t > 0.
    GasState sample(double x, double t) const;

  private:
    double pressure_function(double p, const GasState &s, double c, double &derivative) const;

    GasState left, right;
    double   gamma, x0;
    double   c_left, c_right;
    double   p_star, u_star, rho_star_left, rho_star_right;
  };
} // namespace sphfem::analytic
