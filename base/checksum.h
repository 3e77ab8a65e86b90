#pragma once
/**
 * @file base/checksum.h
 * A 64-bit FNV-1a hash of a run's state, for the restart test's `state_checksum`: the bytes of
 * every double in a fixed order, so equal states (to the last bit) give equal checksums.
 */
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace sphfem::base
{
  class Checksum
  {
  public:
    void add(const double value)
    {
      unsigned char bytes[sizeof(double)];
      std::memcpy(bytes, &value, sizeof(double));
      for (const unsigned char b : bytes)
        {
          hash ^= b;
          hash *= 1099511628211ull;
        }
    }
    void add(const std::vector<double> &values)
    {
      for (const double v : values)
        add(v);
    }
    /// Any bytes (a checkpoint entry's name, its text, its integers).
    void add_bytes(const void *data, const std::size_t n_bytes)
    {
      const auto *bytes = static_cast<const unsigned char *>(data);
      for (std::size_t k = 0; k < n_bytes; ++k)
        {
          hash ^= bytes[k];
          hash *= 1099511628211ull;
        }
    }
    /// 16 hex digits.
    std::string hex() const
    {
      std::ostringstream s;
      s << std::hex << std::setw(16) << std::setfill('0') << hash;
      return s.str();
    }

  private:
    std::uint64_t hash = 1469598103934665603ull;
  };
} // namespace sphfem::base
