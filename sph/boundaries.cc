#include <sph/boundaries.h>

#include <cmath>
#include <stdexcept>

namespace sphfem::sph
{
  BoundaryType boundary_type_from_string(const std::string &name)
  {
    if (name == "free")
      return BoundaryType::free;
    if (name == "wall")
      return BoundaryType::wall;
    if (name == "periodic")
      return BoundaryType::periodic;
    if (name == "axis")
      return BoundaryType::axis;
    if (name == "clamped")
      return BoundaryType::clamped;
    if (name == "symmetry")
      return BoundaryType::symmetry;
    throw std::invalid_argument("unknown boundary type '" + name + "'");
  }

  template <int dim>
  Periodicity<dim> Domain<dim>::periodicity() const
  {
    Periodicity<dim> p;
    for (unsigned int d = 0; d < dim; ++d)
      {
        p.lower[d] = lower[d];
        if (type[d][0] == BoundaryType::periodic)
          {
            p.period[d]         = upper[d] - lower[d];
            p.inverse_period[d] = 1.0 / p.period[d];
          }
      }
    return p;
  }

  template <int dim>
  bool Domain<dim>::has_walls() const
  {
    for (unsigned int d = 0; d < dim; ++d)
      for (unsigned int s = 0; s < 2; ++s)
        if (is_mirror(type[d][s]))
          return true;
    return false;
  }

  template <int dim>
  unsigned int WallGhosts<dim>::create(ParticleData<dim> &particles, const double range,
                                       const unsigned int n_sources)
  {
    ghost_images.clear();
    if (!domain.has_walls())
      return 0;
    const unsigned int n = n_sources > 0 ? n_sources : particles.n_real;
    for (unsigned int i = 0; i < n; ++i)
      {
        // Walls within range of this particle: at most one per direction.
        std::array<int, dim> side;
        unsigned int         near_mask = 0;
        for (unsigned int d = 0; d < dim; ++d)
          {
            side[d]         = -1;
            const double xd = particles.position[i][d];
            if (is_mirror(domain.type[d][0]) && xd - domain.lower[d] < range)
              side[d] = 0;
            else if (is_mirror(domain.type[d][1]) && domain.upper[d] - xd < range)
              side[d] = 1;
            if (side[d] >= 0)
              near_mask |= 1u << d;
          }
        // One image for every non-empty subset of those walls (faces, edges, corners).
        for (unsigned int mask = near_mask; mask != 0; mask = (mask - 1) & near_mask)
          {
            unsigned int upper_mask = 0;
            bool         clamped    = false;
            for (unsigned int d = 0; d < dim; ++d)
              if (mask & (1u << d))
                {
                  upper_mask |= static_cast<unsigned int>(side[d]) << d;
                  clamped = clamped || domain.type[d][side[d]] == BoundaryType::clamped;
                }
            // Images across symmetry faces alone (the r-z axis, symmetry planes) are the
            // model's other part, not a wall: their forces are not the wall force.
            bool axis_only = true;
            for (unsigned int d = 0; d < dim; ++d)
              if (mask & (1u << d))
                axis_only = axis_only && (domain.type[d][side[d]] == BoundaryType::axis ||
                                          domain.type[d][side[d]] == BoundaryType::symmetry);
            ghost_images.push_back({i, mask, axis_only, clamped, upper_mask});
          }
      }
    return refresh(particles);
  }

  template <int dim>
  unsigned int WallGhosts<dim>::refresh(ParticleData<dim> &particles) const
  {
    for (const GhostImage &image : ghost_images)
      {
        const unsigned int i = image.source;
        const unsigned int g = particles.add_copy(i);
        for (unsigned int d = 0; d < dim; ++d)
          if (image.mirror_mask & (1u << d))
            {
              const double wall = (image.upper_mask & (1u << d)) ? domain.upper[d] : domain.lower[d];
              particles.position[g][d] = 2.0 * wall - particles.position[g][d];
              particles.velocity[g][d] = -particles.velocity[g][d];
            }
        if (image.clamped)
          {
            // No slip: the whole velocity reversed; the stress is continued evenly.
            particles.velocity[g] = -particles.velocity[i];
          }
        else if constexpr (dim >= 2)
          {
            // S' = M S M: a mirror in one of a, b flips S_ab; in both, it keeps it.
            materials::Deviator &s = particles.deviator[g];
            if (mirror_flips(image.mirror_mask, 0, 1))
              s.xy = -s.xy;
            if constexpr (dim == 3)
              {
                if (mirror_flips(image.mirror_mask, 0, 2))
                  s.xz = -s.xz;
                if (mirror_flips(image.mirror_mask, 1, 2))
                  s.yz = -s.yz;
              }
          }
      }
    return static_cast<unsigned int>(ghost_images.size());
  }

  template <int dim>
  Vector<dim> WallGhosts<dim>::mirror(const Vector<dim> &v, const unsigned int mask)
  {
    Vector<dim> m = v;
    for (unsigned int d = 0; d < dim; ++d)
      if (mask & (1u << d))
        m[d] = -m[d];
    return m;
  }

  template <int dim>
  Matrix<dim> WallGhosts<dim>::mirror(const Matrix<dim> &a, const unsigned int mask)
  {
    Matrix<dim> m = a;
    for (unsigned int r = 0; r < dim; ++r)
      for (unsigned int c = 0; c < dim; ++c)
        if (((mask >> r) ^ (mask >> c)) & 1u)
          m[r][c] = -m[r][c];
    return m;
  }

  template <int dim>
  Matrix<dim> WallGhosts<dim>::mirror_velocity_gradient(const Matrix<dim> &a, const GhostImage &image)
  {
    if (!image.clamped)
      return mirror(a, image.mirror_mask);
    Matrix<dim> m = -a;
    for (unsigned int c = 0; c < dim; ++c)
      if (image.mirror_mask & (1u << c))
        for (unsigned int r = 0; r < dim; ++r)
          m[r][c] = -m[r][c];
    return m;
  }

  template <int dim>
  std::vector<base::ExactSum> WallGhosts<dim>::enforce(ParticleData<dim> &particles) const
  {
    std::vector<base::ExactSum> momentum(dim);
    for (unsigned int i = 0; i < particles.n_real; ++i)
      for (unsigned int d = 0; d < dim; ++d)
        {
          double &     x     = particles.position[i][d];
          double &     v     = particles.velocity[i][d];
          const double v_old = v;
          if (is_mirror(domain.type[d][0]) && x < domain.lower[d])
            {
              x = 2.0 * domain.lower[d] - x;
              v = std::abs(v);
            }
          else if (is_mirror(domain.type[d][1]) && x > domain.upper[d])
            {
              x = 2.0 * domain.upper[d] - x;
              v = -std::abs(v);
            }
          momentum[d] += particles.mass[i] * (v - v_old);
        }
    return momentum;
  }

  template <int dim>
  void WallGhosts<dim>::wrap(ParticleData<dim> &particles) const
  {
    for (unsigned int d = 0; d < dim; ++d)
      if (domain.type[d][0] == BoundaryType::periodic)
        {
          const double L = domain.upper[d] - domain.lower[d];
          for (unsigned int i = 0; i < particles.n_real; ++i)
            {
              double &x = particles.position[i][d];
              if (x < domain.lower[d] || x >= domain.upper[d])
                x -= L * std::floor((x - domain.lower[d]) / L);
            }
        }
  }

  template struct Domain<1>;
  template struct Domain<2>;
  template struct Domain<3>;
  template class WallGhosts<1>;
  template class WallGhosts<2>;
  template class WallGhosts<3>;
} // namespace sphfem::sph
