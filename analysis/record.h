#pragma once
/**
 * @file analysis/record.h
 * What a run hands to the case analyses at its end (run/solver.h: Solver::record()): plain data,
 * whichever solver recorded it. Each part is there when the solver has it: the particles' x
 * profile and their r-z sample (particle solvers), the gauge histories of velocity and stress
 * (SPH in 2D, hybrid), the FE probes' and walls' histories (FEM). The histories' CSV files
 * are written here too, whichever solver recorded them.
 */
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace sphfem::analysis
{
  /// The x-profile of the particles: one entry per real particle.
  struct Profile
  {
    std::vector<double> x, density, velocity, pressure, volume;
    std::vector<double> stress_xx; ///< longitudinal stress p - S_xx, compression positive (Pa)
    double              bin_width = 0.0; ///< width of the bins for front positions (2D/3D), 0: none
  };

  /// The particles of a 2D run (x = r, y = z in r-z), for the penetration figures; of a 3D run
  /// r and z are the distance from the z axis through x = y = 0 and z (the analysis measures
  /// from the projectile's axis, from `position`).
  struct ParticleSample
  {
    std::vector<double>       r, z, v_r, v_z, mass;
    /// 3D: every sample's (x, y, z) and velocity; empty in 2D.
    std::vector<std::array<double, 3>> position, velocity;
    std::vector<unsigned int> body;
    /// A sample's own size (m) where it may be coarser than its body's spacing (graded FE
    /// cells: the longest edge; 0: at the spacing); empty: every sample at it.
    std::vector<double> size;
    /// The body index an eroded FE cell of body b carries (it belongs to no body's shape).
    static unsigned int eroded_body(const unsigned int b)
    {
      return (1u << 30) + b;
    }
  };

  /// Every gauge's v_x, v_y, sigma_xx, sigma_yy, sigma_xy at each recorded time.
  struct GaugeSeries
  {
    std::vector<double>              time;
    std::vector<std::vector<double>> samples; ///< [gauge][5 * n + k]
  };

  /// Every FE step's record: time, then per gauge (u_x, u_y, v_x, v_y), then per body wall force.
  struct FemHistory
  {
    unsigned int        n_gauges = 0, n_bodies = 0;
    std::vector<double> gauge_x, gauge_y; ///< the gauges' node positions
    std::vector<double> time;
    std::vector<std::vector<double>> gauge; ///< [gauge][step*4 + k], k: u_x u_y v_x v_y
    std::vector<std::vector<double>> wall;  ///< [body][step]
  };

  /// gauges.csv (every gauge: vx, vy, sxx, syy, sxy per time) and gauge_velocity.csv (the
  /// first gauge's velocity history: t, v_x, v_y), written atomically into `directory`.
  void write_gauges(const std::string &directory, const GaugeSeries &gauges);

  /// gauges.csv of an FE run: time, every gauge's u_x, u_y, v_x, v_y, every body's wall force.
  void write_fem_history(const std::string &directory, const FemHistory &history,
                         const std::vector<std::string> &body_names);

  struct Record
  {
    double                        time = 0.0; ///< the end time
    std::optional<Profile>        profile;
    std::optional<ParticleSample> particles;
    std::optional<ParticleSample> cells; ///< FE cells (centroids), where the analysis prefers them
    std::optional<GaugeSeries>    gauges;
    std::optional<FemHistory>     fem;
  };
} // namespace sphfem::analysis
