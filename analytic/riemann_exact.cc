#include <analytic/riemann_exact.h>

#include <algorithm>
#include <cmath>

namespace sphfem::analytic
{
  ExactRiemannSolver::ExactRiemannSolver(const GasState &left_state,
                                         const GasState &right_state,
                                         const double    gamma_,
                                         const double    x0_)
    : left(left_state)
    , right(right_state)
    , gamma(gamma_)
    , x0(x0_)
  {
    if (!(left.density > 0 && right.density > 0 && left.pressure > 0 && right.pressure > 0))
      throw std::invalid_argument("ExactRiemannSolver: densities and pressures must be positive");
    c_left  = std::sqrt(gamma * left.pressure / left.density);
    c_right = std::sqrt(gamma * right.pressure / right.density);
    const double du = right.velocity - left.velocity;
    if (2.0 / (gamma - 1.0) * (c_left + c_right) <= du)
      throw std::invalid_argument("ExactRiemannSolver: the initial states generate a vacuum");

    // Two-rarefaction guess, then Newton on f_L(p) + f_R(p) + du = 0.
    const double z = (gamma - 1.0) / (2.0 * gamma);
    double p = std::pow((c_left + c_right - 0.5 * (gamma - 1.0) * du) /
                          (c_left / std::pow(left.pressure, z) + c_right / std::pow(right.pressure, z)),
                        1.0 / z);
    p = std::max(p, 1e-14 * std::min(left.pressure, right.pressure));
    for (unsigned int it = 0; it < 100; ++it)
      {
        double       dfl, dfr;
        const double f      = pressure_function(p, left, c_left, dfl) +
                         pressure_function(p, right, c_right, dfr) + du;
        const double p_next = std::max(p - f / (dfl + dfr), 1e-3 * p);
        const double change = std::abs(p_next - p) / (0.5 * (p_next + p));
        p                   = p_next;
        if (change < 1e-15)
          break;
      }
    p_star = p;
    double       dfl, dfr;
    const double fl = pressure_function(p, left, c_left, dfl);
    const double fr = pressure_function(p, right, c_right, dfr);
    u_star          = 0.5 * (left.velocity + right.velocity) + 0.5 * (fr - fl);

    const double g = (gamma - 1.0) / (gamma + 1.0);
    auto star_density = [&](const GasState &s) {
      const double ratio = p_star / s.pressure;
      if (ratio > 1.0)
        return s.density * (ratio + g) / (g * ratio + 1.0);
      return s.density * std::pow(ratio, 1.0 / gamma);
    };
    rho_star_left  = star_density(left);
    rho_star_right = star_density(right);
  }

  double ExactRiemannSolver::pressure_function(const double    p,
                                               const GasState &s,
                                               const double    c,
                                               double &        derivative) const
  {
    if (p > s.pressure)
      {
        const double a = 2.0 / ((gamma + 1.0) * s.density);
        const double b = (gamma - 1.0) / (gamma + 1.0) * s.pressure;
        const double q = std::sqrt(a / (p + b));
        derivative     = q * (1.0 - 0.5 * (p - s.pressure) / (b + p));
        return (p - s.pressure) * q;
      }
    const double ratio = p / s.pressure;
    derivative         = std::pow(ratio, -(gamma + 1.0) / (2.0 * gamma)) / (s.density * c);
    return 2.0 * c / (gamma - 1.0) * (std::pow(ratio, (gamma - 1.0) / (2.0 * gamma)) - 1.0);
  }

  double ExactRiemannSolver::right_wave_position(const double t) const
  {
    if (right_is_shock())
      {
        const double ratio = p_star / right.pressure;
        const double speed =
          right.velocity + c_right * std::sqrt((gamma + 1.0) / (2.0 * gamma) * ratio +
                                               (gamma - 1.0) / (2.0 * gamma));
        return x0 + speed * t;
      }
    return x0 + (right.velocity + c_right) * t;
  }

  double ExactRiemannSolver::right_wave_tail_position(const double t) const
  {
    if (right_is_shock())
      return right_wave_position(t);
    const double c_star = c_right * std::pow(p_star / right.pressure, (gamma - 1.0) / (2.0 * gamma));
    return x0 + (u_star + c_star) * t;
  }

  double ExactRiemannSolver::left_wave_position(const double t) const
  {
    if (left_is_shock())
      {
        const double ratio = p_star / left.pressure;
        const double speed =
          left.velocity - c_left * std::sqrt((gamma + 1.0) / (2.0 * gamma) * ratio +
                                             (gamma - 1.0) / (2.0 * gamma));
        return x0 + speed * t;
      }
    return x0 + (left.velocity - c_left) * t;
  }

  double ExactRiemannSolver::left_wave_tail_position(const double t) const
  {
    if (left_is_shock())
      return left_wave_position(t);
    const double c_star = c_left * std::pow(p_star / left.pressure, (gamma - 1.0) / (2.0 * gamma));
    return x0 + (u_star - c_star) * t;
  }

  GasState ExactRiemannSolver::sample(const double x, const double t) const
  {
    const double xc = contact_position(t);
    if (x < xc)
      {
        if (x < left_wave_position(t))
          return left;
        if (x >= left_wave_tail_position(t))
          return {rho_star_left, u_star, p_star};
        // inside the left rarefaction fan
        const double s   = (x - x0) / t;
        const double fac = 2.0 / (gamma + 1.0) + (gamma - 1.0) / ((gamma + 1.0) * c_left) *
                                                   (left.velocity - s);
        const double rho = left.density * std::pow(fac, 2.0 / (gamma - 1.0));
        const double u = 2.0 / (gamma + 1.0) * (c_left + 0.5 * (gamma - 1.0) * left.velocity + s);
        const double p = left.pressure * std::pow(fac, 2.0 * gamma / (gamma - 1.0));
        return {rho, u, p};
      }
    if (x > right_wave_position(t))
      return right;
    if (x <= right_wave_tail_position(t))
      return {rho_star_right, u_star, p_star};
    // inside the right rarefaction fan
    const double s   = (x - x0) / t;
    const double fac = 2.0 / (gamma + 1.0) - (gamma - 1.0) / ((gamma + 1.0) * c_right) *
                                               (right.velocity - s);
    const double rho = right.density * std::pow(fac, 2.0 / (gamma - 1.0));
    const double u   = 2.0 / (gamma + 1.0) * (-c_right + 0.5 * (gamma - 1.0) * right.velocity + s);
    const double p   = right.pressure * std::pow(fac, 2.0 * gamma / (gamma - 1.0));
    return {rho, u, p};
  }
} // namespace sphfem::analytic
