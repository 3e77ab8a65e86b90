#include <materials/eos.h>

namespace sphfem::materials
{
  std::string EquationOfState::name() const
  {
    return std::holds_alternative<IdealGas>(model) ? "ideal-gas" : "mie-gruneisen";
  }
} // namespace sphfem::materials
