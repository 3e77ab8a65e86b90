#pragma once
/**
 * @file coupling/parameters.h
 * The hybrid's entries (subsection Hybrid): where the bodies are SPH particles (the SPH zone),
 * the interface layer's thickness, where its forces go back and where its stress comes from;
 * the adaptive hybrid's conversion; and the rules of a hybrid scene: the zone must cross every body it cuts from face to face on
 * the body's lattice, and what lies outside it must be an elastic solid box.
 */
#include <scene/scene.h>

#include <string>
#include <vector>

namespace sphfem::coupling
{
  struct HybridParameters : scene::Entries
  {
    std::vector<double> zone_lower{0.0, 0.0};
    std::vector<double> zone_upper{0.0, 0.0};
    double              layer_thickness  = 1.0; ///< in kernel supports 2 h
    std::string         force_return     = "face";
    std::string         interface_stress = "fe";
    unsigned int        particles_per_edge = 1; ///< Mode = adaptive: a converted element's n
    bool                tie_converted      = false; ///< Mode = adaptive: tie new particles to the solid
    double              conversion_buffer  = 0.0;   ///< Mode = adaptive: converts with an element (m)

    void declare(base::ParameterRegistry &registry, const scene::Scene &scene) override;
    void check_settings(const scene::Scene &scene, const base::SceneFile &file) const override;
    void check_bodies(const scene::Scene &scene, const base::SceneFile &file) const override;

    /// Whether x lies inside the SPH zone.
    bool in_zone(const scene::Point3 &x) const;
    /// Distance of x from the SPH zone (0 inside).
    double distance_to_zone(const scene::Point3 &x) const;

  private:
    /// The rules for a body that reaches out of the zone.
    void check_body(const scene::Scene &scene, const base::SceneFile &file, unsigned int body,
                    bool inside) const;
    /// The zone's cut through a body it holds in part: from face to face in one direction, and
    /// on the body's lattice in the other (the pieces outside it are boxes that do not overlap).
    void check_zone_cut(const scene::Scene &scene, const base::SceneFile &file, unsigned int body) const;
  };
} // namespace sphfem::coupling
