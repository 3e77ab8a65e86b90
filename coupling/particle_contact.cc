#include <coupling/particle_contact.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace sphfem::coupling
{
  namespace
  {
    /// A particle's contact radius: half the side of its area in the plane of the particles,
    /// at its density or, where `reference_density` (per material) is given, at no less than
    /// its material's reference density.
    double radius(const sph::ParticleData<2> &p, const unsigned int i, const bool axisymmetric,
                  const std::vector<double> &reference_density = {})
    {
      const double rho  = reference_density.empty() ? p.density[i] :
                                                      std::max(p.density[i], reference_density[p.material[i]]);
      const double area = axisymmetric ? p.mass[i] / (rho * std::max(std::abs(p.position[i][0]), 1e-300)) :
                                         p.mass[i] / rho;
      return 0.5 * std::sqrt(area);
    }

    const fem::contact::Node *find_node(const std::vector<fem::contact::Node> &nodes, const unsigned long id)
    {
      const auto it = std::lower_bound(nodes.begin(), nodes.end(), id,
                                       [](const fem::contact::Node &n, const unsigned long i) { return n.id < i; });
      return it != nodes.end() && it->id == id ? &*it : nullptr;
    }

    /// A segment's ends, unit tangent and outward normal, length.
    struct Face
    {
      const fem::contact::Node *a = nullptr, *b = nullptr;
      double                    tx = 0.0, ty = 0.0, nx = 0.0, ny = 0.0, length = 0.0;
    };
    bool face_of(const std::vector<fem::contact::Node> &nodes, const fem::contact::Segment &s, Face &f)
    {
      f.a = find_node(nodes, s.ends[0]);
      f.b = find_node(nodes, s.ends[1]);
      if (!f.a || !f.b)
        return false;
      const double tx = f.b->x[0] - f.a->x[0], ty = f.b->x[1] - f.a->x[1];
      f.length = std::sqrt(tx * tx + ty * ty);
      if (!(f.length > 0.0))
        return false;
      f.tx = tx / f.length;
      f.ty = ty / f.length;
      f.nx = f.ty;
      f.ny = -f.tx;
      return true;
    }
  } // namespace

  unsigned int tie_particles(const std::vector<fem::contact::Node> &nodes, const std::vector<fem::contact::Segment> &segments,
                             const sph::ParticleData<2> &particles, const bool axisymmetric,
                             const std::vector<unsigned int> &fresh, std::map<unsigned int, Tie> &ties,
                             const std::vector<unsigned int> &body_of_segment)
  {
    if (fresh.empty() || segments.empty())
      return 0;
    std::map<unsigned int, unsigned int> index; // id -> particle
    for (unsigned int i = 0; i < particles.n_real; ++i)
      index.emplace(particles.id[i], i);
    std::vector<Face> faces(segments.size());
    std::vector<char> valid(segments.size());
    for (std::size_t k = 0; k < segments.size(); ++k)
      valid[k] = face_of(nodes, segments[k], faces[k]);
    unsigned int n_made = 0;
    for (const unsigned int id : fresh)
      {
        const auto it = index.find(id);
        if (it == index.end())
          continue;
        const unsigned int i = it->second;
        const double       r = radius(particles, i, axisymmetric);
        double             best = 0.5 * r;
        std::size_t        chosen = segments.size();
        double             chosen_xi = 0.0;
        for (std::size_t k = 0; k < segments.size(); ++k)
          {
            const unsigned int b = segments[k].body;
            if (!valid[k] || (body_of_segment.empty() ? b : body_of_segment[b]) != particles.body[i])
              continue;
            const Face & f  = faces[k];
            const double dx = particles.position[i][0] - f.a->x[0], dy = particles.position[i][1] - f.a->x[1];
            const double xi = (dx * f.tx + dy * f.ty) / f.length;
            if (xi < 0.0 || xi > 1.0)
              continue;
            const double off = std::abs(dx * f.nx + dy * f.ny - r);
            if (off < best)
              {
                best      = off;
                chosen    = k;
                chosen_xi = xi;
              }
          }
        if (chosen == segments.size())
          continue;
        ties[id] = Tie{segments[chosen].cell, segments[chosen].edge, chosen_xi};
        ++n_made;
      }
    return n_made;
  }

  ParticleContact particle_contact(const std::vector<fem::contact::Node> &   mesh_nodes,
                                   const std::vector<fem::contact::Segment> &segments,
                                   const sph::ParticleData<2> &particles, const bool axisymmetric,
                                   const fem::contact::Parameters &parameters, const double dt,
                                   const std::map<unsigned int, double> &allowance,
                                   std::map<unsigned int, Tie> *ties,
                                   const std::vector<double> &reference_density)
  {
    ParticleContact out;
    const unsigned int n = particles.n_real;
    out.particle_force.assign(n, sph::Vector<2>());
    if (n == 0)
      return out;
    if (segments.empty())
      {
        if (ties)
          {
            out.n_ties_broken = ties->size();
            ties->clear();
          }
        return out;
      }
    // The tied particles: a spring to their bond points (they are no slaves of the contact).
    std::vector<char>                                   tied(n, 0);
    std::map<unsigned long, dealii::Tensor<1, 2>>       tie_reaction; // vertex id -> force
    if (ties && !ties->empty())
      {
        const double k_factor = parameters.stiffness_factor / (parameters.initial_dt * parameters.initial_dt);
        std::vector<unsigned int> by_id(n);
        std::iota(by_id.begin(), by_id.end(), 0u);
        std::sort(by_id.begin(), by_id.end(),
                  [&](const unsigned int a, const unsigned int b) { return particles.id[a] < particles.id[b]; });
        for (const unsigned int i : by_id)
          {
            const auto t = ties->find(particles.id[i]);
            if (t == ties->end())
              continue;
            const auto seg = std::lower_bound(segments.begin(), segments.end(), std::make_pair(t->second.cell, t->second.edge),
                                              [](const fem::contact::Segment &s, const std::pair<unsigned long, unsigned long> &key) {
                                                return s.cell < key.first || (s.cell == key.first && s.edge < key.second);
                                              });
            Face f;
            bool holds = !particles.failed[i] && seg != segments.end() && seg->cell == t->second.cell &&
                         seg->edge == t->second.edge && face_of(mesh_nodes, *seg, f);
            const double r = radius(particles, i, axisymmetric, reference_density), xi = t->second.xi;
            double       dx = 0.0, dy = 0.0;
            if (holds)
              {
                dx = f.a->x[0] + xi * f.length * f.tx + r * f.nx - particles.position[i][0];
                dy = f.a->x[1] + xi * f.length * f.ty + r * f.ny - particles.position[i][1];
                holds = dx * dx + dy * dy <= r * r;
              }
            if (!holds)
              {
                ties->erase(t);
                ++out.n_ties_broken;
                continue;
              }
            const double m_master = (1.0 - xi) * f.a->mass + xi * f.b->mass, m_slave = particles.mass[i];
            if (!(m_master > 0.0 && m_slave > 0.0))
              continue;
            const double k = k_factor * m_slave * m_master / (m_slave + m_master);
            const dealii::Tensor<1, 2> force({k * dx, k * dy});
            out.particle_force[i] += sph::Vector<2>({force[0], force[1]});
            tie_reaction[f.a->id] -= (1.0 - xi) * force;
            tie_reaction[f.b->id] -= xi * force;
            tied[i] = 1;
            ++out.n_tied;
          }
      }
    // Only the segments a particle can reach take part (the search's result is the same: a
    // particle touches a segment only within half its thickness plus the particle's radius,
    // and of several the same one acts): those whose box, grown so, meets the particles' box.
    double            x_lo = 1e300, x_hi = -1e300, y_lo = 1e300, y_hi = -1e300, max_radius = 0.0;
    for (unsigned int i = 0; i < n; ++i)
      if (!tied[i])
        {
          x_lo       = std::min(x_lo, particles.position[i][0]);
          x_hi       = std::max(x_hi, particles.position[i][0]);
          y_lo       = std::min(y_lo, particles.position[i][1]);
          y_hi       = std::max(y_hi, particles.position[i][1]);
          max_radius = std::max(max_radius, radius(particles, i, axisymmetric, reference_density));
        }
    std::vector<fem::contact::Segment> near;
    std::vector<unsigned long>         near_ids; // the ends of the segments kept
    for (const auto &s : segments)
      {
        const fem::contact::Node *a = find_node(mesh_nodes, s.ends[0]), *b = find_node(mesh_nodes, s.ends[1]);
        if (!a || !b)
          continue;
        const double grow = 0.5 * s.thickness + max_radius;
        if (std::min(a->x[0], b->x[0]) - grow > x_hi || std::max(a->x[0], b->x[0]) + grow < x_lo ||
            std::min(a->x[1], b->x[1]) - grow > y_hi || std::max(a->x[1], b->x[1]) + grow < y_lo)
          continue;
        near.push_back(s);
        near_ids.push_back(a->id);
        near_ids.push_back(b->id);
      }
    std::sort(near_ids.begin(), near_ids.end());
    near_ids.erase(std::unique(near_ids.begin(), near_ids.end()), near_ids.end());
    // Their ends (not slaves), then the particles in id order, with ids above every vertex id.
    const unsigned long offset = mesh_nodes.empty() ? 0ul : mesh_nodes.back().id + 1;
    std::vector<fem::contact::Node> nodes;
    nodes.reserve(near_ids.size() + n);
    for (const unsigned long id : near_ids)
      {
        nodes.push_back(*find_node(mesh_nodes, id));
        nodes.back().slave = false;
      }
    const std::size_t n_mesh = nodes.size();
    std::vector<unsigned int> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(),
              [&](const unsigned int a, const unsigned int b) { return particles.id[a] < particles.id[b]; });
    std::vector<double> last(nodes.size(), -1.0);
    for (const unsigned int i : order)
      {
        fem::contact::Node node;
        node.id     = offset + particles.id[i];
        node.body   = particles.body[i];
        node.x      = {{particles.position[i][0], particles.position[i][1]}};
        node.v      = {{particles.velocity[i][0], particles.velocity[i][1]}};
        node.mass   = particles.mass[i];
        node.radius = radius(particles, i, axisymmetric, reference_density);
        node.slave  = !tied[i];
        nodes.push_back(node);
        const auto it = allowance.find(particles.id[i]);
        last.push_back(it == allowance.end() ? -1.0 : it->second);
      }
    const auto result = fem::contact::node_to_segment(nodes, near, parameters, dt, last);
    out.n_contacts      = result.n_contacts;
    out.max_penetration = result.max_penetration;
    std::size_t next = 0; // the next of the kept ends, in id order as mesh_nodes
    for (std::size_t k = 0; k < mesh_nodes.size(); ++k)
      {
        dealii::Tensor<1, 2> f;
        if (next < n_mesh && nodes[next].id == mesh_nodes[k].id)
          {
            f = dealii::Tensor<1, 2>({result.force[next][0], result.force[next][1]});
            ++next;
          }
        if (const auto t = tie_reaction.find(mesh_nodes[k].id); t != tie_reaction.end())
          f += t->second;
        if (f[0] != 0.0 || f[1] != 0.0)
          out.node_force.emplace_back(mesh_nodes[k].id, f);
      }
    for (unsigned int j = 0; j < n; ++j)
      {
        const std::size_t  k = n_mesh + j;
        const unsigned int i = order[j];
        out.particle_force[i][0] += result.force[k][0];
        out.particle_force[i][1] += result.force[k][1];
        if (result.allowance[k] >= 0.0)
          out.allowance.emplace(particles.id[i], result.allowance[k]);
      }
    return out;
  }
} // namespace sphfem::coupling
