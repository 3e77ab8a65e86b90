#pragma once
/**
 * @file materials/eos.h
 * Equations of state as pure functions of (density, specific internal energy), shared by SPH and
 * (later) FEM. Each EOS also gives the shock speed relative to the unshocked material for a given
 * velocity jump, used by the shock-impedance option of the Riemann solver (DESIGN.md §3).
 *
 * Units: SI (kg/m^3, J/kg, Pa, m/s); the ideal-gas verification cases are dimensionless.
 */
#include <cmath>
#include <string>
#include <variant>

namespace sphfem::materials
{
  /**
   * A shock-speed law in closed form, W(c, du) for a velocity jump du >= 0:
   * W = s du + sqrt(c^2 + (s du)^2) if `quadratic` (ideal gas, exact), else W = c + s du (linear
   * U_s-u_p Hugoniot). Cheap enough to call inside the pair loop without a dispatch.
   */
  struct ShockLaw
  {
    double slope;
    bool   quadratic;
    double operator()(const double c, const double du) const
    {
      const double sdu = slope * du;
      return quadratic ? sdu + std::sqrt(c * c + sdu * sdu) : c + sdu;
    }
  };

  /// Ideal gas, p = (gamma - 1) rho e.
  struct IdealGas
  {
    double gamma = 1.4;

    double pressure(const double rho, const double e) const
    {
      return (gamma - 1.0) * rho * e;
    }
    double sound_speed([[maybe_unused]] const double rho, const double e) const
    {
      return std::sqrt(std::max(gamma * (gamma - 1.0) * e, 0.0));
    }
    double internal_energy(const double rho, const double p) const
    {
      return p / ((gamma - 1.0) * rho);
    }
    /// Shock speed relative to the upstream gas (exact): the quadratic law, s = (gamma + 1)/4.
    ShockLaw shock_law() const
    {
      return {0.25 * (gamma + 1.0), true};
    }
  };

  /**
   * Mie-Grüneisen with the linear-Hugoniot reference (DESIGN.md §4), eta = 1 - rho0/rho:
   *   compression: p = p_H(eta) (1 - Gamma0 eta / 2) + Gamma0 rho0 e,
   *                p_H = rho0 c0^2 eta / (1 - s eta)^2,
   *   tension:     p = rho0 c0^2 eta + Gamma0 rho0 e.
   */
  struct MieGruneisen
  {
    double rho0   = 7900.0;
    double c0     = 4570.0;
    double s      = 1.49;
    double gamma0 = 1.93;

    double eta(const double rho) const
    {
      return 1.0 - rho0 / rho;
    }
    /// Hugoniot pressure p_H(rho) (compression only).
    double hugoniot_pressure(const double rho) const
    {
      const double x = eta(rho);
      const double d = 1.0 - s * x;
      return rho0 * c0 * c0 * x / (d * d);
    }
    /// Specific internal energy on the Hugoniot from the rest state: e_H = p_H eta / (2 rho0).
    double hugoniot_energy(const double rho) const
    {
      return 0.5 * hugoniot_pressure(rho) * eta(rho) / rho0;
    }
    /// The cold (reference) part p_ref(eta) of the pressure, so that p = p_ref + Gamma0 rho0 e.
    double reference_pressure(const double rho) const
    {
      const double x = eta(rho);
      if (x <= 0.0)
        return rho0 * c0 * c0 * x;
      return hugoniot_pressure(rho) * (1.0 - 0.5 * gamma0 * x);
    }
    double pressure(const double rho, const double e) const
    {
      return reference_pressure(rho) + gamma0 * rho0 * e;
    }
    /// c^2 = dp/drho|_e + p/rho^2 dp/de, floored at a small fraction of c0^2.
    double sound_speed(const double rho, const double e) const
    {
      const double x    = eta(rho);
      const double k    = rho0 * c0 * c0;
      double       dpdx = k; // d p_ref / d eta
      if (x > 0.0)
        {
          const double d   = 1.0 - s * x;
          const double pH  = k * x / (d * d);
          const double dpH = k * (1.0 + s * x) / (d * d * d);
          dpdx             = dpH * (1.0 - 0.5 * gamma0 * x) - 0.5 * gamma0 * pH;
        }
      const double p  = pressure(rho, e);
      const double c2 = dpdx * rho0 / (rho * rho) + p * gamma0 * rho0 / (rho * rho);
      return std::sqrt(std::max(c2, 1e-4 * c0 * c0));
    }
    /// The e of pressure p at density rho; with Gamma0 = 0 (a purely elastic, barotropic
    /// solid) e does not set p and is taken as 0.
    double internal_energy(const double rho, const double p) const
    {
      return gamma0 == 0.0 ? 0.0 : (p - reference_pressure(rho)) / (gamma0 * rho0);
    }
    /// Linear U_s-u_p Hugoniot: W = c + s du (c0 + s u_p from the rest state).
    ShockLaw shock_law() const
    {
      return {s, false};
    }
  };

  /// An equation of state chosen by the scene.
  class EquationOfState
  {
  public:
    EquationOfState() = default;
    template <typename Model>
    explicit EquationOfState(const Model &model)
      : model(model)
    {}

    double pressure(const double rho, const double e) const
    {
      return std::visit([&](const auto &m) { return m.pressure(rho, e); }, model);
    }
    double sound_speed(const double rho, const double e) const
    {
      return std::visit([&](const auto &m) { return m.sound_speed(rho, e); }, model);
    }
    double internal_energy(const double rho, const double p) const
    {
      return std::visit([&](const auto &m) { return m.internal_energy(rho, p); }, model);
    }
    ShockLaw shock_law() const
    {
      return std::visit([](const auto &m) { return m.shock_law(); }, model);
    }
    /// The model's name as written in a scene (`ideal-gas`, `mie-gruneisen`).
    std::string name() const;

    template <typename Model>
    const Model *get_if() const
    {
      return std::get_if<Model>(&model);
    }

  private:
    std::variant<IdealGas, MieGruneisen> model;
  };
} // namespace sphfem::materials
