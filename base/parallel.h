#pragma once
/**
 * @file base/parallel.h
 * Threads for the solvers' loops (TBB through deal.II; the thread count is deal.II's
 * MultithreadInfo::n_threads(), set by `sphfem --threads N` or DEAL_II_NUM_THREADS).
 *
 * Results do not depend on the number of threads, bit for bit: work is cut into blocks of a
 * fixed size (never by the thread count), every block writes only its own outputs, and whatever
 * is summed over blocks is summed block by block in block order. A loop over particles or rows
 * that writes one entry per index needs nothing more; a sum goes through blocked_reduce().
 */
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/parallel.h>

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <vector>

namespace sphfem::base
{
  /// The number of threads the loops below use.
  inline unsigned int n_threads()
  {
    return dealii::MultithreadInfo::n_threads();
  }

  /**
   * Calls f(begin, end) for the blocks [b * block, min((b + 1) * block, n)), b = 0, 1, ..., in
   * parallel when there are several blocks and threads. f must only write what belongs to its
   * own indices.
   */
  template <typename Function>
  void for_each_block(const std::size_t n, const std::size_t block, const Function &f)
  {
    const std::size_t n_blocks = (n + block - 1) / block;
    auto              run      = [&](const std::size_t b0, const std::size_t b1) {
      for (std::size_t b = b0; b < b1; ++b)
        f(b * block, std::min(n, (b + 1) * block));
    };
    if (n_blocks <= 1 || n_threads() == 1)
      run(0, n_blocks);
    else
      dealii::parallel::apply_to_subranges(std::size_t(0), n_blocks, run, 1);
  }

  /// Calls f(i) for every i in [0, n), in blocks of `block` indices.
  template <typename Function>
  void parallel_for(const std::size_t n, const Function &f, const std::size_t block = 512)
  {
    for_each_block(n, block, [&](const std::size_t begin, const std::size_t end) {
      for (std::size_t i = begin; i < end; ++i)
        f(i);
    });
  }

  /**
   * A reduction that is the same for any thread count: block b starts from `zero` and folds its
   * indices with accumulate(begin, end, T &partial); the partials are then combined with
   * combine(T &total, const T &partial) in block order.
   */
  template <typename T, typename Accumulate, typename Combine>
  T blocked_reduce(const std::size_t n,
                   const std::size_t block,
                   const T &         zero,
                   const Accumulate &accumulate,
                   const Combine &   combine)
  {
    const std::size_t n_blocks = (n + block - 1) / block;
    std::vector<T>    partial(n_blocks, zero);
    for_each_block(n, block, [&](const std::size_t begin, const std::size_t end) {
      accumulate(begin, end, partial[begin / block]);
    });
    T total = zero;
    for (const T &p : partial)
      combine(total, p);
    return total;
  }
} // namespace sphfem::base
