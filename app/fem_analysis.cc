#include <app/fem_analysis.h>
#include <materials/elastic.h>

#include <algorithm>
#include <cmath>

namespace sphfem::app
{
  double signal_centroid(const std::vector<double> &t, const std::vector<double> &s)
  {
    double num = 0.0, den = 0.0;
    for (std::size_t k = 1; k < t.size(); ++k)
      {
        const double dt = t[k] - t[k - 1];
        num += 0.5 * dt * (t[k] * s[k] + t[k - 1] * s[k - 1]);
        den += 0.5 * dt * (s[k] + s[k - 1]);
      }
    return den != 0.0 ? num / den : 0.0;
  }

  double mean_period(const std::vector<double> &t, const std::vector<double> &s)
  {
    std::vector<double> crossings;
    for (std::size_t k = 1; k < t.size(); ++k)
      if (s[k - 1] < 0.0 && s[k] >= 0.0)
        crossings.push_back(t[k - 1] + (t[k] - t[k - 1]) * (-s[k - 1]) / (s[k] - s[k - 1]));
    if (crossings.size() < 2)
      return 0.0;
    return (crossings.back() - crossings.front()) / (crossings.size() - 1);
  }

  namespace
  {
    std::vector<double> component(const FemHistory &h, const unsigned int gauge, const unsigned int k)
    {
      std::vector<double> s(h.time.size());
      for (std::size_t n = 0; n < s.size(); ++n)
        s[n] = h.gauge[gauge][4 * n + k];
      return s;
    }
  } // namespace

  void analyse_fem(const SceneParameters &scene, const FemHistory &h, base::Summary &summary)
  {
    const std::string &reference = scene.analysis.reference;
    if (reference == "none" || h.time.empty())
      return;
    const unsigned int        b    = scene.analysis_body();
    const BodyParameters &    body = scene.bodies[b];
    const MaterialParameters &m    = scene.materials[scene.material_index(body.material)];
    const auto   elastic = materials::LinearElastic::from_young_poisson(m.young_modulus, m.poisson_ratio);
    const double rho     = body.density;
    const double c_l     = elastic.longitudinal_speed(rho);

    if (reference == "plane-wave")
      {
        const auto   v1 = component(h, 0, 2), v2 = component(h, 1, 2);
        const double t1 = signal_centroid(h.time, v1), t2 = signal_centroid(h.time, v2);
        const double distance = std::hypot(h.gauge_x[1] - h.gauge_x[0], h.gauge_y[1] - h.gauge_y[0]);
        const double speed    = distance / (t2 - t1);
        const double peak1 = *std::max_element(v1.begin(), v1.end());
        const double peak2 = *std::max_element(v2.begin(), v2.end());
        summary.set_compared("wave_speed", speed, c_l);
        summary.set("gauge_distance", distance);
        summary.set("peak_velocity_gauge_1", peak1);
        summary.set("peak_velocity_gauge_2", peak2);
        summary.set("amplitude_loss", 1.0 - peak2 / peak1);
      }
    else if (reference == "bar-wall")
      {
        // The wall's direction and the bar's length and face area.
        unsigned int direction = 0;
        for (unsigned int d = 0; d < 2; ++d)
          if (body.lower_faces[d] == "wall" || body.upper_faces[d] == "wall")
            direction = d;
        const double length = body.upper_corner[direction] - body.lower_corner[direction];
        const unsigned int other = 1 - direction;
        double area = body.upper_corner[other] - body.lower_corner[other];
        if (scene.geometry == "axisymmetric" && direction == 1)
          area = 0.5 * (std::pow(body.upper_corner[0], 2) - std::pow(body.lower_corner[0], 2));
        const std::vector<double> &f = h.wall[b];
        std::size_t last = 0;
        for (std::size_t n = 0; n < f.size(); ++n)
          if (f[n] > 0.0)
            last = n;
        const double contact_time = last + 1 < h.time.size() ? 0.5 * (h.time[last] + h.time[last + 1]) :
                                                                h.time[last];
        double sum = 0.0;
        unsigned int count = 0;
        for (std::size_t n = 0; n < f.size(); ++n)
          if (h.time[n] >= 0.25 * contact_time && h.time[n] <= 0.75 * contact_time)
            {
              sum += f[n];
              ++count;
            }
        const double stress       = count > 0 ? sum / count / area : 0.0;
        const double v0           = std::abs(body.velocity[direction]);
        const double stress_exact = rho * c_l * v0;
        summary.set_compared("contact_stress", stress, stress_exact);
        summary.set_compared("contact_time", contact_time, 2.0 * length / c_l);
      }
    else if (reference == "oscillating-plate")
      {
        const double length = body.upper_corner[0] - body.lower_corner[0];
        const double height = body.upper_corner[1] - body.lower_corner[1];
        const double k      = 1.875 / length;
        const double nu = m.poisson_ratio, e = m.young_modulus;
        const double omega = std::sqrt(e * height * height * std::pow(k, 4) /
                                       (12.0 * rho * (1.0 - nu * nu)));
        const double period_exact = 2.0 * M_PI / omega;
        const double period       = mean_period(h.time, component(h, 0, 1));
        const auto   uy           = component(h, 0, 1);
        summary.set_compared("period", period, period_exact);
        summary.set("tip_amplitude", *std::max_element(uy.begin(), uy.end()));
      }
    else if (reference == "lame")
      {
        const double a = body.lower_corner[0], bb = body.upper_corner[0];
        const double p = scene.analysis.pressure, nu = m.poisson_ratio, e = m.young_modulus;
        auto exact = [&](const double r) {
          return p * a * a * (1.0 + nu) * ((1.0 - 2.0 * nu) * r + bb * bb / r) / (e * (bb * bb - a * a));
        };
        double worst = 0.0;
        for (unsigned int g = 0; g < h.n_gauges; ++g)
          {
            const double ur = h.gauge[g][4 * (h.time.size() - 1)];
            worst = std::max(worst, std::abs(ur - exact(h.gauge_x[g])) / std::abs(exact(a)));
          }
        summary.set("lame_inner_displacement", h.gauge[0][4 * (h.time.size() - 1)]);
        summary.set("lame_inner_displacement_exact", exact(h.gauge_x[0]));
        summary.set("lame_displacement_error", worst);
      }
  }
} // namespace sphfem::app
