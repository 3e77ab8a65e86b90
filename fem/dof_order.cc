#include <fem/dof_order.h>

#include <algorithm>
#include <numeric>

namespace sphfem::fem
{
  std::vector<unsigned int> canonical_places(const std::vector<DofKey> &owned, MPI_Comm communicator,
                                             bool &unique)
  {
    int n_ranks = 1, rank = 0;
    MPI_Comm_size(communicator, &n_ranks);
    MPI_Comm_rank(communicator, &rank);
    const int        n = static_cast<int>(4 * owned.size());
    std::vector<int> counts(n_ranks), offsets(n_ranks, 0);
    MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, communicator);
    for (int r = 1; r < n_ranks; ++r)
      offsets[r] = offsets[r - 1] + counts[r - 1];
    std::vector<DofKey> keys((std::size_t(offsets.back()) + counts.back()) / 4);
    MPI_Allgatherv(owned.data(), n, MPI_DOUBLE, keys.data(), counts.data(), offsets.data(), MPI_DOUBLE,
                   communicator);
    std::vector<unsigned int> order(keys.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&keys](const unsigned int a, const unsigned int b) {
      return keys[a] < keys[b] || (keys[a] == keys[b] && a < b);
    });
    unique = true;
    for (std::size_t k = 1; k < order.size() && unique; ++k)
      unique = keys[order[k - 1]] < keys[order[k]];
    // This rank's DoF l is number first + l of all ranks' (owned DoFs in rank order).
    const std::size_t         first = std::size_t(offsets[rank]) / 4;
    std::vector<unsigned int> places(owned.size());
    if (!unique)
      {
        std::iota(places.begin(), places.end(), static_cast<unsigned int>(first));
        return places;
      }
    std::vector<unsigned int> place(keys.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      place[order[k]] = static_cast<unsigned int>(k);
    for (std::size_t l = 0; l < owned.size(); ++l)
      places[l] = place[first + l];
    return places;
  }
} // namespace sphfem::fem
