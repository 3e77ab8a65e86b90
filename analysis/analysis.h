#pragma once
/**
 * @file analysis/analysis.h
 * Figures of a finished run against the scene's reference solution ('Analysis/Reference'),
 * added to `summary.json`: the run loop hands over the solver's record (analysis/record.h) and
 * analyse() picks what applies. Pure functions of the recorded data, whichever solver made it.
 *
 * From the particles' x profile:
 * - riemann: the exact solution of the shock tube (analytic/riemann_exact.h) between the left
 *   and right bodies' states. `l1_density`, `l1_velocity`, `l1_pressure` are volume-weighted mean
 *   absolute errors sum_i V_i |q_i - q(x_i)| / sum_i V_i over the particles in the window;
 *   `shock_position` and `contact_position` are where the (x-binned) density crosses the middle
 *   of the jump, with the exact values beside them.
 * - noh: planar Noh against a wall at the domain's lower x face: `post_shock_density` is the
 *   mean density between 25 % and 75 % of the exact shock position t/3 (away from the
 *   wall-heating layer), `shock_position` where the density crosses the middle of the jump.
 * - plate-impact: the Hugoniot state behind the shock of a symmetric impact, and with strength
 *   the elastic precursor's speed and the HEL.
 *
 * From the particles in r-z:
 * - penetration (x = r, y = z, the projectile moving along -z or +z into the plate): figures of
 *   the crater and the projectile, with no reference values (the founding paper gives
 *   pictures only). The plate that remains is the largest cluster of plate particles, two being
 *   connected when closer than 1.5 spacings (1.5 times the larger one's size where graded FE cells
 *   are coarser; an ejected plug, spall and spray are not the plate).
 *   `residual_velocity` (the projectile's centre-of-mass velocity along its initial direction),
 *   `projectile_head_radius` (its largest r), `hole_radius` (the smallest r of the remaining
 *   plate; 0: the plate still reaches to within one spacing of the axis), `crater_lip_height`
 *   (how far the remaining plate's highest particle has risen above the original impact face),
 *   `perforated` (1 if the hole is open and the projectile's tip is beyond the back face),
 *   `min_radius` (never < 0: the axis reflects), `closest_approach` (the smallest
 *   projectile-plate distance in plate spacings: the bodies touch in compression only),
 *   `plug_mass` (kg; the largest cluster that left the plate, in r-z the whole ring: 2 pi times
 *   the per-radian mass; plane strain: per metre of depth) and `plug_velocity` (its mean speed
 *   along the projectile's direction), `plate_deflection` (m: how far the remaining plate
 *   reaches beyond its original back face at the end time; a stopped projectile's permanent
 *   deflection once the plate has come to rest).
 *   In 3D (SPH; the projectile a cylinder, the plate normal to z) r is the distance from the
 *   projectile's axis, the clusters are connected in 3D, and symmetry planes double what they
 *   cut (the plug's mass); `residual_velocity` is along the initial direction of motion (turned
 *   by an 'Obliquity'), `residual_speed` the centre of mass' speed, `deflection_angle` (degrees)
 *   the angle it turned through (the velocity components normal to symmetry planes are the
 *   mirrored parts' and cancel), `hole_major_axis` and `hole_minor_axis` (m) the larger and the
 *   smaller extent, along x and y, of the hole through the remaining plate seen along z (its
 *   particles within one thickness of the original slab, as discs of 3/4 spacing; the distance
 *   of the particle centres across it, to within half a spacing), from where the projectile's
 *   initial path meets the impact face, and `hole_reaches_rim` (the hole is torn open to the
 *   plate's outline); the hole is open (for `perforated`) by r or by these axes.
 *
 * From the gauges' velocity and stress (SPH, hybrid):
 * - oscillating-plate: the period from the upward zero crossings of the first gauge's v_y,
 *   against thin-plate theory (below), the first and the last half period's peak velocity;
 * - interface-wave: R = reflected / incident (gauge 1), T = transmitted / incident (gauge 2),
 *   from the signed extreme of sigma_xx in the windows of 'Analysis/Time window'.
 *
 * From the FE probes and walls (FEM):
 * - plane-wave: a pulse passes gauges 1 and 2. Its arrival at a gauge is the centroid in time
 *   of the gauge's x-velocity, t_c = int t v dt / int v dt; `wave_speed` = (x2 - x1) / (t_c2 -
 *   t_c1) against c_L = sqrt((lambda + 2G)/rho); `amplitude_loss` = 1 - max v2 / max v1.
 * - bar-wall: the bar's rigid wall pushes while the bar is in contact. `contact_time` is when
 *   the wall force drops to zero for good, against 2L/c_L; `contact_stress` the mean wall force
 *   over the middle half of the contact divided by the face area (per metre in plane strain,
 *   per radian R^2/2 in r-z), against rho c_L v0.
 * - oscillating-plate: the period of u_y at gauge 1 (mean spacing of its upward zero crossings)
 *   against 2 pi / omega, omega^2 = E H^2 k^4 / (12 rho (1 - nu^2)), k L = 1.875 (DESIGN.md §8).
 * - lame: u_r at every gauge at the end against the plane-strain Lame solution of a cylinder
 *   a <= r <= b under internal pressure p: u_r = p a^2 (1 + nu) ((1 - 2 nu) r + b^2 / r) /
 *   (E (b^2 - a^2)); `lame_displacement_error` is the largest error relative to u_r(a).
 */
#include <analysis/parameters.h>
#include <analysis/record.h>
#include <base/output.h>
#include <scene/scene.h>

#include <vector>

namespace sphfem::analysis
{
  /// Every analysis that applies to the scene's reference and the record.
  void analyse(const scene::Scene &scene, const Parameters &analysis, const Record &record,
               base::Summary &summary);

  void analyse_profile(const scene::Scene &scene, const Parameters &analysis, const Profile &profile,
                       double t, base::Summary &summary);
  void analyse_penetration(const scene::Scene &scene, const Parameters &analysis,
                           const ParticleSample &sample, base::Summary &summary);
  void analyse_fem(const scene::Scene &scene, const Parameters &analysis, const FemHistory &history,
                   base::Summary &summary);

  /// Centroid in time of a signal, int t s dt / int s dt (trapezoid rule).
  double signal_centroid(const std::vector<double> &t, const std::vector<double> &s);
  /// Mean spacing of the upward zero crossings of s(t) (linear interpolation); 0 if fewer than 2.
  double mean_period(const std::vector<double> &t, const std::vector<double> &s);
} // namespace sphfem::analysis
