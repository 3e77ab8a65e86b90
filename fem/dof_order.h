#pragma once
/**
 * @file fem/dof_order.h
 * A canonical order of a distributed mesh's DoFs for checkpoints: the DoFs sorted by a key that
 * does not depend on the partition (a support point and component, a vertex index), so that a
 * state written on one number of MPI ranks is read on another.
 */
#include <mpi.h>

#include <array>
#include <vector>

namespace sphfem::fem
{
  /// A DoF's key, compared lexicographically.
  using DofKey = std::array<double, 4>;

  /**
   * The places of this rank's owned DoFs (keys `owned`, in local order) in the order of all
   * ranks' keys; collective. `unique` is false where two DoFs have the same key: the places are
   * then the global order (the ranks' owned DoFs in rank order), which depends on the partition.
   */
  std::vector<unsigned int> canonical_places(const std::vector<DofKey> &owned, MPI_Comm communicator,
                                             bool &unique);
} // namespace sphfem::fem
