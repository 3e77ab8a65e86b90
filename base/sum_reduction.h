#pragma once
/**
 * @file base/sum_reduction.h
 * Named sums over the MPI ranks in one MPI_Allreduce: every quantity is declared once with its
 * size and gets a Slot; the code writes this rank's part into local(slot) and reads the sum
 * over all ranks from global(slot) after sum(). No offsets are computed by hand, and a new
 * quantity is one more add(). The sums are taken entry by entry, so the layout does not change
 * any result.
 */
#include <deal.II/base/exceptions.h>

#include <mpi.h>

#include <algorithm>
#include <string>
#include <vector>

namespace sphfem::base
{
  class SumReduction
  {
  public:
    /// Where one quantity's numbers lie.
    struct Slot
    {
      unsigned int offset = 0, size = 0;
    };

    /// Declares a quantity of `size` numbers (its name documents it in the debugger and in
    /// `names()`). All slots are declared before the first sum().
    Slot add(const std::string &name, const unsigned int size = 1)
    {
      const Slot slot{static_cast<unsigned int>(local_values.size()), size};
      local_values.resize(local_values.size() + size, 0.0);
      global_values.resize(local_values.size(), 0.0);
      slot_names.push_back(name);
      return slot;
    }
    /// Forgets every slot (to declare them anew).
    void clear()
    {
      local_values.clear();
      global_values.clear();
      slot_names.clear();
    }

    /// Zeroes this rank's parts.
    void zero()
    {
      std::fill(local_values.begin(), local_values.end(), 0.0);
    }
    double &local(const Slot &slot, const unsigned int k = 0)
    {
      AssertIndexRange(k, slot.size);
      return local_values[slot.offset + k];
    }
    /// The sum over all ranks at the last sum().
    double global(const Slot &slot, const unsigned int k = 0) const
    {
      AssertIndexRange(k, slot.size);
      return global_values[slot.offset + k];
    }
    /// Sums every slot over the ranks of `communicator` (collective).
    void sum(const MPI_Comm communicator)
    {
      MPI_Allreduce(local_values.data(), global_values.data(), static_cast<int>(local_values.size()),
                    MPI_DOUBLE, MPI_SUM, communicator);
    }
    const std::vector<std::string> &names() const
    {
      return slot_names;
    }

  private:
    std::vector<double>      local_values, global_values;
    std::vector<std::string> slot_names;
  };
} // namespace sphfem::base
