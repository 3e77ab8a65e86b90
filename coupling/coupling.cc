#include <coupling/coupling.h>

namespace sphfem::coupling
{
  bool is_available()
  {
    return false;
  }
} // namespace sphfem::coupling
