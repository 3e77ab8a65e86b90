#pragma once
/**
 * @file sph/neighbour_search.h
 * Cell-linked-list neighbour search, O(N). Particles are binned into cells at least as wide as
 * the largest interaction radius 2 max(h) + skin; every unordered pair (i, j) with
 * |r_ij| < 2 h_ij + skin, h_ij = (h_i + h_j)/2, is reported exactly once. Periodic directions use the
 * minimum image, so a periodic pair is a single pair and its forces are exactly antisymmetric.
 */
#include <sph/particles.h>

#include <array>
#include <vector>

namespace sphfem::sph
{
  /// An interacting pair; the separation r_j - r_i (minimum image) is recomputed by the users.
  struct Pair
  {
    unsigned int i, j;
  };

  /// Periodicity of the search domain: period[d] > 0 in a periodic direction, 0 otherwise.
  template <int dim>
  struct Periodicity
  {
    std::array<double, dim> lower{};
    std::array<double, dim> period{};
    std::array<double, dim> inverse_period{}; ///< 1 / period (0 where not periodic)

    /// The minimum-image separation x_j - x_i.
    Vector<dim> separation(const Vector<dim> &xi, const Vector<dim> &xj) const
    {
      // Without a branch: where the direction is not periodic, period and inverse_period
      // are 0 and the correction is exactly 0.
      Vector<dim> r = xj - xi;
      for (unsigned int d = 0; d < dim; ++d)
        r[d] -= period[d] * std::nearbyint(r[d] * inverse_period[d]);
      return r;
    }
  };

  template <int dim>
  class CellList
  {
  public:
    /**
     * Finds all pairs among the first n particles closer than support_factor * h_ij + skin (the
     * kernel support, and with skin > 0 the candidates of a Verlet list: the pairs that can come
     * into the support before any particle has moved skin / 2). Throws std::runtime_error if a
     * periodic period is shorter than two interaction radii (a particle would then interact
     * with two images of one neighbour).
     */
    void find_pairs(const std::vector<Vector<dim>> &x,
                    const std::vector<double> &     h,
                    unsigned int                    n,
                    double                          support_factor,
                    const Periodicity<dim> &        periodicity,
                    std::vector<Pair> &             pairs,
                    double                          skin = 0.0);

    /// The cell-sorted order of the last search (for reordering particles for locality).
    const std::vector<unsigned int> &sorted_order() const
    {
      return sorted;
    }

  private:
    std::array<unsigned int, dim> n_cells{};
    std::vector<unsigned int>     cell_start; ///< CSR offsets into `sorted`
    std::vector<unsigned int>     sorted;     ///< particle indices sorted by cell
    std::vector<unsigned int>     cell_of;    ///< cell of each particle
    std::vector<Vector<dim>>      x_sorted;   ///< positions in cell order
    std::vector<double>           h_sorted;   ///< smoothing lengths in cell order
    std::vector<std::vector<Pair>> block_pairs; ///< per block of cells: its pairs (and room)
    std::vector<std::size_t>       block_count; ///< per block of cells: how many pairs it found
  };

  /// O(N^2) reference search, for tests.
  template <int dim>
  std::vector<Pair> brute_force_pairs(const std::vector<Vector<dim>> &x,
                                      const std::vector<double> &     h,
                                      double                          support_factor,
                                      const Periodicity<dim> &        periodicity);
} // namespace sphfem::sph
