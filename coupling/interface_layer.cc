#include <coupling/interface_layer.h>
#include <sph/kernel.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sphfem::coupling
{
  InterfaceLayer::InterfaceLayer(const fem::ExplicitElastodynamics &fem,
                                 const std::vector<Site> &          sites)
    : sites(sites)
  {
    points.reserve(sites.size());
    for (const auto &s : sites)
      {
        points.push_back(fem.interpolation_at(s.x));
        force_points.push_back(s.force_point.distance(s.x) == 0.0 ? points.back() :
                                                                    fem.interpolation_at(s.force_point));
      }
    layer.resize(sites.size());
    for (unsigned int k = 0; k < sites.size(); ++k)
      {
        layer.material[k]         = sites[k].sph_material;
        layer.body[k]             = sites[k].body;
        layer.smoothing_length[k] = sites[k].smoothing_length;
      }
    update(fem);
  }

  void InterfaceLayer::update(const fem::ExplicitElastodynamics &fem)
  {
    for (unsigned int k = 0; k < points.size(); ++k)
      {
        const auto &point   = points[k];
        const auto &m       = fem.material_of(point);
        const auto  e       = fem.strain_at(point);
        const auto  sigma   = m.elastic.stress(e);
        const double dilatation = e[0] + e[1] + e[3];
        const double p      = -(sigma[0] + sigma[1] + sigma[3]) / 3.0;
        layer.position[k]   = point.x + fem.displacement_at(point);
        layer.velocity[k]   = fem.predicted_velocity_at(point);
        layer.work_velocity[k] = fem.predicted_velocity_at(force_points[k]);
        layer.density[k]    = m.density / (1.0 + dilatation);
        layer.pressure[k]   = p;
        layer.sound_speed[k] = std::sqrt(m.elastic.longitudinal_modulus() / layer.density[k]);
        // In-plane area (plane and r-z alike: A = m / (rho r) per radian).
        layer.volume[k]           = sites[k].volume * (1.0 + e[0] + e[1]);
        layer.deviator[k].xx      = sigma[0] + p;
        layer.deviator[k].yy      = sigma[1] + p;
        layer.deviator[k].zz      = sigma[3] + p;
        layer.deviator[k].xy      = sigma[2];
      }
  }

  void InterfaceLayer::apply_forces(fem::ExplicitElastodynamics &fem, const double dt)
  {
    fem.clear_point_forces();
    double rate = 0.0;
    for (unsigned int k = 0; k < points.size(); ++k)
      {
        fem.add_point_force(force_points[k], layer.force[k]);
        rate += layer.work[k] - layer.force[k] * layer.work_velocity[k];
      }
    heat += 0.5 * dt * (previous_heat_rate + rate);
    previous_heat_rate = rate;
  }

  std::vector<double> InterfaceLayer::stiffness_weights(const double eta)
  {
    // phi_k: the normal force of a uniform pressure on interface row k (its centre at depth
    // k + 1/2) from the real rows m >= 0 (height m + 1/2), summed over lateral offsets; unit
    // spacing, h = eta.
    const double        h = eta, reach = sph::CubicSpline<2>::support * h;
    std::vector<double> phi;
    for (unsigned int k = 0; k + 1 < reach; ++k)
      {
        double sum = 0.0;
        for (unsigned int m = 0; m + k + 1 < reach; ++m)
          {
            const double xi = m + k + 1.0;
            for (int l = -static_cast<int>(reach) - 1; l <= static_cast<int>(reach) + 1; ++l)
              {
                const double r = std::hypot(xi, double(l));
                if (r < reach)
                  sum += -sph::CubicSpline<2>::derivative(r, h) * xi / r;
              }
          }
        phi.push_back(sum);
      }
    double total = 0.0;
    for (const double p : phi)
      total += p;
    std::vector<double> w(phi.size());
    double              deeper = 0.0;
    for (int k = static_cast<int>(phi.size()) - 1; k >= 0; --k)
      {
        w[k] = 1.0 - deeper / total - 0.5 * phi[k] / total;
        deeper += phi[k];
      }
    return w;
  }

  dealii::Tensor<1, 2> InterfaceLayer::total_force() const
  {
    dealii::Tensor<1, 2> f;
    for (const auto &fk : layer.force)
      f += fk;
    return f;
  }

  double InterfaceLayer::max_displacement() const
  {
    double d = 0.0;
    for (unsigned int k = 0; k < sites.size(); ++k)
      d = std::max(d, (layer.position[k] - sites[k].x).norm());
    return d;
  }
} // namespace sphfem::coupling
