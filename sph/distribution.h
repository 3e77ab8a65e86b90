#pragma once
/**
 * @file sph/distribution.h
 * The particles on MPI: an owner per particle, halo copies of the neighbours' particles,
 * migration, load balance, and the reductions the physics and the records need. A separate
 * layer (Cabana's sense): storage (sph/particles.h) knows nothing of it, the physics
 * (sph/riemann_hydro.h) calls it at a neighbour search and at every rate evaluation.
 *
 * Partition. Recursive coordinate bisection of the particles by count: the ranks are halved
 * (the left half floor(P/2) of them) and the particles cut by a plane normal to the longest
 * side of their bounding box, placed half way between the two particle coordinates where the
 * count of the left side reaches its share; the halves are cut again until every rank has its
 * box. The cuts are made from every rank's particles together (counts by allreduce), so the
 * partition is the same whoever holds which particle. A rank owns the particles inside its
 * region of the cut tree.
 *
 * Halo. At every neighbour search each rank receives a copy of every particle of another rank
 * that lies within `range` of the bounding box of its own particles (periodic faces included),
 * and keeps that list of copies until the next search; every rate evaluation refreshes their
 * state (one exchange). The physics asks for range = 2 (2 h_max + skin): twice the Verlet
 * list's radius, so that a halo particle within reach of an owned one has every neighbour of
 * its own present, and its gradients, moments and corrections come out of the same sums as on
 * its owner (no second exchange for the reconstruction). Halo particles lie behind the owned
 * ones in the particle arrays, [n_real, n_real + n_halo), before the wall images.
 *
 * Migration, load balance. At the renumbering steps (every 25 steps, sph/time_integrator.h)
 * the particles that left their rank's region move to their new owner, with the integrator's
 * per-particle rates; when the largest rank holds more than (1 + threshold) times the mean
 * count, the partition is made again from the present positions first.
 *
 * Results do not depend on the number of ranks: the physics sums every particle's pairs in
 * the order of the other particles' ids and orients every pair by id (sph/riemann_hydro.h), so
 * a particle's rates are the same bits whichever rank computes them and however the particles
 * are laid out; only the global sums of the records (energies, momenta) are added in another
 * order (to round-off).
 */
#include <base/exact_sum.h>
#include <sph/boundaries.h>
#include <sph/particles.h>

#include <mpi.h>

#include <string>
#include <vector>

namespace sphfem::sph
{
  template <int dim>
  class ParticleDistribution
  {
  public:
    /// Particles on `communicator`; the partition is made again when the largest rank holds
    /// more than (1 + rebalance_threshold) times the mean count.
    ParticleDistribution(MPI_Comm communicator, const Domain<dim> &domain, double rebalance_threshold);

    unsigned int n_ranks() const
    {
      return size;
    }
    unsigned int this_rank() const
    {
      return rank;
    }

    /**
     * Keeps this rank's share of `particles`, which holds the same particles on every rank
     * (a new run's lattice, a checkpoint read everywhere): the partition is made from them, the
     * others are dropped. `extra` holds `width` numbers per particle that go with it (rates,
     * search positions). Throws std::runtime_error, the same on every rank, where a rank
     * would own no particle.
     */
    void distribute(ParticleData<dim> &particles, std::vector<double> &extra, unsigned int width);

    /// The particles (ghost-free) that left this rank's region go to their owner (after a new
    /// partition if the load is out of balance, and again after one if a rank was left
    /// without particles), with their `width` extra numbers each.
    void migrate(ParticleData<dim> &particles, std::vector<double> &extra, unsigned int width);

    /**
     * Appends copies of the other ranks' particles within `range` of this rank's particles
     * (their positions now) behind the real ones and keeps the list (collective). Returns how
     * many were appended.
     */
    unsigned int build_halo(ParticleData<dim> &particles, double range);
    /// Appends the halo of the last build_halo() again with the owners' present state.
    unsigned int update_halo(ParticleData<dim> &particles);
    /// The halo's size on this rank.
    unsigned int n_halo() const
    {
      return n_received;
    }

    /**
     * Every rank's real particles, on every rank, in id order, with their `width` extra
     * numbers in `extra_out` (collective).
     */
    ParticleData<dim> gather(const ParticleData<dim> &particles, const std::vector<double> &extra,
                             unsigned int width, std::vector<double> &extra_out) const;

    /// Every rank's exact sums added (exactly: the same bits for any number of ranks).
    void         sum(std::vector<base::ExactSum> &x) const;
    double       sum(double x) const;
    void         sum(std::vector<double> &x) const;
    double       max(double x) const;
    double       min(double x) const;
    unsigned int max(unsigned int x) const;
    bool         any(bool x) const;
    /// The value of the rank that has `have` set (the lowest such rank); "" if none has.
    std::string first(const std::string &x, bool have) const;
    /// `text` of the rank `from`.
    std::string broadcast(const std::string &text, unsigned int from) const;

    /// What the halo and the migration cost so far (for the summary).
    struct Statistics
    {
      std::size_t n_halo_builds = 0, n_halo_updates = 0, n_migrated = 0, n_repartitions = 0;
      double      halo_bytes    = 0; ///< sent by this rank at the last halo update
      double      largest_imbalance = 0; ///< max count / mean count - 1 seen at a migration
    };
    const Statistics &statistics() const
    {
      return stats;
    }

  private:
    /// The cut tree's node: a range of ranks and, if more than one, its cut.
    struct Node
    {
      unsigned int first_rank, n_ranks;
      unsigned int direction = 0;
      double       cut       = 0;
      int          left = -1, right = -1;
    };
    /// Makes the cut tree from the real particles of all ranks (collective).
    void partition(const ParticleData<dim> &particles, unsigned int begin, unsigned int end);
    unsigned int owner(const Vector<dim> &x) const;
    /// Sends particle i of `particles` to `destination[i]` (this rank: it stays); collective.
    void exchange(ParticleData<dim> &particles, std::vector<double> &extra, unsigned int width,
                  const std::vector<unsigned int> &destination);
    /// Distance from x to the box [lo, hi] with the periodic faces' images.
    double distance_to_box(const Vector<dim> &x, const Vector<dim> &lo, const Vector<dim> &hi) const;
    /// Sends the records of the send lists; appends the received ones.
    void send_halo(ParticleData<dim> &particles);

    MPI_Comm          communicator;
    unsigned int      size, rank;
    Domain<dim>       domain;
    Vector<dim>       period; ///< > 0 in a periodic direction
    double            threshold;
    std::vector<Node> tree;
    /// The halo's lists: per rank the particles sent to it, the counts received from it.
    std::vector<std::vector<unsigned int>> send_list;
    std::vector<int>                       n_from;
    unsigned int                           n_received = 0;
    std::vector<double>                    send_buffer, receive_buffer;
    Statistics                             stats;
  };
} // namespace sphfem::sph
