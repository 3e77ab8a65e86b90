#pragma once
// The bit pattern of a double, for the tests whose property is bit identity (two pairs at a
// time against one, masked passes against a loop with exits), not a tolerance.
#include <cstdint>
#include <cstring>

namespace sphfem::testing_support
{
  inline std::uint64_t bits(const double x)
  {
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
  }
} // namespace sphfem::testing_support
