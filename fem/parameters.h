#pragma once
/**
 * @file fem/parameters.h
 * The finite elements' entries: subsection FEM (element degree, time-step factor, mass
 * damping), the meshing entries of each body (a Gmsh file or a graded box), and the rules a
 * scene must obey to be meshed (Mode = fem; the FE region of Mode = hybrid shares the FEM
 * subsection's rules).
 */
#include <scene/scene.h>

#include <map>
#include <string>
#include <vector>

namespace sphfem::fem
{
  struct FemEntries
  {
    unsigned int degree       = 1;
    double       cfl          = 0.8;
    double       mass_damping = 0.0;
    // The large-deformation solid (fem/solid.h)
    std::string solid                 = "auto";
    std::string integration           = "one-point";
    std::string hourglass             = "viscous";
    double      hourglass_coefficient = 0.1;
    double      linear_viscosity      = 0.06;
    double      quadratic_viscosity   = 1.5;
    unsigned int subcycles            = 1; ///< the solid's most substeps a step (1: none)
    // Contact and erosion of the large-deformation solid
    std::string contact                = "none";
    double      contact_stiffness      = 0.5;
    double      friction_coefficient   = 0.0;
    bool        erosion                = false;
    bool        erosion_on_failure     = true;
    double      erosion_plastic_strain = 0.0;
    double      erosion_time_step      = 0.0;
    double      erosion_damage         = 0.0;
    double      erosion_pressure       = 0.0;

    void declare(base::ParameterRegistry &registry);
  };

  /// How a body is meshed.
  struct BodyMeshEntries
  {
    std::string              mesh_file;
    std::string              mesh_boundaries;
    std::vector<double>      grading{1.0};
    std::vector<std::string> fine_end{"lower"};
    std::vector<double>      fine_length{0.0};
  };

  struct Parameters : scene::Entries
  {
    FemEntries                   fem;
    std::vector<BodyMeshEntries> bodies;

    void declare(base::ParameterRegistry &registry, const scene::Scene &scene) override;
    void declare_body(base::ParameterRegistry &registry, unsigned int body) override;
    void complete(const scene::Scene &scene, const base::SceneFile &file) override;
    void check_settings(const scene::Scene &scene, const base::SceneFile &file) const override;
    void check_bodies(const scene::Scene &scene, const base::SceneFile &file) const override;

  private:
    void check_contact_and_erosion(const scene::Scene &scene, const base::SceneFile &file) const;
  };

  /// Whether Mode = fem runs the large-deformation solid (fem/solid.h): 'FEM/Solid' says so, or
  /// it is auto and some material is not a linear-elastic one without strength.
  bool uses_solid(const scene::Scene &scene, const Parameters &parameters);

  /// A mesh body's 'Mesh boundaries' as tag -> condition; throws std::invalid_argument.
  std::map<unsigned int, std::string> mesh_boundary_conditions(const BodyMeshEntries &body);
} // namespace sphfem::fem
