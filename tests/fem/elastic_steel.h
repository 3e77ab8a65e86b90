#pragma once
// The FE solid tests' elastic steel (tests/fem/contact_test.cc, subcycling_test.cc): a
// linear equation of state p = K (1 - rho0 / rho) (Mie-Gruneisen with c0 = sqrt(K / rho0),
// s = Gamma = 0) and an elastic deviator, from E and nu.
#include <fem/solid_element.h>

#include <cmath>

namespace sphfem::testing_support
{
  inline fem::solid::Material elastic_steel(const double rho = 7850.0, const double E = 200e9, const double nu = 0.3)
  {
    const double         K = E / (3.0 * (1.0 - 2.0 * nu)), G = E / (2.0 * (1.0 + nu));
    fem::solid::Material steel;
    steel.density                = rho;
    steel.eos                    = materials::EquationOfState(materials::MieGruneisen{rho, std::sqrt(K / rho), 0.0, 0.0});
    steel.strength.kind          = materials::StrengthModel::Kind::elastic;
    steel.strength.shear_modulus = G;
    return steel;
  }
} // namespace sphfem::testing_support
