#include <run/solver.h>

namespace sphfem::run
{
  std::string Solver::describe() const
  {
    return "";
  }
} // namespace sphfem::run
