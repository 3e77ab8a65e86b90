#include <analytic/riemann_exact.h>
#include <app/case_analysis.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace sphfem::app
{
  namespace
  {
    /// The density along x: the particles themselves in 1D, means over bins of x otherwise.
    struct Curve
    {
      std::vector<double> x, density;
    };

    Curve density_curve(const Profile &p)
    {
      std::vector<unsigned int> order(p.x.size());
      std::iota(order.begin(), order.end(), 0u);
      std::sort(order.begin(), order.end(), [&](auto a, auto b) { return p.x[a] < p.x[b]; });
      Curve c;
      if (p.bin_width <= 0.0)
        {
          for (const auto i : order)
            {
              c.x.push_back(p.x[i]);
              c.density.push_back(p.density[i]);
            }
          return c;
        }
      const double x0 = p.x[order.front()];
      long         bin = -1;
      double       sx = 0, sr = 0;
      unsigned int n = 0;
      for (const auto i : order)
        {
          const long b = static_cast<long>(std::floor((p.x[i] - x0) / p.bin_width));
          if (b != bin && n > 0)
            {
              c.x.push_back(sx / n);
              c.density.push_back(sr / n);
              sx = sr = 0;
              n       = 0;
            }
          bin = b;
          sx += p.x[i];
          sr += p.density[i];
          ++n;
        }
      if (n > 0)
        {
          c.x.push_back(sx / n);
          c.density.push_back(sr / n);
        }
      return c;
    }

    /// Scanning from the right (from index `start` down), the first x where the curve rises
    /// through `level`, linearly interpolated.
    double crossing_from_right(const Curve &c, const double level, long start)
    {
      for (long k = std::min<long>(start, c.x.size() - 1); k > 0; --k)
        if (c.density[k] < level && c.density[k - 1] >= level)
          {
            const double f = (level - c.density[k - 1]) / (c.density[k] - c.density[k - 1]);
            return c.x[k - 1] + f * (c.x[k] - c.x[k - 1]);
          }
      return std::nan("");
    }

    long index_below(const Curve &c, const double x)
    {
      const auto it = std::upper_bound(c.x.begin(), c.x.end(), x);
      return static_cast<long>(it - c.x.begin()) - 1;
    }
  } // namespace

  void analyse(const SceneParameters &scene, const Profile &p, const double t, base::Summary &summary)
  {
    const double x_min = scene.analysis.window[0], x_max = scene.analysis.window[1];
    if (scene.analysis.reference == "plate-impact")
      {
        // Symmetric impact: 'Left body' (the flyer) strikes 'Right body' (the target, at rest,
        // its lower x face at x0) at v0; both of one Mie-Gruneisen material.
        const auto &flyer  = scene.bodies[scene.body_index(scene.analysis.left_body)];
        const auto &target = scene.bodies[scene.body_index(scene.analysis.right_body)];
        const auto &m      = scene.materials[scene.material_index(target.material)];
        const double x0    = target.lower_corner[0];
        const double v0    = flyer.velocity[0] - target.velocity[0];
        const double up    = 0.5 * v0;
        const double us    = m.bulk_sound_speed + m.hugoniot_slope * up;
        const double ph    = m.reference_density * us * up;
        auto mean_over = [&](const std::vector<double> &q, const double a, const double b) {
          double sum = 0, n = 0;
          for (unsigned int i = 0; i < p.x.size(); ++i)
            if (p.x[i] >= a && p.x[i] <= b)
              {
                sum += q[i];
                n += 1;
              }
          return n > 0 ? sum / n : std::nan("");
        };
        // The rightmost particle of the target moving faster than `v`.
        auto front = [&](const double v) {
          double x = x0;
          for (unsigned int i = 0; i < p.x.size(); ++i)
            if (p.x[i] > x0 && p.velocity[i] - target.velocity[0] > v)
              x = std::max(x, p.x[i]);
          return x;
        };
        const double interface = x0 + up * t, shock = x0 + us * t;
        const double a = interface + 0.25 * (shock - interface), b = interface + 0.75 * (shock - interface);
        const double u = mean_over(p.velocity, a, b) - target.velocity[0];
        const double pressure = mean_over(p.pressure, a, b);
        summary.set_compared("hugoniot_velocity", u, up);
        summary.set_compared("hugoniot_pressure", pressure, ph);
        summary.set("hugoniot_stress", mean_over(p.stress_xx, a, b));
        // With strength: the longitudinal modulus K + 4G/3 and speed c_L.
        const double rho0    = m.reference_density, g = m.shear_modulus;
        const double modulus = rho0 * m.bulk_sound_speed * m.bulk_sound_speed + 4.0 * g / 3.0;
        const double c_l     = std::sqrt(modulus / rho0);
        if (m.strength == "elastic")
          {
            // One elastic wave at c_L: its front (half the particle velocity) against c_L t.
            const double speed = (front(0.5 * up) - x0) / t;
            summary.set_compared("elastic_wave_speed", speed, c_l);
          }
        if (m.strength == "elastic-perfectly-plastic")
          {
            const double hel  = modulus * m.yield_stress / (2.0 * g);
            const double u_hel = hel / (rho0 * c_l);
            const double precursor = front(0.5 * u_hel);
            const double plastic   = front(0.5 * (up + u_hel));
            const double speed     = (precursor - x0) / t;
            const double plateau = mean_over(p.stress_xx, plastic + 0.3 * (precursor - plastic),
                                             plastic + 0.7 * (precursor - plastic));
            summary.set_compared("precursor_speed", speed, c_l);
            summary.set_compared("hel", plateau, hel);
            summary.set("plastic_shock_speed", (plastic - x0) / t);
          }
      }
    if (scene.analysis.reference == "riemann")
      {
        const auto &left  = scene.bodies[scene.body_index(scene.analysis.left_body)];
        const auto &right = scene.bodies[scene.body_index(scene.analysis.right_body)];
        const double gamma = scene.materials[scene.material_index(left.material)].gamma;
        const double x0    = left.shape == "box" ? left.upper_corner[0] : left.center[0] + left.radius;
        const analytic::ExactRiemannSolver exact({left.density, left.velocity[0], left.pressure},
                                                 {right.density, right.velocity[0], right.pressure},
                                                 gamma, x0);
        double e_rho = 0, e_u = 0, e_p = 0, volume = 0;
        for (unsigned int i = 0; i < p.x.size(); ++i)
          if (p.x[i] >= x_min && p.x[i] <= x_max)
            {
              const auto s = exact.sample(p.x[i], t);
              e_rho += p.volume[i] * std::abs(p.density[i] - s.density);
              e_u += p.volume[i] * std::abs(p.velocity[i] - s.velocity);
              e_p += p.volume[i] * std::abs(p.pressure[i] - s.pressure);
              volume += p.volume[i];
            }
        summary.set("l1_density", e_rho / volume);
        summary.set("l1_velocity", e_u / volume);
        summary.set("l1_pressure", e_p / volume);

        const Curve  c        = density_curve(p);
        const double x_shock  = exact.right_wave_position(t);
        const double x_contact = exact.contact_position(t);
        // Shock: rising through the middle of the shock jump, searched from beyond the exact shock.
        const double shock = crossing_from_right(
          c, 0.5 * (exact.star_density_right() + right.density), index_below(c, x_shock + 0.5 * (x_shock - x_contact)));
        // Contact: rising through the middle of the contact jump, searched from the midpoint of
        // contact and shock.
        const double contact = crossing_from_right(
          c, 0.5 * (exact.star_density_left() + exact.star_density_right()),
          index_below(c, 0.5 * (x_contact + x_shock)));
        summary.set("shock_position", shock);
        summary.set("shock_position_exact", x_shock);
        summary.set("contact_position", contact);
        summary.set("contact_position_exact", x_contact);
      }
    else if (scene.analysis.reference == "noh")
      {
        // Strong shock into cold gas at rest against the wall: speed (gamma - 1)/2 |u|, density
        // rho0 (gamma + 1)/(gamma - 1) (4 for gamma = 5/3).
        const auto & body    = scene.bodies.front();
        const double gamma   = scene.materials[scene.material_index(body.material)].gamma;
        const double x_wall  = scene.domain.lower_corner[0];
        const double x_shock = x_wall + 0.5 * (gamma - 1.0) * std::abs(body.velocity[0]) * t;
        const double rho_post = body.density * (gamma + 1.0) / (gamma - 1.0);
        double       sum = 0, n = 0;
        for (unsigned int i = 0; i < p.x.size(); ++i)
          if (p.x[i] > x_wall + 0.25 * (x_shock - x_wall) && p.x[i] < x_wall + 0.75 * (x_shock - x_wall))
            {
              sum += p.density[i];
              n += 1;
            }
        const Curve c = density_curve(p);
        summary.set("post_shock_density", n > 0 ? sum / n : std::nan(""));
        summary.set("post_shock_density_exact", rho_post);
        summary.set("shock_position", crossing_from_right(c, 0.5 * (rho_post + body.density), index_below(c, x_wall + 2.0 * (x_shock - x_wall))));
        summary.set("shock_position_exact", x_shock);
      }
  }

  void analyse_penetration(const SceneParameters &scene, const ParticleSample &sample,
                           base::Summary &summary)
  {
    const unsigned int    projectile = scene.body_index(scene.analysis.projectile);
    const unsigned int    target     = scene.body_index(scene.analysis.target);
    const BodyParameters &pb = scene.bodies[projectile], &tb = scene.bodies[target];
    const double          v0 = pb.velocity[1] - tb.velocity[1];
    const double          direction = v0 < 0.0 ? -1.0 : 1.0; // of the projectile's motion in z
    // The plate's original faces: the impact face is the one the projectile comes from.
    const double z_impact    = direction < 0.0 ? tb.upper_corner[1] : tb.lower_corner[1];
    const double z_back      = direction < 0.0 ? tb.lower_corner[1] : tb.upper_corner[1];
    const double spacing     = tb.spacing;

    double       mass = 0.0, momentum = 0.0, head_radius = 0.0;
    double       tip = -direction * 1e300; // the projectile's furthest point along its motion
    std::vector<unsigned int> plate;
    for (unsigned int i = 0; i < sample.r.size(); ++i)
      if (sample.body[i] == projectile)
        {
          mass += sample.mass[i];
          momentum += sample.mass[i] * sample.v_z[i] * direction;
          head_radius = std::max(head_radius, sample.r[i]);
          tip = direction < 0.0 ? std::min(tip, sample.z[i]) : std::max(tip, sample.z[i]);
        }
      else if (sample.body[i] == target)
        plate.push_back(i);

    // The plate that remains: the largest cluster of plate particles, two particles being
    // connected when closer than 1.5 spacings (an ejected plug, spall and spray are other
    // clusters). Its innermost particle is the hole's edge, its highest the crater lip.
    const unsigned int        n_plate = plate.size();
    std::vector<unsigned int> parent(n_plate);
    for (unsigned int a = 0; a < n_plate; ++a)
      parent[a] = a;
    auto root = [&](unsigned int a) {
      while (parent[a] != a)
        a = parent[a] = parent[parent[a]];
      return a;
    };
    const double reach2 = 2.25 * spacing * spacing;
    for (unsigned int a = 0; a < n_plate; ++a)
      for (unsigned int b = a + 1; b < n_plate; ++b)
        {
          const double dr = sample.r[plate[a]] - sample.r[plate[b]];
          const double dz = sample.z[plate[a]] - sample.z[plate[b]];
          if (dr * dr + dz * dz < reach2)
            parent[root(a)] = root(b);
        }
    std::vector<unsigned int> cluster_size(n_plate, 0);
    unsigned int              largest = 0;
    for (unsigned int a = 0; a < n_plate; ++a)
      if (++cluster_size[root(a)] > cluster_size[largest])
        largest = root(a);
    double       hole = 1e300, lip = 0.0;
    unsigned int n_remaining = 0;
    for (unsigned int a = 0; a < n_plate; ++a)
      if (root(a) == largest)
        {
          const unsigned int i = plate[a];
          ++n_remaining;
          hole = std::min(hole, sample.r[i]);
          lip  = std::max(lip, (sample.z[i] - z_impact) * -direction); // above the impact face
        }
    // The hole is open when no particle of the remaining plate lies within a spacing of the
    // axis; perforated when, besides, the projectile's tip is beyond the back face.
    const bool open       = n_plate > 0 && hole > spacing;
    const bool perforated = open && (tip - z_back) * direction > 0.0;
    summary.set("plate_particles_remaining", static_cast<double>(n_remaining));
    // The bodies never interpenetrate: the closest projectile-plate pair, in plate spacings.
    double closest2 = 1e300;
    for (unsigned int i = 0; i < sample.r.size(); ++i)
      if (sample.body[i] == projectile)
        for (const unsigned int j : plate)
          {
            const double dr = sample.r[i] - sample.r[j], dz = sample.z[i] - sample.z[j];
            closest2        = std::min(closest2, dr * dr + dz * dz);
          }
    summary.set("closest_approach", std::sqrt(closest2) / spacing);
    summary.set("residual_velocity", mass > 0.0 ? momentum / mass : 0.0);
    summary.set("impact_velocity", std::abs(v0));
    summary.set("projectile_head_radius", head_radius);
    summary.set("projectile_radius", pb.upper_corner[0]);
    summary.set("hole_radius", open ? hole : 0.0);
    double min_radius = 1e300;
    for (const double r : sample.r)
      min_radius = std::min(min_radius, r);
    summary.set("min_radius", min_radius);
    summary.set("crater_lip_height", lip);
    summary.set("perforated", perforated ? 1.0 : 0.0);
  }
} // namespace sphfem::app
