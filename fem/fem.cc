#include <fem/fem.h>

namespace sphfem::fem
{
  bool is_available()
  {
    return false;
  }
} // namespace sphfem::fem
