#pragma once
/**
 * @file app/case_analysis.h
 * Figures of a finished run against the scene's reference solution, added to `summary.json`.
 *
 * riemann: the exact solution of the shock tube (analytic/riemann_exact.h) between the left and
 *   right bodies' states. `l1_density`, `l1_velocity`, `l1_pressure` are volume-weighted mean
 *   absolute errors sum_i V_i |q_i - q(x_i)| / sum_i V_i over the particles in the window;
 *   `shock_position` and `contact_position` are where the (x-binned) density crosses the middle
 *   of the jump, with the exact values beside them.
 * noh: planar Noh against a wall at the lower x face: `post_shock_density` is the mean density
 *   between 25 % and 75 % of the exact shock position t/3 (away from the wall-heating layer),
 *   `shock_position` where the density crosses the middle of the jump.
 * penetration (2D, x = r, y = z, the projectile moving along -z or +z into the plate): figures of
 *   the crater and the projectile, with no reference values (the founding paper gives
 *   pictures only). The plate that remains is the largest cluster of plate particles, two being
 *   connected when closer than 1.5 spacings (an ejected plug, spall and spray are not the plate).
 *   - `residual_velocity`: the projectile's centre-of-mass velocity along its initial direction;
 *   - `projectile_head_radius`: the largest r of a projectile particle;
 *   - `hole_radius`: the smallest r of the remaining plate (0: no open hole, i.e. the plate
 *     still reaches to within one spacing of the axis);
 *   - `crater_lip_height`: how far the remaining plate's highest particle has risen above the
 *     original impact face (the raised lip);
 *   - `perforated`: 1 if the hole is open and the projectile's tip is beyond the back face;
 *   - `min_radius`: the smallest r of any particle (never < 0: the axis reflects);
 *   - `closest_approach`: the smallest projectile-plate particle distance, in plate spacings
 *     (the bodies touch in compression only and must not interpenetrate).
 */
#include <app/scene_parameters.h>
#include <base/output.h>

#include <vector>

namespace sphfem::app
{
  /// The x-profile of the particles: one entry per real particle.
  struct Profile
  {
    std::vector<double> x, density, velocity, pressure, volume;
    std::vector<double> stress_xx; ///< longitudinal stress p - S_xx, compression positive (Pa)
    double              bin_width = 0.0; ///< width of the bins for front positions (2D/3D), 0: none
  };

  void analyse(const SceneParameters &scene, const Profile &profile, double t, base::Summary &summary);

  /// The particles of a 2D run, for the penetration figures.
  struct ParticleSample
  {
    std::vector<double>       r, z, v_r, v_z, mass;
    std::vector<unsigned int> body;
  };

  void analyse_penetration(const SceneParameters &scene, const ParticleSample &sample,
                           base::Summary &summary);
} // namespace sphfem::app
