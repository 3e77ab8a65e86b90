#include <base/parallel.h>

#include <fem/contact.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace sphfem::fem::contact
{
  namespace
  {
    /// The node with id `id` in the sorted `nodes`; nodes.size() if it is not among them (a
    /// cell's interior node: no slave may take its index, else the next node in id order would
    /// be taken for a corner of the cell and never touch the segment).
    unsigned int find(const std::vector<Node> &nodes, const unsigned long id)
    {
      const auto it = std::lower_bound(nodes.begin(), nodes.end(), id,
                                       [](const Node &n, const unsigned long i) { return n.id < i; });
      return it != nodes.end() && it->id == id ? static_cast<unsigned int>(it - nodes.begin()) :
                                                 static_cast<unsigned int>(nodes.size());
    }

    /// How far past its ends (in segment lengths) a segment still takes a node.
    constexpr double end_tolerance = 1e-6;

  } // namespace

  Result node_to_segment(const std::vector<Node> &nodes, const std::vector<Segment> &segments,
                         const Parameters &p, const double dt, const std::vector<double> &allowance)
  {
    Result result;
    result.force.assign(nodes.size(), {{0.0, 0.0}});
    result.allowance.assign(nodes.size(), -1.0);
    if (segments.empty() || nodes.empty())
      return result;

    // The segments' ends and the cell's other nodes as indices into `nodes`.
    struct Seg
    {
      unsigned int a, b, c, d;
    };
    std::vector<Seg> seg(segments.size());
    double           h = 0.0, max_radius = 0.0;
    for (const auto &n : nodes)
      max_radius = std::max(max_radius, n.radius);
    for (unsigned int k = 0; k < segments.size(); ++k)
      {
        const auto &s = segments[k];
        seg[k]        = {find(nodes, s.ends[0]), find(nodes, s.ends[1]), find(nodes, s.others[0]),
                  find(nodes, s.others[1])};
        if (seg[k].a >= nodes.size() || seg[k].b >= nodes.size())
          throw std::runtime_error("contact: a segment's end is not among the nodes");
        const auto &xa = nodes[seg[k].a].x, &xb = nodes[seg[k].b].x;
        h += std::hypot(xb[0] - xa[0], xb[1] - xa[1]);
      }
    h = 2.0 * h / segments.size();
    if (!(h > 0.0))
      return result;

    // A bucket grid of cell size twice the mean segment length: each segment in the buckets
    // its box (grown by half its thickness) touches (a long one in several, at most 64 a
    // direction), stored by bucket (a dense array over the segments' range, each bucket's
    // segments in their order). Where that range would need too many buckets (a node flung
    // far), the buckets grow: a bucket then holds more candidates, and the result is the same,
    // since a segment that can touch a node always lists in the node's bucket.
    struct Range
    {
      long x0, x1, y0, y1;
    };
    std::vector<Range>  range(segments.size());
    std::vector<double> grow(segments.size());
    std::vector<char>   listed(segments.size(), 0);
    const double        inv_h = 1.0 / h;
    for (unsigned int k = 0; k < segments.size(); ++k)
      {
        const auto & xa = nodes[seg[k].a].x, &xb = nodes[seg[k].b].x;
        grow[k] = 0.5 * segments[k].thickness + max_radius;
        const long x0 = std::floor((std::min(xa[0], xb[0]) - grow[k]) * inv_h);
        const long x1 = std::floor((std::max(xa[0], xb[0]) + grow[k]) * inv_h);
        const long y0 = std::floor((std::min(xa[1], xb[1]) - grow[k]) * inv_h);
        const long y1 = std::floor((std::max(xa[1], xb[1]) + grow[k]) * inv_h);
        // a segment hundreds of elements long is a wreck, not a surface
        listed[k] = x1 - x0 <= 64 && y1 - y0 <= 64;
      }
    double       bucket = h;
    long         gx0 = 0, gy0 = 0, n_x = 0, n_y = 0;
    const double max_buckets = std::max(1.0 * (1 << 20), 16.0 * segments.size());
    for (;;)
      {
        const double inv_b = 1.0 / bucket;
        long         lx = std::numeric_limits<long>::max(), ly = lx, ux = std::numeric_limits<long>::min(), uy = ux;
        for (unsigned int k = 0; k < segments.size(); ++k)
          if (listed[k])
            {
              const auto &xa = nodes[seg[k].a].x, &xb = nodes[seg[k].b].x;
              range[k]       = {static_cast<long>(std::floor((std::min(xa[0], xb[0]) - grow[k]) * inv_b)),
                          static_cast<long>(std::floor((std::max(xa[0], xb[0]) + grow[k]) * inv_b)),
                          static_cast<long>(std::floor((std::min(xa[1], xb[1]) - grow[k]) * inv_b)),
                          static_cast<long>(std::floor((std::max(xa[1], xb[1]) + grow[k]) * inv_b))};
              lx = std::min(lx, range[k].x0);
              ux = std::max(ux, range[k].x1);
              ly = std::min(ly, range[k].y0);
              uy = std::max(uy, range[k].y1);
            }
        if (lx > ux)
          return result; // no segment is a surface
        gx0 = lx;
        gy0 = ly;
        n_x = ux - lx + 1;
        n_y = uy - ly + 1;
        if (double(n_x) * double(n_y) <= max_buckets)
          break;
        bucket *= 2.0;
      }
    std::vector<unsigned int> start(n_x * n_y + 1, 0), entry;
    for (unsigned int k = 0; k < segments.size(); ++k)
      if (listed[k])
        for (long ix = range[k].x0; ix <= range[k].x1; ++ix)
          for (long iy = range[k].y0; iy <= range[k].y1; ++iy)
            ++start[(ix - gx0) * n_y + (iy - gy0) + 1];
    for (std::size_t b = 1; b < start.size(); ++b)
      start[b] += start[b - 1];
    entry.resize(start.back());
    {
      std::vector<unsigned int> fill(start.begin(), start.end() - 1);
      for (unsigned int k = 0; k < segments.size(); ++k)
        if (listed[k])
          for (long ix = range[k].x0; ix <= range[k].x1; ++ix)
            for (long iy = range[k].y0; iy <= range[k].y1; ++iy)
              entry[fill[(ix - gx0) * n_y + (iy - gy0)]++] = k;
    }

    // Each slave's nearest penetrated segment, on threads (a search per node), then the
    // forces in node order.
    struct Hit
    {
      unsigned int segment = std::numeric_limits<unsigned int>::max();
      double       gap = 0.0, xi = 0.0;
    };
    std::vector<Hit> hits(nodes.size());
    const double     inv_bucket = 1.0 / bucket;
    base::parallel_for(nodes.size(), [&](const std::size_t s) {
      if (!nodes[s].slave)
        return;
      const auto &xs = nodes[s].x;
      const double bx = std::floor(xs[0] * inv_bucket) - gx0, by = std::floor(xs[1] * inv_bucket) - gy0;
      if (!(bx >= 0.0 && bx < n_x && by >= 0.0 && by < n_y))
        return;
      const std::size_t b    = static_cast<std::size_t>(bx) * n_y + static_cast<std::size_t>(by);
      Hit &             best = hits[s];
      for (unsigned int j = start[b]; j < start[b + 1]; ++j)
        {
          const unsigned int k = entry[j];
          const Seg &        q = seg[k];
          if (s == q.a || s == q.b || s == q.c || s == q.d)
            continue;
          const auto & xa = nodes[q.a].x, &xb = nodes[q.b].x;
          const double tx = xb[0] - xa[0], ty = xb[1] - xa[1];
          const double len2 = tx * tx + ty * ty;
          if (!(len2 > 0.0))
            continue;
          const double dx = xs[0] - xa[0], dy = xs[1] - xa[1];
          // A node on a segment's end (a shared corner) belongs to both segments: a node
          // between two must not fall through their ends by round-off.
          const double xi = std::clamp((dx * tx + dy * ty) / len2, -end_tolerance, 1.0 + end_tolerance);
          if (xi <= -end_tolerance || xi >= 1.0 + end_tolerance)
            continue;
          const double gap = (dx * ty - dy * tx) / std::sqrt(len2) - nodes[s].radius;
          if (gap >= 0.0 || gap <= -0.5 * segments[k].thickness)
            continue;
          if (best.segment == std::numeric_limits<unsigned int>::max() || -gap < -best.gap)
            best = {k, gap, xi};
        }
    }, 256);

    const double k_factor = p.stiffness_factor / (p.initial_dt * p.initial_dt);
    for (unsigned int s = 0; s < nodes.size(); ++s)
      {
        const unsigned int best     = hits[s].segment;
        const double       best_gap = hits[s].gap, best_xi = hits[s].xi;
        if (best == std::numeric_limits<unsigned int>::max())
          continue;
        const Seg &  q  = seg[best];
        const auto & na = nodes[q.a], &nb = nodes[q.b];
        const double tx = nb.x[0] - na.x[0], ty = nb.x[1] - na.x[1];
        const double len = std::sqrt(tx * tx + ty * ty);
        const double nx = ty / len, ny = -tx / len;
        const double wb = std::clamp(best_xi, 0.0, 1.0), wa = 1.0 - wb;
        const double m_master = wa * na.mass + wb * nb.mass;
        const double m_slave  = nodes[s].mass;
        if (!(m_master > 0.0 && m_slave > 0.0))
          continue;
        const double m_reduced = m_slave * m_master / (m_slave + m_master);
        // The allowance: what the approach of one step does not explain is ignored.
        const double depth = -best_gap;
        double       a     = s < allowance.size() ? allowance[s] : -1.0;
        if (a < 0.0)
          {
            const double v_n = (nodes[s].v[0] - wa * na.v[0] - wb * nb.v[0]) * nx +
                               (nodes[s].v[1] - wa * na.v[1] - wb * nb.v[1]) * ny;
            a = std::max(0.0, depth - std::abs(v_n) * dt);
          }
        else
          a = std::min(a, depth);
        result.allowance[s] = a;
        const double f_n    = k_factor * m_reduced * (depth - a);
        if (!(f_n > 0.0))
          continue;
        double       fx = f_n * nx, fy = f_n * ny;
        if (p.friction > 0.0 && dt > 0.0)
          {
            const double ux = tx / len, uy = ty / len;
            const double v_t = (nodes[s].v[0] - wa * na.v[0] - wb * nb.v[0]) * ux +
                               (nodes[s].v[1] - wa * na.v[1] - wb * nb.v[1]) * uy;
            const double f_t = std::min(p.friction * f_n, m_reduced * std::abs(v_t) / dt);
            const double sign = v_t > 0.0 ? -1.0 : 1.0;
            fx += sign * f_t * ux;
            fy += sign * f_t * uy;
          }
        result.force[s][0] += fx;
        result.force[s][1] += fy;
        result.force[q.a][0] -= wa * fx;
        result.force[q.a][1] -= wa * fy;
        result.force[q.b][0] -= wb * fx;
        result.force[q.b][1] -= wb * fy;
        ++result.n_contacts;
        result.max_penetration = std::max(result.max_penetration, -best_gap);
      }
    return result;
  }
} // namespace sphfem::fem::contact
