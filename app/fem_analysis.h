#pragma once
/**
 * @file app/fem_analysis.h
 * Figures of a finished FEM run against the scene's reference, from the gauge histories
 * (pure functions of the recorded time series, so that they are tested on their own).
 *
 * plane-wave: a pulse passes gauges 1 and 2. Its arrival at a gauge is the centroid in time of
 *   the gauge's x-velocity, t_c = int t v dt / int v dt; `wave_speed` = (x2 - x1) / (t_c2 - t_c1)
 *   against c_L = sqrt((lambda + 2G)/rho) (`wave_speed_error`, relative); `amplitude_loss` =
 *   1 - max v at gauge 2 / max v at gauge 1.
 * bar-wall: the bar's rigid wall pushes while the bar is in contact. `contact_time` is when the
 *   wall force drops to zero for good, against 2L/c_L; `contact_stress` the mean wall force over
 *   the middle half of the contact divided by the face area (per metre in plane strain, per
 *   radian R^2/2 in r-z), against rho c_L v0.
 * oscillating-plate: the period of u_y at gauge 1 (mean spacing of its upward zero crossings)
 *   against 2 pi / omega, omega^2 = E H^2 k^4 / (12 rho (1 - nu^2)), k L = 1.875 (DESIGN.md §8).
 * lame: u_r at every gauge at the end against the plane-strain Lame solution of a cylinder
 *   a <= r <= b under internal pressure p: u_r = p a^2 (1 + nu) ((1 - 2 nu) r + b^2 / r) /
 *   (E (b^2 - a^2)); `lame_displacement_error` is the largest error relative to u_r(a).
 */
#include <app/scene_parameters.h>
#include <base/output.h>

#include <vector>

namespace sphfem::app
{
  /// Every step's record: time, then per gauge (u_x, u_y, v_x, v_y), then per body wall force.
  struct FemHistory
  {
    unsigned int        n_gauges = 0, n_bodies = 0;
    std::vector<double> gauge_x, gauge_y; ///< the gauges' node positions
    std::vector<double> time;
    std::vector<std::vector<double>> gauge; ///< [gauge][step*4 + k], k: u_x u_y v_x v_y
    std::vector<std::vector<double>> wall;  ///< [body][step]
  };

  /// Centroid in time of a signal, int t s dt / int s dt (trapezoid rule).
  double signal_centroid(const std::vector<double> &t, const std::vector<double> &s);
  /// Mean spacing of the upward zero crossings of s(t) (linear interpolation); 0 if fewer than 2.
  double mean_period(const std::vector<double> &t, const std::vector<double> &s);

  void analyse_fem(const SceneParameters &scene, const FemHistory &history, base::Summary &summary);
} // namespace sphfem::app
