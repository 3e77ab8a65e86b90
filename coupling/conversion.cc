#include <coupling/conversion.h>

#include <cmath>
#include <stdexcept>

namespace sphfem::coupling
{
  ConversionBalance &ConversionBalance::operator+=(const ConversionBalance &b)
  {
    element_mass += b.element_mass;
    particle_mass += b.particle_mass;
    element_momentum += b.element_momentum;
    particle_momentum += b.particle_momentum;
    element_kinetic += b.element_kinetic;
    particle_kinetic += b.particle_kinetic;
    element_internal += b.element_internal;
    particle_internal += b.particle_internal;
    n_particles += b.n_particles;
    return *this;
  }

  ConversionBalance convert_element(const fem::ConvertedElement &element, const unsigned int n,
                                    const bool axisymmetric, const unsigned int material,
                                    const unsigned int body, const unsigned int first_id,
                                    sph::ParticleData<2> &particles)
  {
    const unsigned int n_qp = static_cast<unsigned int>(element.points.size());
    if (n == 0)
      throw std::invalid_argument("conversion: 0 particles per element edge");
    if ((n_qp != 1 && n_qp != 4) || element.point_mass.size() != n_qp)
      throw std::invalid_argument("conversion: an element needs 1 or 4 points with their masses");

    ConversionBalance b;
    std::array<double, 4> x, y;
    for (unsigned int k = 0; k < 4; ++k)
      {
        x[k] = element.corner[k][0];
        y[k] = element.corner[k][1];
        b.element_mass += element.node_mass[k];
        b.element_momentum += element.node_mass[k] * element.velocity[k];
        b.element_kinetic += 0.5 * element.node_mass[k] * element.velocity[k].norm_square();
      }
    for (unsigned int q = 0; q < n_qp; ++q)
      b.element_internal += element.point_mass[q] * element.points[q].energy;

    // The particles' places, shape functions, owning points and weights.
    struct Site
    {
      sph::Vector<2>        x, v; ///< v: the interpolated velocity, before the correction
      unsigned int          point = 0;
      double                weight = 0.0;
    };
    std::vector<Site>   sites(n * n);
    std::vector<double> point_weight(n_qp, 0.0);
    for (unsigned int j = 0; j < n; ++j)
      for (unsigned int i = 0; i < n; ++i)
        {
          const double xi  = -1.0 + (2.0 * i + 1.0) / n;
          const double eta = -1.0 + (2.0 * j + 1.0) / n;
          const auto   p   = fem::solid::quad_point(x, y, xi, eta);
          Site &       s   = sites[j * n + i];
          s.x[0]           = p.x;
          s.x[1]           = p.y;
          for (unsigned int k = 0; k < 4; ++k)
            s.v += p.n[k] * element.velocity[k];
          if (n_qp == 4)
            {
              double best = std::numeric_limits<double>::infinity();
              for (unsigned int q = 0; q < 4; ++q)
                {
                  const double d = (xi - fem::solid::gauss_xi[q]) * (xi - fem::solid::gauss_xi[q]) +
                                   (eta - fem::solid::gauss_eta[q]) * (eta - fem::solid::gauss_eta[q]);
                  if (d < best)
                    {
                      best    = d;
                      s.point = q;
                    }
                }
            }
          s.weight = std::abs(p.det_j) * (axisymmetric ? std::abs(p.x) : 1.0);
          point_weight[s.point] += s.weight;
        }
    // A point whose particles have no weight (a collapsed element, or all on the axis)
    // shares its mass equally.
    std::vector<unsigned int> point_count(n_qp, 0);
    for (const Site &s : sites)
      ++point_count[s.point];
    for (unsigned int q = 0; q < n_qp; ++q)
      if (point_count[q] == 0)
        throw std::invalid_argument("conversion: a point of the element has no particle (n = 1 "
                                    "with the full element)");

    std::vector<double> m(sites.size());
    sph::Vector<2>      interpolated;
    double              total = 0.0;
    for (unsigned int s = 0; s < sites.size(); ++s)
      {
        const unsigned int q = sites[s].point;
        m[s] = point_weight[q] > 0.0 ? element.point_mass[q] * (sites[s].weight / point_weight[q]) :
                                       element.point_mass[q] / point_count[q];
        interpolated += m[s] * sites[s].v;
        total += m[s];
      }
    const sph::Vector<2> correction =
      total > 0.0 ? (b.element_momentum - interpolated) / total : sph::Vector<2>();

    for (unsigned int s = 0; s < sites.size(); ++s)
      {
        const auto &         point = element.points[sites[s].point];
        const sph::Vector<2> v     = sites[s].v + correction;
        particles.add(sites[s].x, v, m[s], point.density, point.energy, material, body);
        particles.id.back()             = first_id + s;
        particles.deviator.back()       = point.stress;
        particles.plastic_strain.back() = point.plastic_strain;
        particles.temperature.back()    = point.temperature;
        particles.damage.back()         = point.damage;
        particles.failed.back()         = point.failed ? 1 : 0;
        b.particle_mass += m[s];
        b.particle_momentum += m[s] * v;
        b.particle_kinetic += 0.5 * m[s] * v.norm_square();
        b.particle_internal += m[s] * point.energy;
      }
    b.n_particles = static_cast<unsigned int>(sites.size());
    return b;
  }
} // namespace sphfem::coupling
