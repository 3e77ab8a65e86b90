#include <coupling/interface_layer.h>
#include <sph/kernel.h>

#include <deal.II/base/exceptions.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <sstream>
#include <stdexcept>

namespace sphfem::coupling
{
  InterfaceLayer::InterfaceLayer(fem::PointCoupling &fem,
                                 const std::vector<Site> & sites,
                                 const StressSource        source,
                                 const bool                axisymmetric)
    : axisymmetric(axisymmetric)
    , sites(sites)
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
    if (source == StressSource::own)
      {
        // The own stress starts from the FE's.
        layer.own_stress = true;
        own_pressure     = layer.pressure;
        own_deviator     = layer.deviator;
        own_pressure_rate.assign(sites.size(), 0.0);
        own_deviator_rate.assign(sites.size(), materials::Deviator());
      }
  }

  void InterfaceLayer::update(const fem::PointCoupling &fem, const double dt)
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
        if (layer.own_stress)
          {
            // The own stress predicted to t_{n+1} (the FE's only gives density, volume and
            // sound speed then).
            const auto &s0 = own_deviator[k];
            const auto &r  = own_deviator_rate[k];
            layer.pressure[k] = own_pressure[k] + dt * own_pressure_rate[k];
            layer.deviator[k] = {s0.xx + dt * r.xx, s0.yy + dt * r.yy, s0.zz + dt * r.zz, s0.xy + dt * r.xy};
          }
      }
  }

  void InterfaceLayer::own_stress_rates(const fem::PointCoupling &        fem,
                                        std::vector<double> &             pressure_rate,
                                        std::vector<materials::Deviator> &deviator_rate) const
  {
    const bool strength = layer.velocity_gradient.size() == sites.size();
    pressure_rate.assign(sites.size(), 0.0);
    deviator_rate.assign(sites.size(), materials::Deviator());
    if (layer.density_rate.size() != sites.size())
      return; // no evaluation yet
    for (unsigned int k = 0; k < sites.size(); ++k)
      {
        const auto &m = fem.material_of(points[k]);
        // r-z: the hoop strain rate v_r / r (r kept off the axis as for a real particle).
        const double hoop = axisymmetric ? layer.velocity[k][0] /
                                             std::max(std::abs(layer.position[k][0]),
                                                      0.25 * layer.smoothing_length[k]) :
                                           0.0;
        // The divergence from the kernel-corrected velocity gradient where there is one (the
        // plain continuity sum misses part of the divergence in the rows whose support the
        // layer's edge cuts: a plane wave then reflects 1.0 % instead of 0.5 %).
        const double divergence =
          (strength ? dealii::trace(layer.velocity_gradient[k]) : -layer.density_rate[k] / layer.density[k]) + hoop;
        pressure_rate[k] = -m.elastic.bulk_modulus() * divergence;
        if (strength)
          {
            const auto &l    = layer.velocity_gradient[k];
            deviator_rate[k] = materials::jaumann_rate(layer.deviator[k], l[0][0], l[0][1], l[1][0],
                                                       l[1][1], hoop, m.elastic.mu);
          }
      }
  }

  std::vector<double> InterfaceLayer::stress_state() const
  {
    std::vector<double> state;
    if (!layer.own_stress)
      return state;
    for (unsigned int k = 0; k < sites.size(); ++k)
      for (const auto &s : {own_deviator[k], own_deviator_rate[k]})
        state.insert(state.end(), {s.xx, s.yy, s.zz, s.xy});
    state.insert(state.end(), own_pressure.begin(), own_pressure.end());
    state.insert(state.end(), own_pressure_rate.begin(), own_pressure_rate.end());
    return state;
  }

  void InterfaceLayer::restore_stress_state(const std::vector<double> &state)
  {
    const std::size_t n = sites.size();
    if (!layer.own_stress)
      return;
    if (state.size() != 10 * n)
      throw std::runtime_error("the interface stress state holds " + std::to_string(state.size()) +
                               " values, the layer needs " + std::to_string(10 * n));
    for (std::size_t k = 0; k < n; ++k)
      {
        const double *s      = state.data() + 8 * k;
        own_deviator[k]      = {s[0], s[1], s[2], s[3]};
        own_deviator_rate[k] = {s[4], s[5], s[6], s[7]};
        own_pressure[k]      = state[8 * n + k];
        own_pressure_rate[k] = state[9 * n + k];
      }
  }

  void InterfaceLayer::apply_forces(fem::PointCoupling &fem, const double dt)
  {
    if (layer.own_stress)
      {
        // S_{n+1} = S_n + dt (dS/dt_n + dS/dt_{n+1}) / 2, the rates of t_{n+1} from this
        // evaluation (at the predicted stress), as a real particle's final kick.
        std::vector<double>              pressure_rate;
        std::vector<materials::Deviator> deviator_rate;
        own_stress_rates(fem, pressure_rate, deviator_rate);
        for (unsigned int k = 0; k < sites.size(); ++k)
          {
            own_pressure[k] += 0.5 * dt * (own_pressure_rate[k] + pressure_rate[k]);
            auto &      s = own_deviator[k];
            const auto &a = own_deviator_rate[k], &b = deviator_rate[k];
            s.xx += 0.5 * dt * (a.xx + b.xx);
            s.yy += 0.5 * dt * (a.yy + b.yy);
            s.zz += 0.5 * dt * (a.zz + b.zz);
            s.xy += 0.5 * dt * (a.xy + b.xy);
          }
        own_pressure_rate = pressure_rate;
        own_deviator_rate = deviator_rate;
      }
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

  std::vector<double> InterfaceLayer::own_stress_weights(const double eta, const unsigned int n_rows)
  {
    // F_k: the normal force of a uniform stress on particle row k of the layer (its centre at
    // depth k + 1/2) that the missing rows m >= n_rows beyond the layer's edge would balance,
    // summed over lateral offsets; unit spacing, h = eta.
    const double        h = eta, reach = sph::CubicSpline<2>::support * h;
    const int           span = static_cast<int>(reach) + 1;
    std::vector<double> f(n_rows, 0.0);
    for (unsigned int k = 0; k < n_rows; ++k)
      for (int m = n_rows; m <= static_cast<int>(k) + span; ++m)
        for (int l = -span; l <= span; ++l)
          {
            const double dn = m - static_cast<double>(k);
            const double r  = std::hypot(dn, double(l));
            if (r < reach)
              f[k] += -sph::CubicSpline<2>::derivative(r, h) * dn / r;
          }
    double total = 0.0;
    for (const double x : f)
      total += x;
    AssertThrow(total > 0.0, dealii::ExcMessage("the interface layer is thinner than one particle row"));
    // Node row k (depth k) between element rows k - 1 and k, with half of particle rows k - 1
    // and k (Q1, particles at the element centres): w_k - w_{k-1} = (F_{k-1} + F_k) / 2.
    std::vector<double> w(n_rows);
    double              previous_w = 0.0, previous_f = 0.0;
    for (unsigned int k = 0; k < n_rows; ++k)
      {
        w[k]       = previous_w + 0.5 * (previous_f + f[k]) / total;
        previous_w = w[k];
        previous_f = f[k];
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
