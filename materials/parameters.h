#pragma once
/**
 * @file materials/parameters.h
 * A material as a scene declares it (subsection Materials/<name>): the equation of state, the
 * strength and the failure model with their constants, each entry documented with its SI unit,
 * the rules the entries must obey, and the pure-function models they describe (the same for
 * every solver that uses the material).
 */
#include <base/scene.h>
#include <materials/elastic.h>
#include <materials/strength.h>

#include <string>
#include <vector>

namespace sphfem::materials
{
  struct MaterialParameters
  {
    std::string name;
    std::string equation_of_state = "ideal-gas";
    double      gamma             = 1.4;
    double      reference_density = 7900.0;
    double      bulk_sound_speed  = 4570.0;
    double      hugoniot_slope    = 1.49;
    double      grueneisen        = 1.93;
    double      young_modulus     = 0.0;
    double      poisson_ratio     = 0.0;
    std::string strength          = "none";
    double      shear_modulus     = 0.0;
    double      yield_stress      = 0.0;
    double      hardening_modulus = 0.0;
    // Johnson-Cook flow stress (defaults: OFHC copper, DESIGN.md section 4)
    double jc_a = 90e6, jc_b = 292e6, jc_n = 0.31, jc_c = 0.025, jc_m = 1.09;
    double reference_strain_rate = 1.0;
    std::string rate_form        = "logarithmic";
    double room_temperature      = 293.0;
    double melting_temperature   = 1356.0;
    double specific_heat         = 0.0;
    double taylor_quinney        = 0.9;
    // Failure
    std::string         failure          = "none";
    double              minimum_pressure = -1e30;
    double              failure_strain   = 0.0;
    double              failure_length   = 0.0;
    double              coupled_damage   = 0.0;
    std::vector<double> jc_fracture{0.54, 4.89, -3.03, 0.014, 1.12};

    /// Declares the entries in the registry's current subsection.
    void declare(base::ParameterRegistry &registry);
    /// The rules every solver needs (`dimension` of the scene); fails naming the entry.
    void check(const base::SceneFile &file, unsigned int dimension) const;
  };

  /**
   * The small-strain elastic constants of a material: E and nu of a linear-elastic one; for a
   * Mie-Gruneisen solid K = rho0 c0^2 and G its shear modulus (the hybrid's FE far field).
   */
  LinearElastic elastic_constants(const MaterialParameters &material);

  /// The strength and failure model a material's entries describe (a linear-elastic material
  /// without a strength entry is elastic with G = E / (2 (1 + nu)) in SPH).
  StrengthModel strength_model(const MaterialParameters &material);
} // namespace sphfem::materials
