#include <sph/distribution.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace sphfem::sph
{
  namespace
  {
    /// A particle as numbers (the integers are exact in a double): its whole state.
    template <int dim>
    constexpr unsigned int record_width = 2 * dim + 20;

    template <int dim>
    void pack(const ParticleData<dim> &p, const unsigned int i, double *out)
    {
      for (unsigned int d = 0; d < dim; ++d)
        {
          *out++ = p.position[i][d];
          *out++ = p.velocity[i][d];
        }
      const auto &s = p.deviator[i];
      for (const double x : {p.density[i], p.internal_energy[i], s.xx, s.yy, s.zz, s.xy, s.xz, s.yz,
                             p.plastic_strain[i], p.temperature[i], p.damage[i], double(p.failed[i]),
                             p.mass[i], double(p.material[i]), double(p.body[i]), double(p.id[i]),
                             p.smoothing_length[i], p.pressure[i], p.sound_speed[i], p.volume[i]})
        *out++ = x;
    }

    /// Appends the particle of a record (behind whatever is there).
    template <int dim>
    void append(ParticleData<dim> &p, const double *in)
    {
      Vector<dim> x, v;
      for (unsigned int d = 0; d < dim; ++d)
        {
          x[d] = *in++;
          v[d] = *in++;
        }
      p.position.push_back(x);
      p.velocity.push_back(v);
      p.density.push_back(*in++);
      p.internal_energy.push_back(*in++);
      materials::Deviator s;
      s.xx = *in++;
      s.yy = *in++;
      s.zz = *in++;
      s.xy = *in++;
      s.xz = *in++;
      s.yz = *in++;
      p.deviator.push_back(s);
      p.plastic_strain.push_back(*in++);
      p.temperature.push_back(*in++);
      p.damage.push_back(*in++);
      p.failed.push_back(static_cast<unsigned char>(*in++));
      p.mass.push_back(*in++);
      p.material.push_back(static_cast<unsigned int>(*in++));
      p.body.push_back(static_cast<unsigned int>(*in++));
      p.id.push_back(static_cast<unsigned int>(*in++));
      p.smoothing_length.push_back(*in++);
      p.pressure.push_back(*in++);
      p.sound_speed.push_back(*in++);
      p.volume.push_back(*in++);
    }

    /// Exchanges `send` (per destination `counts` numbers, in rank order) for what the others
    /// send; returns the received numbers in source-rank order and their counts.
    std::vector<double> all_to_all(MPI_Comm comm, const std::vector<double> &send,
                                   const std::vector<int> &counts, std::vector<int> &received_counts)
    {
      const int n = static_cast<int>(counts.size());
      received_counts.assign(n, 0);
      MPI_Alltoall(counts.data(), 1, MPI_INT, received_counts.data(), 1, MPI_INT, comm);
      std::vector<int> send_offset(n, 0), receive_offset(n, 0);
      for (int r = 1; r < n; ++r)
        {
          send_offset[r]    = send_offset[r - 1] + counts[r - 1];
          receive_offset[r] = receive_offset[r - 1] + received_counts[r - 1];
        }
      std::vector<double> received(receive_offset[n - 1] + received_counts[n - 1]);
      MPI_Alltoallv(send.data(), counts.data(), send_offset.data(), MPI_DOUBLE, received.data(),
                    received_counts.data(), receive_offset.data(), MPI_DOUBLE, comm);
      return received;
    }
  } // namespace

  template <int dim>
  ParticleDistribution<dim>::ParticleDistribution(MPI_Comm communicator, const Domain<dim> &domain,
                                                  const double rebalance_threshold)
    : communicator(communicator)
    , domain(domain)
    , threshold(rebalance_threshold)
  {
    int s = 1, r = 0;
    MPI_Comm_size(communicator, &s);
    MPI_Comm_rank(communicator, &r);
    size = s;
    rank = r;
    const Periodicity<dim> periodicity = domain.periodicity();
    for (unsigned int d = 0; d < dim; ++d)
      period[d] = periodicity.period[d];
    send_list.resize(size);
    n_from.assign(size, 0);
  }

  template <int dim>
  void ParticleDistribution<dim>::partition(const ParticleData<dim> &p, const unsigned int begin,
                                            const unsigned int end)
  {
    tree.assign(1, Node{0, size});
    std::vector<int> node_of(end - begin, 0); // the leaf or active node of every particle
    std::vector<int> active; // the nodes with more than one rank: to be cut
    if (size > 1)
      active.push_back(0);
    while (!active.empty())
      {
        const std::size_t n_active = active.size();
        std::vector<int>  slot(tree.size(), -1);
        for (std::size_t a = 0; a < n_active; ++a)
          slot[active[a]] = static_cast<int>(a);
        // The bounding box and the count of every active node's particles.
        std::vector<double> box(2 * dim * n_active, std::numeric_limits<double>::max());
        std::vector<double> count(n_active, 0.0);
        for (unsigned int i = begin; i < end; ++i)
          {
            const int a = slot[node_of[i - begin]];
            if (a < 0)
              continue;
            count[a] += 1.0;
            for (unsigned int d = 0; d < dim; ++d)
              {
                box[2 * dim * a + d]       = std::min(box[2 * dim * a + d], p.position[i][d]);
                box[2 * dim * a + dim + d] = std::min(box[2 * dim * a + dim + d], -p.position[i][d]);
              }
          }
        MPI_Allreduce(MPI_IN_PLACE, box.data(), box.size(), MPI_DOUBLE, MPI_MIN, communicator);
        MPI_Allreduce(MPI_IN_PLACE, count.data(), count.size(), MPI_DOUBLE, MPI_SUM, communicator);

        // The cut direction of every node: its box's longest side; the coordinates along it,
        // sorted.
        std::vector<unsigned int>        direction(n_active, 0);
        std::vector<std::vector<double>> coordinate(n_active);
        std::vector<double>              lo(n_active), hi(n_active), target(n_active);
        for (std::size_t a = 0; a < n_active; ++a)
          {
            double extent = -1.0;
            for (unsigned int d = 0; d < dim; ++d)
              {
                const double e = -box[2 * dim * a + dim + d] - box[2 * dim * a + d];
                if (e > extent)
                  {
                    extent       = e;
                    direction[a] = d;
                  }
              }
            lo[a]              = box[2 * dim * a + direction[a]];
            hi[a]              = -box[2 * dim * a + dim + direction[a]];
            const Node &node   = tree[active[a]];
            const unsigned int n_left = node.n_ranks / 2;
            target[a] = std::round(count[a] * n_left / node.n_ranks);
            if (count[a] < node.n_ranks)
              throw std::runtime_error(std::to_string(static_cast<long>(count[a])) + " particles for " +
                                       std::to_string(node.n_ranks) +
                                       " ranks (every rank needs particles: use fewer ranks)");
          }
        for (unsigned int i = begin; i < end; ++i)
          {
            const int a = slot[node_of[i - begin]];
            if (a >= 0)
              coordinate[a].push_back(p.position[i][direction[a]]);
          }
        for (auto &c : coordinate)
          std::sort(c.begin(), c.end());

        // Bisection on the cut c: the smallest c with count(x < c) >= target (counts summed
        // over the ranks), then the cut half way between the coordinates on either side of it.
        std::vector<double> left(lo), right(n_active), below(n_active);
        for (std::size_t a = 0; a < n_active; ++a)
          right[a] = std::nextafter(hi[a], std::numeric_limits<double>::max());
        for (unsigned int iteration = 0; iteration < 80; ++iteration)
          {
            std::vector<double> mid(n_active);
            for (std::size_t a = 0; a < n_active; ++a)
              {
                mid[a]   = 0.5 * (left[a] + right[a]);
                below[a] = std::lower_bound(coordinate[a].begin(), coordinate[a].end(), mid[a]) -
                           coordinate[a].begin();
              }
            MPI_Allreduce(MPI_IN_PLACE, below.data(), below.size(), MPI_DOUBLE, MPI_SUM, communicator);
            for (std::size_t a = 0; a < n_active; ++a)
              (below[a] >= target[a] ? right[a] : left[a]) = mid[a];
          }
        // The largest coordinate below the cut and the smallest at or above it.
        std::vector<double> gap(2 * n_active, std::numeric_limits<double>::max());
        for (std::size_t a = 0; a < n_active; ++a)
          {
            const auto &c  = coordinate[a];
            const auto  it = std::lower_bound(c.begin(), c.end(), right[a]);
            if (it != c.begin())
              gap[2 * a] = -*(it - 1);
            if (it != c.end())
              gap[2 * a + 1] = *it;
          }
        MPI_Allreduce(MPI_IN_PLACE, gap.data(), gap.size(), MPI_DOUBLE, MPI_MIN, communicator);

        std::vector<int> next;
        for (std::size_t a = 0; a < n_active; ++a)
          {
            const double below_cut = -gap[2 * a], above_cut = gap[2 * a + 1];
            const Node   node      = tree[active[a]];
            const unsigned int n_left = node.n_ranks / 2;
            if (!(below_cut < above_cut) || below_cut == -std::numeric_limits<double>::max() ||
                above_cut == std::numeric_limits<double>::max())
              throw std::runtime_error(std::to_string(static_cast<long>(count[a])) +
                                       " particles on one point (use fewer ranks)");
            tree[active[a]].direction = direction[a];
            tree[active[a]].cut       = 0.5 * (below_cut + above_cut);
            tree[active[a]].left      = static_cast<int>(tree.size());
            tree.push_back(Node{node.first_rank, n_left});
            tree[active[a]].right = static_cast<int>(tree.size());
            tree.push_back(Node{node.first_rank + n_left, node.n_ranks - n_left});
            if (n_left > 1)
              next.push_back(tree[active[a]].left);
            if (node.n_ranks - n_left > 1)
              next.push_back(tree[active[a]].right);
          }
        for (unsigned int i = begin; i < end; ++i)
          {
            const int node = node_of[i - begin];
            if (slot.size() > static_cast<std::size_t>(node) && slot[node] >= 0)
              node_of[i - begin] = p.position[i][tree[node].direction] < tree[node].cut ? tree[node].left :
                                                                                           tree[node].right;
          }
        active = next;
      }
  }

  template <int dim>
  unsigned int ParticleDistribution<dim>::owner(const Vector<dim> &x) const
  {
    int n = 0;
    while (tree[n].left >= 0)
      n = x[tree[n].direction] < tree[n].cut ? tree[n].left : tree[n].right;
    return tree[n].first_rank;
  }

  template <int dim>
  void ParticleDistribution<dim>::distribute(ParticleData<dim> &particles, std::vector<double> &extra,
                                             const unsigned int width)
  {
    AssertThrow(particles.size() == particles.n_real, dealii::ExcInternalError());
    // Every rank holds all particles: each brings its slice to the partition.
    const unsigned int n     = particles.n_real;
    const unsigned int begin = static_cast<unsigned int>((std::size_t(n) * rank) / size);
    const unsigned int end   = static_cast<unsigned int>((std::size_t(n) * (rank + 1)) / size);
    partition(particles, begin, end);
    std::vector<unsigned int> keep;
    for (unsigned int i = 0; i < n; ++i)
      if (owner(particles.position[i]) == rank)
        keep.push_back(i);
    ParticleData<dim>   mine;
    std::vector<double> row(record_width<dim>), extra_mine;
    for (const unsigned int i : keep)
      {
        pack(particles, i, row.data());
        append(mine, row.data());
        extra_mine.insert(extra_mine.end(), extra.begin() + std::size_t(width) * i,
                          extra.begin() + std::size_t(width) * (i + 1));
      }
    mine.n_real = mine.size();
    particles   = std::move(mine);
    extra.swap(extra_mine);
    send_list.assign(size, {});
    n_received = 0;
  }

  template <int dim>
  void ParticleDistribution<dim>::exchange(ParticleData<dim> &particles, std::vector<double> &extra,
                                           const unsigned int width,
                                           const std::vector<unsigned int> &destination)
  {
    const unsigned int row = record_width<dim> + width;
    std::vector<int>   counts(size, 0);
    std::vector<std::vector<unsigned int>> leaving(size);
    for (unsigned int i = 0; i < particles.n_real; ++i)
      if (destination[i] != rank)
        leaving[destination[i]].push_back(i);
    std::vector<double> send;
    for (unsigned int r = 0; r < size; ++r)
      {
        counts[r] = static_cast<int>(leaving[r].size() * row);
        for (const unsigned int i : leaving[r])
          {
            const std::size_t at = send.size();
            send.resize(at + row);
            pack(particles, i, send.data() + at);
            std::copy(extra.begin() + std::size_t(width) * i, extra.begin() + std::size_t(width) * (i + 1),
                      send.begin() + at + record_width<dim>);
          }
      }
    std::vector<int>          received_counts;
    const std::vector<double> received = all_to_all(communicator, send, counts, received_counts);

    // The staying particles in their order, then the arrivals (by source rank).
    std::vector<unsigned int> stay;
    for (unsigned int i = 0; i < particles.n_real; ++i)
      if (destination[i] == rank)
        stay.push_back(i);
    ParticleData<dim>   next;
    std::vector<double> next_extra, buffer(record_width<dim>);
    for (const unsigned int i : stay)
      {
        pack(particles, i, buffer.data());
        append(next, buffer.data());
        next_extra.insert(next_extra.end(), extra.begin() + std::size_t(width) * i,
                          extra.begin() + std::size_t(width) * (i + 1));
      }
    for (std::size_t at = 0; at < received.size(); at += row)
      {
        append(next, received.data() + at);
        next_extra.insert(next_extra.end(), received.begin() + at + record_width<dim>,
                          received.begin() + at + row);
      }
    next.n_real = next.size();
    stats.n_migrated += sum(double(received.size() / row));
    particles = std::move(next);
    extra.swap(next_extra);
  }

  template <int dim>
  void ParticleDistribution<dim>::migrate(ParticleData<dim> &particles, std::vector<double> &extra,
                                          const unsigned int width)
  {
    AssertThrow(particles.size() == particles.n_real, dealii::ExcInternalError());
    const double mean      = sum(double(particles.n_real)) / size;
    const double imbalance = max(double(particles.n_real)) / mean - 1.0;
    stats.largest_imbalance = std::max(stats.largest_imbalance, imbalance);
    if (imbalance > threshold)
      {
        partition(particles, 0, particles.n_real);
        ++stats.n_repartitions;
      }
    auto send_to_owners = [&]() {
      std::vector<unsigned int> destination(particles.n_real);
      for (unsigned int i = 0; i < particles.n_real; ++i)
        destination[i] = owner(particles.position[i]);
      exchange(particles, extra, width, destination);
    };
    send_to_owners();
    // A rank whose particles have all left its region (a small body crossing a cut): a new
    // partition of the present positions gives every rank its share again.
    if (any(particles.n_real == 0))
      {
        partition(particles, 0, particles.n_real);
        ++stats.n_repartitions;
        send_to_owners();
      }
  }

  template <int dim>
  double ParticleDistribution<dim>::distance_to_box(const Vector<dim> &x, const Vector<dim> &lo,
                                                    const Vector<dim> &hi) const
  {
    double d2 = 0.0;
    for (unsigned int d = 0; d < dim; ++d)
      {
        auto gap = [&](const double y) { return std::max({lo[d] - y, y - hi[d], 0.0}); };
        double g = gap(x[d]);
        if (period[d] > 0.0)
          g = std::min({g, gap(x[d] - period[d]), gap(x[d] + period[d])});
        d2 += g * g;
      }
    return std::sqrt(d2);
  }

  template <int dim>
  unsigned int ParticleDistribution<dim>::build_halo(ParticleData<dim> &particles, const double range)
  {
    const unsigned int n = particles.n_real;
    // Every rank's box: the bounding box of its particles.
    std::vector<double> box(2 * dim, std::numeric_limits<double>::max());
    for (unsigned int i = 0; i < n; ++i)
      for (unsigned int d = 0; d < dim; ++d)
        {
          box[d]       = std::min(box[d], particles.position[i][d]);
          box[dim + d] = std::min(box[dim + d], -particles.position[i][d]);
        }
    std::vector<double> boxes(2 * dim * size);
    MPI_Allgather(box.data(), 2 * dim, MPI_DOUBLE, boxes.data(), 2 * dim, MPI_DOUBLE, communicator);
    std::vector<Vector<dim>> lo(size), hi(size);
    for (unsigned int r = 0; r < size; ++r)
      for (unsigned int d = 0; d < dim; ++d)
        {
          lo[r][d] = boxes[2 * dim * r + d];
          hi[r][d] = -boxes[2 * dim * r + dim + d];
        }
    // The ranks whose boxes come within `range` of this one's (candidates for every particle).
    std::vector<unsigned int> near;
    for (unsigned int r = 0; r < size; ++r)
      {
        if (r == rank || n == 0 || lo[r][0] > hi[r][0])
          continue;
        // Box to box: the distance of the nearest points, per direction with the images.
        double d2 = 0.0;
        for (unsigned int d = 0; d < dim; ++d)
          {
            auto gap = [&](const double shift) {
              return std::max({lo[r][d] + shift - hi[rank][d], lo[rank][d] - hi[r][d] - shift, 0.0});
            };
            double g = gap(0.0);
            if (period[d] > 0.0)
              g = std::min({g, gap(period[d]), gap(-period[d])});
            d2 += g * g;
          }
        if (std::sqrt(d2) < range)
          near.push_back(r);
      }
    send_list.assign(size, {});
    for (unsigned int i = 0; i < n; ++i)
      for (const unsigned int r : near)
        if (distance_to_box(particles.position[i], lo[r], hi[r]) < range)
          send_list[r].push_back(i);
    std::vector<int> counts(size, 0);
    for (unsigned int r = 0; r < size; ++r)
      counts[r] = static_cast<int>(send_list[r].size());
    MPI_Alltoall(counts.data(), 1, MPI_INT, n_from.data(), 1, MPI_INT, communicator);
    ++stats.n_halo_builds;
    send_halo(particles);
    return n_received;
  }

  template <int dim>
  unsigned int ParticleDistribution<dim>::update_halo(ParticleData<dim> &particles)
  {
    send_halo(particles);
    return n_received;
  }

  template <int dim>
  void ParticleDistribution<dim>::send_halo(ParticleData<dim> &particles)
  {
    AssertThrow(particles.size() == particles.n_real, dealii::ExcInternalError());
    constexpr unsigned int w = record_width<dim>;
    std::vector<int>       counts(size), send_offset(size, 0), receive_counts(size), receive_offset(size, 0);
    std::size_t            n_send = 0, n_receive = 0;
    for (unsigned int r = 0; r < size; ++r)
      {
        send_offset[r]    = static_cast<int>(n_send * w);
        receive_offset[r] = static_cast<int>(n_receive * w);
        counts[r]         = static_cast<int>(send_list[r].size() * w);
        receive_counts[r] = n_from[r] * static_cast<int>(w);
        n_send += send_list[r].size();
        n_receive += n_from[r];
      }
    send_buffer.resize(n_send * w);
    std::size_t at = 0;
    for (unsigned int r = 0; r < size; ++r)
      for (const unsigned int i : send_list[r])
        {
          pack(particles, i, send_buffer.data() + at);
          at += w;
        }
    receive_buffer.resize(n_receive * w);
    MPI_Alltoallv(send_buffer.data(), counts.data(), send_offset.data(), MPI_DOUBLE,
                  receive_buffer.data(), receive_counts.data(), receive_offset.data(), MPI_DOUBLE,
                  communicator);
    for (std::size_t k = 0; k < n_receive; ++k)
      append(particles, receive_buffer.data() + k * w);
    n_received       = static_cast<unsigned int>(n_receive);
    stats.halo_bytes = double(n_send * w * sizeof(double));
    ++stats.n_halo_updates;
  }

  template <int dim>
  ParticleData<dim> ParticleDistribution<dim>::gather(const ParticleData<dim> &particles,
                                                      const std::vector<double> &extra,
                                                      const unsigned int width,
                                                      std::vector<double> &extra_out) const
  {
    const unsigned int  row = record_width<dim> + width;
    std::vector<double> send(std::size_t(particles.n_real) * row);
    for (unsigned int i = 0; i < particles.n_real; ++i)
      {
        pack(particles, i, send.data() + std::size_t(i) * row);
        std::copy(extra.begin() + std::size_t(width) * i, extra.begin() + std::size_t(width) * (i + 1),
                  send.begin() + std::size_t(i) * row + record_width<dim>);
      }
    const int        count = static_cast<int>(send.size());
    std::vector<int> counts(size), offsets(size, 0);
    MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, communicator);
    for (unsigned int r = 1; r < size; ++r)
      offsets[r] = offsets[r - 1] + counts[r - 1];
    std::vector<double> all(offsets[size - 1] + counts[size - 1]);
    MPI_Allgatherv(send.data(), count, MPI_DOUBLE, all.data(), counts.data(), offsets.data(),
                   MPI_DOUBLE, communicator);
    const std::size_t         n = all.size() / row;
    std::vector<unsigned int> order(n);
    std::iota(order.begin(), order.end(), 0u);
    const unsigned int id_at = 2 * dim + 15; // pack(): position and velocity, 15 values, the id
    std::sort(order.begin(), order.end(),
              [&](unsigned int a, unsigned int b) { return all[a * row + id_at] < all[b * row + id_at]; });
    ParticleData<dim> out;
    extra_out.clear();
    extra_out.reserve(n * width);
    for (const unsigned int k : order)
      {
        append(out, all.data() + std::size_t(k) * row);
        extra_out.insert(extra_out.end(), all.begin() + std::size_t(k) * row + record_width<dim>,
                         all.begin() + std::size_t(k + 1) * row);
      }
    out.n_real = out.size();
    return out;
  }

  template <int dim>
  void ParticleDistribution<dim>::sum(std::vector<base::ExactSum> &x) const
  {
    constexpr unsigned int n = base::ExactSum::n_digits;
    std::vector<long long> digits(n * x.size());
    std::vector<double>    special(x.size());
    for (std::size_t k = 0; k < x.size(); ++k)
      {
        const auto &d = x[k].digits();
        std::copy(d.begin(), d.end(), digits.begin() + k * n);
        special[k] = x[k].non_finite_part();
      }
    MPI_Allreduce(MPI_IN_PLACE, digits.data(), digits.size(), MPI_LONG_LONG, MPI_SUM, communicator);
    MPI_Allreduce(MPI_IN_PLACE, special.data(), special.size(), MPI_DOUBLE, MPI_SUM, communicator);
    for (std::size_t k = 0; k < x.size(); ++k)
      {
        auto &d = x[k].digits();
        std::copy(digits.begin() + k * n, digits.begin() + (k + 1) * n, d.begin());
        x[k].non_finite_part() = special[k];
        x[k].normalize();
      }
  }

  namespace
  {
    template <typename T>
    T all_reduce(const T x, const MPI_Datatype type, const MPI_Op op, MPI_Comm comm)
    {
      T y = x;
      MPI_Allreduce(MPI_IN_PLACE, &y, 1, type, op, comm);
      return y;
    }
  } // namespace

  template <int dim>
  double ParticleDistribution<dim>::sum(const double x) const
  {
    return all_reduce(x, MPI_DOUBLE, MPI_SUM, communicator);
  }

  template <int dim>
  void ParticleDistribution<dim>::sum(std::vector<double> &x) const
  {
    if (!x.empty())
      MPI_Allreduce(MPI_IN_PLACE, x.data(), x.size(), MPI_DOUBLE, MPI_SUM, communicator);
  }

  template <int dim>
  double ParticleDistribution<dim>::max(const double x) const
  {
    return all_reduce(x, MPI_DOUBLE, MPI_MAX, communicator);
  }

  template <int dim>
  double ParticleDistribution<dim>::min(const double x) const
  {
    return all_reduce(x, MPI_DOUBLE, MPI_MIN, communicator);
  }

  template <int dim>
  unsigned int ParticleDistribution<dim>::max(const unsigned int x) const
  {
    return all_reduce(x, MPI_UNSIGNED, MPI_MAX, communicator);
  }

  template <int dim>
  bool ParticleDistribution<dim>::any(const bool x) const
  {
    int y = x ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &y, 1, MPI_INT, MPI_MAX, communicator);
    return y != 0;
  }

  template <int dim>
  std::string ParticleDistribution<dim>::broadcast(const std::string &text, const unsigned int from) const
  {
    int length = static_cast<int>(text.size());
    MPI_Bcast(&length, 1, MPI_INT, from, communicator);
    std::string out = rank == from ? text : std::string(length, ' ');
    MPI_Bcast(out.data(), length, MPI_CHAR, from, communicator);
    return out;
  }

  template <int dim>
  std::string ParticleDistribution<dim>::first(const std::string &x, const bool have) const
  {
    unsigned int from = have ? rank : size;
    MPI_Allreduce(MPI_IN_PLACE, &from, 1, MPI_UNSIGNED, MPI_MIN, communicator);
    return from == size ? std::string() : broadcast(x, from);
  }

  template class ParticleDistribution<1>;
  template class ParticleDistribution<2>;
  template class ParticleDistribution<3>;
} // namespace sphfem::sph
