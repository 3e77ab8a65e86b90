#include <analysis/analysis.h>
#include <analytic/riemann_exact.h>
#include <materials/elastic.h>

#include <array>
#include <algorithm>
#include <limits>
#include <cmath>
#include <numeric>

namespace sphfem::analysis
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

  void analyse_profile(const scene::Scene &scene, const Parameters &analysis, const Profile &p,
                         const double t, base::Summary &summary)
  {
    const double x_min = analysis.window[0], x_max = analysis.window[1];
    if (analysis.reference == "plate-impact")
      {
        // Symmetric impact: 'Left body' (the flyer) strikes 'Right body' (the target, at rest,
        // its lower x face at x0) at v0; both of one Mie-Gruneisen material.
        const auto &flyer  = scene.bodies[scene.body_index(analysis.left_body)];
        const auto &target = scene.bodies[scene.body_index(analysis.right_body)];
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
    if (analysis.reference == "riemann")
      {
        const auto &left  = scene.bodies[scene.body_index(analysis.left_body)];
        const auto &right = scene.bodies[scene.body_index(analysis.right_body)];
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
    else if (analysis.reference == "noh")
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

  namespace
  {
    /**
     * The axes of a 3D hole through the plate: the particles of the remaining plate within one
     * thickness of its original slab, projected along z, cover discs of 3/4 of a spacing about them on a grid of half spacings; the hole
     * is the empty region connected to the point where the projectile's initial path meets the
     * impact face, within the plate's original outline (the target's shape at mid-thickness).
     * Its extents along x and y (plus the discs' 1.5 spacings: the distance of the particle
     * centres across it), doubled from a symmetry plane it touches; the larger is the major
     * axis. (0, 0) where that point is covered (no hole). `rim`: the hole reaches the outline
     * (the plate is torn open to its edge; the extent then stops there).
     */
    std::pair<double, double> hole_axes(const ParticleSample &sample, const std::vector<unsigned int> &plate,
                                        const std::vector<bool> &remaining, const scene::BodyParameters &pb,
                                        const scene::BodyParameters &tb, const double z_impact,
                                        const double spacing, const std::array<double, 3> &u0,
                                        const std::array<bool, 3> &mirrored, const std::array<double, 3> &plane,
                                        bool &rim)
    {
      rim = false;
      // The projectile's initial centre, turned with it, and its path to the impact face.
      scene::Point3 c{pb.center[0], pb.center[1], 0.5 * (pb.lower_corner[2] + pb.upper_corner[2])};
      const scene::Point3 d = pb.rotated({c[0] - pb.center[0], c[1] - pb.center[1], c[2] - pb.center[2]}, 3);
      for (unsigned int k = 0; k < 3; ++k)
        c[k] = pb.center[k] + d[k];
      const double s = std::abs(u0[2]) > 0.0 ? (z_impact - c[2]) / u0[2] : 0.0;
      const double seed_x = c[0] + s * u0[0], seed_y = c[1] + s * u0[1];

      const double cell = 0.5 * spacing, reach = 0.75 * spacing;
      // Only the plate within one thickness of its original slab covers (a petal or flap bent
      // further away, below the hole, does not close it).
      const double thickness = tb.upper_corner[2] - tb.lower_corner[2];
      const auto   in_slab   = [&](const unsigned int i) {
        const double z = sample.position[i][2];
        return z > tb.lower_corner[2] - thickness && z < tb.upper_corner[2] + thickness;
      };
      double x0 = seed_x, x1 = seed_x, y0 = seed_y, y1 = seed_y;
      for (std::size_t a = 0; a < plate.size(); ++a)
        if (remaining[a])
          {
            x0 = std::min(x0, sample.position[plate[a]][0]);
            x1 = std::max(x1, sample.position[plate[a]][0]);
            y0 = std::min(y0, sample.position[plate[a]][1]);
            y1 = std::max(y1, sample.position[plate[a]][1]);
          }
      x0 -= spacing;
      y0 -= spacing;
      const long nx = static_cast<long>((x1 + spacing - x0) / cell) + 1;
      const long ny = static_cast<long>((y1 + spacing - y0) / cell) + 1;
      if (nx * ny > 100000000L)
        return {0.0, 0.0};
      // 0: empty, inside the outline; 1: covered; 3: outside the outline.
      std::vector<unsigned char> covered(nx * ny, 0);
      const double z_mid = 0.5 * (tb.lower_corner[2] + tb.upper_corner[2]);
      for (long jx = 0; jx < nx; ++jx)
        for (long jy = 0; jy < ny; ++jy)
          if (!scene::inside_shape(tb, {x0 + (jx + 0.5) * cell, y0 + (jy + 0.5) * cell, z_mid}, 3))
            covered[jx * ny + jy] = 3;
      const long                 r = static_cast<long>(std::ceil(reach / cell));
      for (std::size_t a = 0; a < plate.size(); ++a)
        if (remaining[a] && in_slab(plate[a]))
          {
            const double px = sample.position[plate[a]][0], py = sample.position[plate[a]][1];
            const long   ix = static_cast<long>((px - x0) / cell), iy = static_cast<long>((py - y0) / cell);
            for (long jx = std::max(0L, ix - r); jx <= std::min(nx - 1, ix + r); ++jx)
              for (long jy = std::max(0L, iy - r); jy <= std::min(ny - 1, iy + r); ++jy)
                {
                  const double cx = x0 + (jx + 0.5) * cell - px, cy = y0 + (jy + 0.5) * cell - py;
                  if (cx * cx + cy * cy < reach * reach && covered[jx * ny + jy] == 0)
                    covered[jx * ny + jy] = 1;
                }
          }
      const long sx = static_cast<long>((seed_x - x0) / cell), sy = static_cast<long>((seed_y - y0) / cell);
      if (sx < 0 || sx >= nx || sy < 0 || sy >= ny || covered[sx * ny + sy] != 0)
        return {0.0, 0.0};
      // Flood fill over the empty cells (4-connected).
      std::vector<long> stack{sx * ny + sy};
      covered[sx * ny + sy] = 2;
      long lo_x = sx, hi_x = sx, lo_y = sy, hi_y = sy;
      while (!stack.empty())
        {
          const long k = stack.back();
          stack.pop_back();
          const long ix = k / ny, iy = k % ny;
          lo_x = std::min(lo_x, ix);
          hi_x = std::max(hi_x, ix);
          lo_y = std::min(lo_y, iy);
          hi_y = std::max(hi_y, iy);
          for (const auto &[dx, dy] : {std::pair{1L, 0L}, {-1L, 0L}, {0L, 1L}, {0L, -1L}})
            {
              const long jx = ix + dx, jy = iy + dy;
              const bool in_grid = jx >= 0 && jx < nx && jy >= 0 && jy < ny;
              // Past the outline (but not across a symmetry plane): torn open to the rim.
              const bool across_plane = (mirrored[1] && y0 + (jy + 0.5) * cell < plane[1]) ||
                                        (mirrored[0] && x0 + (jx + 0.5) * cell < plane[0]);
              if ((!in_grid || covered[jx * ny + jy] == 3) && !across_plane)
                rim = true;
              if (in_grid && covered[jx * ny + jy] == 0)
                {
                  covered[jx * ny + jy] = 2;
                  stack.push_back(jx * ny + jy);
                }
            }
        }
      // The extents, from the cells' outer edges, plus the discs' margins.
      const double ex0 = x0 + lo_x * cell - reach, ex1 = x0 + (hi_x + 1) * cell + reach;
      const double ey0 = y0 + lo_y * cell - reach, ey1 = y0 + (hi_y + 1) * cell + reach;
      // A hole that reaches a symmetry plane is mirrored there.
      const double wx = mirrored[0] && ex0 <= plane[0] + reach ? 2.0 * (ex1 - plane[0]) : ex1 - ex0;
      const double wy = mirrored[1] && ey0 <= plane[1] + reach ? 2.0 * (ey1 - plane[1]) : ey1 - ey0;
      return {std::max(wx, wy), std::min(wx, wy)};
    }
  } // namespace

  void analyse_penetration(const scene::Scene &scene, const Parameters &analysis,
                           const ParticleSample &given, base::Summary &summary)
  {
    const unsigned int    projectile = scene.body_index(analysis.projectile);
    const unsigned int    target     = scene.body_index(analysis.target);
    const scene::BodyParameters &pb = scene.bodies[projectile], &tb = scene.bodies[target];
    const unsigned int    zc = scene.dimension - 1; // the impact axis' coordinate
    // The initial velocities (turned with a body's 'Obliquity' in 3D).
    const double          v0 = pb.initial_velocity(scene.dimension)[zc] - tb.initial_velocity(scene.dimension)[zc];
    const double          direction = v0 < 0.0 ? -1.0 : 1.0; // of the projectile's motion in z
    // The plate's original faces: the impact face is the one the projectile comes from.
    const double z_impact    = direction < 0.0 ? tb.upper_corner[zc] : tb.lower_corner[zc];
    const double z_back      = direction < 0.0 ? tb.lower_corner[zc] : tb.upper_corner[zc];
    const double spacing     = tb.spacing;
    // 3D: r from the projectile's axis (through its Center, along z); the pair distances below
    // in 3D. A symmetry plane through the axis doubles the mass of what it cuts (the plug).
    const bool     three_d = !given.position.empty();
    ParticleSample local;
    double         symmetry_factor = 1.0;
    if (three_d)
      {
        local = given;
        for (std::size_t i = 0; i < local.r.size(); ++i)
          local.r[i] = std::hypot(local.position[i][0] - pb.center[0], local.position[i][1] - pb.center[1]);
        for (unsigned int d = 0; d < 2; ++d)
          for (const auto *faces : {&scene.domain.lower_boundary, &scene.domain.upper_boundary})
            if ((*faces)[d] == "symmetry")
              symmetry_factor *= 2.0;
      }
    const ParticleSample &sample = three_d ? local : given;
    // The squared distance of samples a and b (in r-z: in the meridian plane).
    const auto distance2 = [&](const unsigned int a, const unsigned int b) {
      if (three_d)
        {
          double d2 = 0.0;
          for (unsigned int c = 0; c < 3; ++c)
            d2 += (sample.position[a][c] - sample.position[b][c]) * (sample.position[a][c] - sample.position[b][c]);
          return d2;
        }
      const double dr = sample.r[a] - sample.r[b], dz = sample.z[a] - sample.z[b];
      return dr * dr + dz * dz;
    };

    // 3D: the projectile's initial direction of motion relative to the plate (turned with an
    // 'Obliquity'), and its momentum vector, less the components normal to symmetry planes
    // (the mirrored parts' cancel them).
    std::array<double, 3> u0{0.0, 0.0, direction}, p_vector{0.0, 0.0, 0.0};
    std::array<bool, 3>   mirrored{false, false, false};
    if (three_d)
      {
        const scene::Point3 vp = pb.initial_velocity(3), vt = tb.initial_velocity(3);
        const double n = std::hypot(vp[0] - vt[0], vp[1] - vt[1], vp[2] - vt[2]);
        for (unsigned int c = 0; c < 3; ++c)
          {
            u0[c]       = n > 0.0 ? (vp[c] - vt[c]) / n : u0[c];
            mirrored[c] = scene.domain.lower_boundary[c] == "symmetry" || scene.domain.upper_boundary[c] == "symmetry";
          }
      }
    double       mass = 0.0, momentum = 0.0, head_radius = 0.0;
    double       tip = -direction * 1e300; // the projectile's furthest point along its motion
    std::vector<unsigned int> plate;
    // Eroded FE cells of the projectile keep their mass and momentum (their nodes fly on) but
    // no longer shape its head; eroded cells of the plate have left it.
    double plate_mass = 0.0, eroded_plate_mass = 0.0;
    for (unsigned int i = 0; i < sample.r.size(); ++i)
      if (sample.body[i] == projectile || sample.body[i] == ParticleSample::eroded_body(projectile))
        {
          mass += sample.mass[i];
          momentum += sample.mass[i] * sample.v_z[i] * direction;
          if (three_d)
            for (unsigned int c = 0; c < 3; ++c)
              p_vector[c] += mirrored[c] ? 0.0 : sample.mass[i] * sample.velocity[i][c];
          if (sample.body[i] != projectile)
            continue;
          head_radius = std::max(head_radius, sample.r[i]);
          tip = direction < 0.0 ? std::min(tip, sample.z[i]) : std::max(tip, sample.z[i]);
        }
      else if (sample.body[i] == target)
        {
          plate.push_back(i);
          plate_mass += sample.mass[i];
        }
      else if (sample.body[i] == ParticleSample::eroded_body(target))
        eroded_plate_mass += sample.mass[i];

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
    // (Graded cells reach as far as 1.5 times the larger of the two's sizes.)
    const bool   sized  = sample.size.size() == sample.r.size();
    const double reach2 = 2.25 * spacing * spacing;
    for (unsigned int a = 0; a < n_plate; ++a)
      for (unsigned int b = a + 1; b < n_plate; ++b)
        {
          const double s = sized ? std::max(sample.size[plate[a]], sample.size[plate[b]]) : 0.0;
          if (distance2(plate[a], plate[b]) < std::max(reach2, 2.25 * s * s))
            parent[root(a)] = root(b);
        }
    std::vector<unsigned int> cluster_size(n_plate, 0);
    unsigned int              largest = 0;
    for (unsigned int a = 0; a < n_plate; ++a)
      if (++cluster_size[root(a)] > cluster_size[largest])
        largest = root(a);
    double       hole = 1e300, lip = 0.0, remaining_mass = 0.0, deflection = 0.0;
    unsigned int n_remaining = 0;
    // Every other cluster's mass and axial momentum: the largest of them is the plug.
    std::vector<double> cluster_mass(n_plate, 0.0), cluster_momentum(n_plate, 0.0);
    std::vector<bool>   remaining(n_plate, false); // in the largest cluster
    for (unsigned int a = 0; a < n_plate; ++a)
      {
        const unsigned int i = plate[a];
        remaining[a] = root(a) == largest;
        if (root(a) == largest)
          {
            ++n_remaining;
            remaining_mass += sample.mass[i];
            hole = std::min(hole, sample.r[i]);
            lip  = std::max(lip, (sample.z[i] - z_impact) * -direction); // above the impact face
            // How far the remaining plate reaches beyond its original back face.
            deflection = std::max(deflection, (sample.z[i] - z_back) * direction);
          }
        else
          {
            cluster_mass[root(a)] += sample.mass[i];
            cluster_momentum[root(a)] += sample.mass[i] * sample.v_z[i] * direction;
          }
      }
    const auto plug =
      n_plate > 0 ? std::max_element(cluster_mass.begin(), cluster_mass.end()) - cluster_mass.begin() : 0;
    // 3D: the hole's axes (seen along z from where the projectile's path meets the plate).
    std::pair<double, double> axes{0.0, 0.0};
    if (three_d)
      {
        std::array<double, 3> plane{0.0, 0.0, 0.0};
        for (unsigned int c = 0; c < 3; ++c)
          plane[c] = scene.domain.lower_boundary[c] == "symmetry" ? scene.domain.lower_corner[c] :
                                                                     scene.domain.upper_corner[c];
        bool rim = false;
        axes     = hole_axes(sample, plate, remaining, pb, tb, z_impact, spacing, u0, mirrored, plane, rim);
        summary.set("hole_major_axis", axes.first);
        summary.set("hole_minor_axis", axes.second);
        summary.set("hole_reaches_rim", rim ? 1.0 : 0.0);
      }
    // The hole is open when no particle of the remaining plate lies within a spacing of the
    // axis (3D: or where the projectile's path met the plate); perforated when, besides, the
    // projectile's tip is beyond the back face.
    const bool open       = n_plate > 0 && (hole > spacing || axes.first > 0.0);
    const bool perforated = open && (tip - z_back) * direction > 0.0;
    summary.set("plate_particles_remaining", static_cast<double>(n_remaining));
    // What left the plate: the plug, spall and spray (other clusters) and, in FE, eroded cells.
    const double all_plate = plate_mass + eroded_plate_mass;
    summary.set("plate_mass_ejected_fraction", all_plate > 0.0 ? (plate_mass - remaining_mass) / all_plate : 0.0);
    summary.set("plate_mass_eroded_fraction", all_plate > 0.0 ? eroded_plate_mass / all_plate : 0.0);
    // The bodies never interpenetrate: the closest projectile-plate pair, in plate spacings.
    double closest2 = 1e300;
    for (unsigned int i = 0; i < sample.r.size(); ++i)
      if (sample.body[i] == projectile)
        for (const unsigned int j : plate)
          closest2 = std::min(closest2, distance2(i, j));
    summary.set("closest_approach", std::sqrt(closest2) / spacing);
    if (three_d)
      {
        // Along the initial direction (for a normal impact the axial speed, as in r-z); the
        // speed and the angle the velocity turned by.
        const double along = p_vector[0] * u0[0] + p_vector[1] * u0[1] + p_vector[2] * u0[2];
        const double speed = std::hypot(p_vector[0], p_vector[1], p_vector[2]);
        momentum           = along;
        summary.set("residual_speed", mass > 0.0 ? speed / mass : 0.0);
        summary.set("deflection_angle",
                    speed > 0.0 ? 180.0 / M_PI * std::acos(std::clamp(along / speed, -1.0, 1.0)) : 0.0);
      }
    summary.set("residual_velocity", mass > 0.0 ? momentum / mass : 0.0);
    {
      // The impact speed (in 3D of the whole relative velocity, oblique or not).
      const scene::Point3 vp = pb.initial_velocity(scene.dimension), vt = tb.initial_velocity(scene.dimension);
      summary.set("impact_velocity", three_d ? std::hypot(vp[0] - vt[0], vp[1] - vt[1], vp[2] - vt[2]) : std::abs(v0));
    }
    summary.set("projectile_head_radius", head_radius);
    summary.set("projectile_radius", three_d ? pb.radius : pb.upper_corner[0]);
    summary.set("hole_radius", open ? hole : 0.0);
    double min_radius = 1e300;
    for (unsigned int i = 0; i < sample.r.size(); ++i)
      if (sample.body[i] == projectile || sample.body[i] == target)
        min_radius = std::min(min_radius, sample.r[i]);
    summary.set("min_radius", min_radius);
    summary.set("crater_lip_height", lip);
    // The plug (the largest cluster that left the plate): its mass (r-z: the whole ring, 2 pi
    // times the per-radian mass; plane: per metre of depth) and axial speed.
    const double plug_mass = n_plate > 0 ? cluster_mass[plug] : 0.0;
    summary.set("plug_mass", (scene.axisymmetric() ? 2.0 * M_PI : symmetry_factor) * plug_mass);
    summary.set("plug_velocity", plug_mass > 0.0 ? cluster_momentum[plug] / plug_mass : 0.0);
    summary.set("plate_deflection", deflection);
    summary.set("perforated", perforated ? 1.0 : 0.0);
  }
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

  void analyse_fem(const scene::Scene &scene, const Parameters &analysis, const FemHistory &h,
                   base::Summary &summary)
  {
    const std::string &reference = analysis.reference;
    if (reference == "none" || h.time.empty())
      return;
    const unsigned int        b    = analysis.analysis_body(scene);
    const scene::BodyParameters &body = scene.bodies[b];
    const auto &m = scene.materials[scene.material_index(body.material)];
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
        const double p = analysis.pressure, nu = m.poisson_ratio, e = m.young_modulus;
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
  namespace
  {
    void analyse_plate_period(const scene::Scene &scene, const Parameters &analysis,
                              const GaugeSeries &gauges, base::Summary &summary)
    {
      const auto &time    = gauges.time;
      const auto &samples = gauges.samples;
      if (samples.empty())
        return;
      const auto & body   = scene.bodies[analysis.analysis_body(scene)];
      const auto   m      = materials::elastic_constants(scene.materials[scene.material_index(body.material)]);
      const double length = body.upper_corner[0] - body.lower_corner[0];
      const double height = body.upper_corner[1] - body.lower_corner[1];
      const double k = 1.875 / length, nu = m.poisson(), e = m.young();
      const double omega =
        std::sqrt(e * height * height * std::pow(k, 4) / (12.0 * body.density * (1.0 - nu * nu)));
      std::vector<double> crossings;
      for (std::size_t n = 1; n < time.size(); ++n)
        {
          const double a = samples[0][5 * (n - 1) + 1], b = samples[0][5 * n + 1];
          if (a < 0.0 && b >= 0.0)
            crossings.push_back(time[n - 1] + (time[n] - time[n - 1]) * (-a) / (b - a));
        }
      const double period =
        crossings.size() < 2 ? 0.0 : (crossings.back() - crossings.front()) / (crossings.size() - 1);
      summary.set_compared("period", period, 2.0 * M_PI / omega);
      double peak = 0.0;
      for (std::size_t n = 0; n < time.size(); ++n)
        peak = std::max(peak, std::abs(samples[0][5 * n + 1]));
      summary.set("tip_peak_velocity", peak);
      // The peak of the last whole half period (between the last two sign changes): against
      // tip_peak_velocity, how much of the motion is left (an elastic plate keeps it all).
      std::vector<std::size_t> changes;
      for (std::size_t n = 1; n < time.size(); ++n)
        if ((samples[0][5 * (n - 1) + 1] < 0.0) != (samples[0][5 * n + 1] < 0.0))
          changes.push_back(n);
      double last_peak = 0.0;
      if (changes.size() >= 2)
        for (std::size_t n = changes[changes.size() - 2]; n < changes.back(); ++n)
          last_peak = std::max(last_peak, std::abs(samples[0][5 * n + 1]));
      summary.set("tip_last_peak_velocity", last_peak);
    }
    void analyse_interface_wave(const Parameters &analysis, const GaugeSeries &gauges,
                                base::Summary &summary)
    {
      const double t0 = analysis.time_window[0], t1 = analysis.time_window[1];
      const auto &time = gauges.time;
      auto extreme = [&](const std::vector<double> &samples, const double from, const double to) {
        double best = 0.0;
        for (std::size_t n = 0; n < time.size(); ++n)
          if (time[n] >= from && time[n] < to && std::abs(samples[5 * n + 2]) > std::abs(best))
            best = samples[5 * n + 2];
        return best;
      };
      const double incident    = extreme(gauges.samples[0], 0.0, t0);
      const double reflected   = extreme(gauges.samples[0], t0, t1);
      const double transmitted = extreme(gauges.samples[1], 0.0, t1);
      summary.set("incident_stress", incident);
      summary.set("reflected_stress", reflected);
      summary.set("transmitted_stress", transmitted);
      summary.set("reflection", incident != 0.0 ? reflected / incident : 0.0);
      summary.set("transmission", incident != 0.0 ? transmitted / incident : 0.0);
    }
  } // namespace

  void analyse_taylor_bar(const scene::Scene &scene, const Parameters &analysis,
                          const ParticleSample &points, base::Summary &summary)
  {
    const unsigned int b = scene.body_index(analysis.body);
    const auto &       bar = scene.bodies[b];
    // A particle stands for the material half a spacing around it; FE nodes lie on the surface.
    const double margin = scene.mode == "sph" ? 0.5 * bar.spacing : 0.0;
    const double wall   = bar.lower_corner[1];
    double       top = -std::numeric_limits<double>::infinity(), bottom = -top;
    for (std::size_t k = 0; k < points.z.size(); ++k)
      if (points.body[k] == b)
        {
          top    = std::max(top, points.z[k]);
          bottom = std::min(bottom, points.z[k]);
        }
    // The largest axial extent (a bar that rebounded has left the wall; a particle's half
    // spacing does not reach below the wall).
    const double lower  = std::max(wall, bottom - margin);
    const double length = top + margin - lower;
    double       foot = 0.0, contact = 0.0;
    for (std::size_t k = 0; k < points.z.size(); ++k)
      if (points.body[k] == b)
        {
          if (points.z[k] - lower <= 0.1 * length)
            foot = std::max(foot, points.r[k] + margin);
          if (points.z[k] - wall <= margin + 1e-3 * bar.spacing)
            contact = std::max(contact, points.r[k] + margin);
        }
    summary.set("final_length", length);
    summary.set("foot_radius", foot);
    summary.set("contact_radius", contact);
    if (analysis.foot_radius > 0.0)
      summary.set("foot_radius_error", std::abs(foot - analysis.foot_radius) / analysis.foot_radius);
    if (analysis.final_length > 0.0)
      summary.set("final_length_error",
                  std::abs(length - analysis.final_length) / analysis.final_length);
  }

  void analyse(const scene::Scene &scene, const Parameters &analysis, const Record &record,
               base::Summary &summary)
  {
    if (analysis.reference == "taylor-bar" && record.particles)
      analyse_taylor_bar(scene, analysis, *record.particles, summary);
    if (record.profile)
      analyse_profile(scene, analysis, *record.profile, record.time, summary);
    if (analysis.reference == "interface-wave" && record.gauges)
      analyse_interface_wave(analysis, *record.gauges, summary);
    if (analysis.reference == "oscillating-plate" && record.gauges)
      analyse_plate_period(scene, analysis, *record.gauges, summary);
    if (analysis.reference == "penetration" && (record.cells || record.particles))
      analyse_penetration(scene, analysis, record.cells ? *record.cells : *record.particles, summary);
    if (record.fem && analysis.reference != "taylor-bar")
      analyse_fem(scene, analysis, *record.fem, summary);
  }
} // namespace sphfem::analysis
