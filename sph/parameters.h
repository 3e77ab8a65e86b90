#pragma once
/**
 * @file sph/parameters.h
 * The particle solver's entries: subsection SPH (the Riemann-SPH scheme: reconstruction,
 * limiter, dissipation, impedance, smoothing, time step, the tensile-instability remedy, the
 * corrected forces), the bodies' 'Position noise', and the rules a scene must obey to be run
 * with particles (Mode = sph, and the SPH zone of Mode = hybrid).
 */
#include <scene/scene.h>
#include <sph/riemann_hydro.h>

#include <string>
#include <vector>

namespace sphfem::sph
{
  struct SchemeEntries
  {
    std::string  reconstruction             = "second-order";
    std::string  limiter                    = "van-leer";
    std::string  dissipation                = "full";
    std::string  impedance                  = "acoustic";
    unsigned int shock_passes               = 3;
    double       shock_switch               = 0.0;
    double       smoothing_factor           = 1.2;
    double       cfl                        = 0.3;
    double       density_change             = 0.05;
    double       artificial_stress          = 0.0;
    double       artificial_stress_exponent = 4.0;
    bool         corrected_forces           = false;
    bool         corrected_continuity       = false;
    double       neighbour_skin             = 0.3;
    /// On MPI: the partition is made again when the largest rank holds more than
    /// (1 + this) times the mean number of particles.
    double       rebalance_threshold        = 0.1;

    void             declare(base::ParameterRegistry &registry);
    SchemeParameters to_scheme() const;
    std::string      describe() const;
  };

  struct Parameters : scene::Entries
  {
    SchemeEntries       scheme;
    std::vector<double> position_noise; ///< per body

    void declare(base::ParameterRegistry &registry, const scene::Scene &scene) override;
    void declare_body(base::ParameterRegistry &registry, unsigned int body) override;
    void check_settings(const scene::Scene &scene, const base::SceneFile &file) const override;
    void check_bodies(const scene::Scene &scene, const base::SceneFile &file) const override;
  };

  /// Whether the lattice points of body `body` that become particles lie inside the domain box
  /// (every face, free ones too; fails naming the body's corner otherwise).
  /// Refuses Mode = hybrid on more than one MPI rank, and Mode = sph on more ranks than the
  /// scene has particles (FILE:LINE of 'Mode').
  void check_one_rank(const scene::Scene &scene, const base::SceneFile &file);

  void check_inside_domain(const scene::Scene &scene, const base::SceneFile &file,
                           unsigned int body, const std::vector<scene::Point3> &points);
} // namespace sphfem::sph
