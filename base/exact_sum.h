#pragma once
/**
 * @file base/exact_sum.h
 * A sum of doubles without rounding: every term is added exactly into a fixed-point number
 * that spans the whole range of doubles (2^-1126 .. 2^1177, 32-bit digits in 64-bit words,
 * carries deferred), and value() rounds the exact result once. The result does not depend on
 * the order of the terms, so a sum over particles is the same bits for any numbering, any
 * number of threads and any number of MPI ranks (the digits of the ranks' partial sums add up
 * exactly too: see digits()). The records' totals (energies, momenta, masses) use it.
 *
 * Cost: a few integer operations a term (about 5 ns); 600 bytes a sum.
 */
#include <array>
#include <cmath>
#include <cstdint>

namespace sphfem::base
{
  class ExactSum
  {
  public:
    static constexpr unsigned int n_digits = 72;
    /// The exponent of the lowest digit's lowest bit: below the smallest subnormal's.
    static constexpr int lowest_bit = -1126;

    ExactSum() = default;

    ExactSum &operator+=(const double x)
    {
      if (x == 0.0)
        return *this;
      if (!std::isfinite(x))
        {
          non_finite += x;
          return *this;
        }
      int             exponent;
      const double    fraction = std::frexp(x, &exponent);
      const long long mantissa = static_cast<long long>(std::ldexp(fraction, 53)); // exact
      const int       position = exponent - 53 - lowest_bit;                       // >= 0
      const unsigned __int128 shifted =
        static_cast<unsigned __int128>(mantissa < 0 ? -mantissa : mantissa) << (position & 31);
      const int           k    = position >> 5;
      const long long     sign = mantissa < 0 ? -1 : 1;
      digit[k] += sign * static_cast<long long>(shifted & 0xffffffffu);
      digit[k + 1] += sign * static_cast<long long>((shifted >> 32) & 0xffffffffu);
      digit[k + 2] += sign * static_cast<long long>(shifted >> 64);
      // A digit takes 2^31 terms of up to 2^32 each before it could overflow.
      if (++n_since_normalized == (1u << 30))
        normalize();
      return *this;
    }

    ExactSum &operator+=(const ExactSum &other)
    {
      ExactSum b = other;
      b.normalize();
      normalize();
      for (unsigned int k = 0; k < n_digits; ++k)
        digit[k] += b.digit[k];
      non_finite += b.non_finite;
      normalize();
      return *this;
    }

    /// The exact sum rounded to a double (a function of the exact value only).
    double value() const
    {
      if (non_finite != 0.0 || std::isnan(non_finite))
        return non_finite;
      ExactSum s = *this;
      s.normalize();
      // A negative sum: its magnitude, in canonical digits, then the sign.
      const bool negative = s.digit[n_digits - 1] < 0;
      if (negative)
        {
          for (auto &d : s.digit)
            d = -d;
          s.normalize();
        }
      double v = 0.0;
      for (int k = n_digits - 1; k >= 0; --k)
        if (s.digit[k] != 0)
          v += std::ldexp(static_cast<double>(s.digit[k]), 32 * k + lowest_bit);
      return negative ? -v : v;
    }

    /// The digits in canonical form (all but the top one in [0, 2^32)): the partial sums of
    /// several ranks add up digit by digit (then normalize()).
    std::array<long long, n_digits> &digits()
    {
      normalize();
      return digit;
    }
    double &non_finite_part()
    {
      return non_finite;
    }
    /// Propagates the carries: every digit but the top one into [0, 2^32).
    void normalize()
    {
      for (unsigned int k = 0; k + 1 < n_digits; ++k)
        {
          const long long carry = digit[k] >> 32; // floor division (arithmetic shift)
          digit[k] -= carry * (1ll << 32);
          digit[k + 1] += carry;
        }
      n_since_normalized = 0;
    }

  private:
    std::array<long long, n_digits> digit{};
    double                          non_finite = 0.0; ///< the sum of the infinite and NaN terms
    unsigned int                    n_since_normalized = 0;
  };
} // namespace sphfem::base
