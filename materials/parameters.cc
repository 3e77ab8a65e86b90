#include <base/patterns.h>
#include <materials/parameters.h>

#include <limits>

namespace sphfem::materials
{
  using namespace base::patterns;

  void MaterialParameters::declare(base::ParameterRegistry &r)
  {
    r.add("Equation of state", equation_of_state,
          "Equation of state: ideal-gas (p = (gamma - 1) rho e), mie-gruneisen "
          "(linear-Hugoniot reference, DESIGN.md section 4) or linear-elastic (small-strain "
          "isotropic elasticity from 'Young modulus' and 'Poisson ratio'; the FEM engine's "
          "material).",
          Selection("ideal-gas|mie-gruneisen|linear-elastic"));
    r.add("Gamma", gamma, "ideal-gas: ratio of specific heats gamma (-), > 1.", Double(1.0));
    r.add("Reference density", reference_density,
          "mie-gruneisen: reference density rho0 (kg/m^3), > 0.", non_negative);
    r.add("Bulk sound speed", bulk_sound_speed,
          "mie-gruneisen: c0 of the shock-velocity relation U_s = c0 + s u_p (m/s), > 0.",
          non_negative);
    r.add("Hugoniot slope", hugoniot_slope,
          "mie-gruneisen: s of U_s = c0 + s u_p (-), >= 0.", non_negative);
    r.add("Grueneisen coefficient", grueneisen,
          "mie-gruneisen: Grueneisen coefficient Gamma0 (-), >= 0.", non_negative);
    r.add("Young modulus", young_modulus, "linear-elastic: Young's modulus E (Pa), > 0.",
          non_negative);
    r.add("Poisson ratio", poisson_ratio,
          "linear-elastic: Poisson's ratio nu (-), in [0, 0.5).", any_double);
    r.add("Strength", strength,
          "Deviatoric strength (SPH and the large-deformation FE solid): none (hydrodynamic, as "
          "the founding paper), elastic (objective-rate deviator, shear modulus), "
          "elastic-perfectly-plastic (von Mises, radial return to 'Yield stress'), "
          "linear-hardening (von Mises, yield 'Yield stress' + 'Hardening modulus' eps_p) or "
          "johnson-cook (von Mises with the flow stress (A + B eps_p^n)(1 + C ln(rate / "
          "reference rate))(1 - T*^m), or the power rate form of 'Johnson-Cook rate form')); needs a mie-gruneisen or linear-elastic equation of "
          "state (linear-elastic: p = K (1 - rho0 / rho), G = E / (2 (1 + nu))).",
          Selection("none|elastic|elastic-perfectly-plastic|linear-hardening|johnson-cook"));
    r.add("Shear modulus", shear_modulus,
          "Strength over mie-gruneisen: shear modulus G (Pa), > 0 (linear-elastic: from E, nu).",
          non_negative);
    r.add("Yield stress", yield_stress,
          "elastic-perfectly-plastic and linear-hardening: von Mises yield stress Y (Pa), > 0.",
          non_negative);
    r.add("Hardening modulus", hardening_modulus,
          "linear-hardening: plastic modulus H = d sigma_y / d eps_p (Pa), >= 0.", non_negative);
    r.add("Johnson-Cook A", jc_a, "johnson-cook: initial yield stress A (Pa), > 0.", non_negative);
    r.add("Johnson-Cook B", jc_b, "johnson-cook: hardening modulus B (Pa), >= 0.", non_negative);
    r.add("Johnson-Cook n", jc_n, "johnson-cook: hardening exponent n (-), >= 0.", non_negative);
    r.add("Johnson-Cook C", jc_c, "johnson-cook: strain-rate coefficient C (-), >= 0.",
          non_negative);
    r.add("Johnson-Cook m", jc_m, "johnson-cook: thermal-softening exponent m (-), > 0.",
          non_negative);
    r.add("Reference strain rate", reference_strain_rate,
          "johnson-cook: reference strain rate of the rate term and of the fracture law (1/s), > 0.",
          non_negative);
    r.add("Johnson-Cook rate form", rate_form,
          "johnson-cook: the strain-rate term of the flow stress and of the fracture law, "
          "rate* = rate / 'Reference strain rate': logarithmic (1 + C ln max(rate*, 1), Johnson & "
          "Cook) or power ((1 + rate*)^C, with D4 for the fracture law: the modified form Borvik "
          "et al. fitted Weldox 460 E with).",
          Selection("logarithmic|power"));
    r.add("Room temperature", room_temperature,
          "Initial temperature, and T* = 0 of the Johnson-Cook laws (K), > 0.", non_negative);
    r.add("Melting temperature", melting_temperature,
          "johnson-cook: melting temperature, T* = 1 (K), > 'Room temperature'.", non_negative);
    r.add("Specific heat", specific_heat,
          "Specific heat c_p for the adiabatic heating by plastic work (J/(kg K)), >= 0; 0: "
          "the temperature stays at 'Room temperature'.",
          non_negative);
    r.add("Taylor-Quinney coefficient", taylor_quinney,
          "Fraction of the plastic work that heats (-), in [0, 1].", non_negative);
    r.add("Failure", failure,
          "Failure of a material point: none; plastic-strain (at 'Failure strain'); johnson-cook "
          "(damage D = sum d eps_p / eps_f reaches 1, eps_f from 'Johnson-Cook fracture'). A "
          "failed point carries no deviatoric and no tensile stress.",
          Selection("none|plastic-strain|johnson-cook"));
    r.add("Minimum pressure", minimum_pressure,
          "SPH: tensile limit of the pressure (spall cutoff), p >= this (Pa), <= 0; -1e30 (the "
          "default) is no limit. A hydrodynamic solid needs one: without it a stretched "
          "Mie-Gruneisen particle pair can feed its kinetic energy from an ever more negative "
          "internal energy (measured in the paper case at 2000 m/s).",
          any_double);
    r.add("Failure strain", failure_strain,
          "plastic-strain: the equivalent plastic strain at failure (-), > 0.", non_negative);
    r.add("Failure length", failure_length,
          "Crack-band regularization of the failure (m), >= 0; 0: off. A point of size l "
          "(SPH: the particle spacing h / eta; FE: the element length) fails at 'Failure length' "
          "/ l times the failure strain, so the work a localised band spends before it fails, "
          "per unit area, does not depend on the spacing. Give the size at which the failure "
          "law holds (its calibration); without it a plug is sheared out more cheaply the finer "
          "the spacing (docs/convergence/README.md).",
          non_negative);
    r.add("Coupled damage", coupled_damage,
          "johnson-cook failure: the critical damage D_C of continuum damage coupled to the "
          "stress (-), in [0, 1); 0 (the default): uncoupled, the damage only counts towards "
          "failure. With D_C > 0 the deviatoric stress is (1 - D_C D) times the undamaged law's "
          "(D the Johnson-Cook damage: the yield surface and the elastic shear stiffness shrink "
          "to 1 - D_C of theirs at fracture, D = 1; the pressure is not coupled): the model of "
          "Borvik et al. (2001), D_C = 0.3 for Weldox 460 E.",
          non_negative);
    r.add("Johnson-Cook fracture", jc_fracture,
          "johnson-cook failure: 'D1, D2, D3, D4, D5' of eps_f = (D1 + D2 exp(D3 s*))(1 + D4 "
          "ln rate*)(1 + D5 T*), s* = -p / sigma_eq (-); with 'Johnson-Cook rate form' = power "
          "the rate term is (1 + rate*)^D4.",
          List(Double(), 5, 5, ","));
  }

  void MaterialParameters::check(const base::SceneFile &file, const unsigned int /*dimension*/) const
  {
    const std::string p = "Materials/" + name + "/";
    auto positive = [&](const std::string &entry, const double v) { file.require_positive(p + entry, v); };
    if (equation_of_state == "ideal-gas" && !(gamma > 1.0))
      file.fail(p + "Gamma", "must be > 1");
    if (equation_of_state == "mie-gruneisen")
      {
        positive("Reference density", reference_density);
        positive("Bulk sound speed", bulk_sound_speed);
      }
    if (strength != "none")
      {
        if (equation_of_state == "ideal-gas")
          file.fail(p + "Strength",
                    "strength needs Equation of state = mie-gruneisen or linear-elastic");
        if (equation_of_state == "mie-gruneisen")
          positive("Shear modulus", shear_modulus);
        if (strength == "elastic-perfectly-plastic" || strength == "linear-hardening")
          positive("Yield stress", yield_stress);
        if (strength == "johnson-cook")
          {
            positive("Johnson-Cook A", jc_a);
            positive("Johnson-Cook m", jc_m);
            positive("Reference strain rate", reference_strain_rate);
            if (!(melting_temperature > room_temperature))
              file.fail(p + "Melting temperature", "must be above 'Room temperature'");
          }
        if (taylor_quinney > 1.0)
          file.fail(p + "Taylor-Quinney coefficient", "must be in [0, 1]");
      }
    if (failure != "none" && (strength == "none" || strength == "elastic"))
      file.fail(p + "Failure", "failure needs a plastic strength model "
                               "(elastic-perfectly-plastic, linear-hardening or johnson-cook)");
    if (failure == "plastic-strain")
      positive("Failure strain", failure_strain);
    if (!(coupled_damage >= 0.0 && coupled_damage < 1.0))
      file.fail(p + "Coupled damage", "must be in [0, 1), got " + std::to_string(coupled_damage));
    if (coupled_damage > 0.0 && failure != "johnson-cook")
      file.fail(p + "Coupled damage", "needs Failure = johnson-cook");
    if (failure_length < 0.0)
      file.fail(p + "Failure length", "must be >= 0 (0: off), got " + std::to_string(failure_length));
    if (minimum_pressure > 0.0)
      file.fail(p + "Minimum pressure",
                "must be <= 0 (a tensile limit), got " + std::to_string(minimum_pressure));
    if (equation_of_state == "linear-elastic")
      {
        positive("Young modulus", young_modulus);
        if (!(poisson_ratio >= 0.0 && poisson_ratio < 0.5))
          file.fail(p + "Poisson ratio",
                    "must be in [0, 0.5) (got " + std::to_string(poisson_ratio) + ")");
      }
  }

  LinearElastic elastic_constants(const MaterialParameters &m)
  {
    if (m.equation_of_state == "linear-elastic")
      return LinearElastic::from_young_poisson(m.young_modulus, m.poisson_ratio);
    return LinearElastic::from_bulk_shear(
      m.reference_density * m.bulk_sound_speed * m.bulk_sound_speed, m.shear_modulus);
  }

  StrengthModel strength_model(const MaterialParameters &m)
  {
    using Kind    = StrengthModel::Kind;
    using Failure = StrengthModel::Failure;
    StrengthModel model;
    model.kind = m.strength == "elastic"                   ? Kind::elastic :
                 m.strength == "elastic-perfectly-plastic" ? Kind::perfectly_plastic :
                 m.strength == "linear-hardening"          ? Kind::linear_hardening :
                 m.strength == "johnson-cook"              ? Kind::johnson_cook :
                                                             Kind::none;
    model.shear_modulus = m.shear_modulus;
    model.yield_stress  = m.yield_stress;
    model.hardening_modulus = m.hardening_modulus;
    model.johnson_cook  = {m.jc_a, m.jc_b, m.jc_n, m.jc_c, m.jc_m, m.reference_strain_rate,
                           m.room_temperature, m.melting_temperature};
    const RateForm rate_form = m.rate_form == "power" ? RateForm::power : RateForm::logarithmic;
    model.johnson_cook.rate_form = rate_form;
    model.failure = m.failure == "plastic-strain" ? Failure::plastic_strain :
                    m.failure == "johnson-cook"   ? Failure::johnson_cook :
                                                    Failure::none;
    model.failure_strain = m.failure_strain;
    model.failure_length = m.failure_length;
    model.coupled_damage = m.coupled_damage;
    model.minimum_pressure = m.minimum_pressure <= -1e30 ? -std::numeric_limits<double>::infinity() :
                                                           m.minimum_pressure;
    model.fracture       = {m.jc_fracture[0], m.jc_fracture[1], m.jc_fracture[2], m.jc_fracture[3],
                            m.jc_fracture[4], m.reference_strain_rate};
    model.fracture.rate_form = rate_form;
    model.specific_heat  = m.specific_heat;
    model.taylor_quinney = m.taylor_quinney;
    if (m.equation_of_state == "linear-elastic")
      {
        if (m.strength == "none")
          model.kind = Kind::elastic;
        model.shear_modulus = elastic_constants(m).mu;
      }
    return model;
  }

} // namespace sphfem::materials
