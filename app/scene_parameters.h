#pragma once
/**
 * @file app/scene_parameters.h
 * Everything a scene file says, declared with its documentation (SI unit and allowed range),
 * read from a SceneFile and checked. Each concern has its own small struct; materials and bodies
 * are collections whose names the scene chooses:
 *
 *   subsection Materials
 *     subsection gas          # any name
 *       set Equation of state = ideal-gas
 *       ...
 *   subsection Bodies
 *     subsection left         # any name
 *       set Material = gas
 *       ...
 */
#include <base/scene.h>
#include <materials/elastic.h>
#include <sph/riemann_hydro.h>

#include <deal.II/base/function_parser.h>

#include <array>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace sphfem::app
{
  struct MaterialParameters
  {
    std::string name;
    std::string equation_of_state = "ideal-gas";
    double      gamma             = 1.4;
    double      reference_density = 7900.0;
    double      bulk_sound_speed  = 4570.0;
    double      hugoniot_slope    = 1.49;
    double      grueneisen        = 1.93;
    double      young_modulus     = 0.0;
    double      poisson_ratio     = 0.0;
    std::string strength          = "none";
    double      shear_modulus     = 0.0;
    double      yield_stress      = 0.0;
    // Johnson-Cook flow stress (defaults: OFHC copper, DESIGN.md section 4)
    double jc_a = 90e6, jc_b = 292e6, jc_n = 0.31, jc_c = 0.025, jc_m = 1.09;
    double reference_strain_rate = 1.0;
    double room_temperature      = 293.0;
    double melting_temperature   = 1356.0;
    double specific_heat         = 0.0;
    double taylor_quinney        = 0.9;
    // Failure
    std::string failure        = "none";
    double      minimum_pressure = -1e30;
    double      failure_strain = 0.0;
    std::vector<double> jc_fracture{0.54, 4.89, -3.03, 0.014, 1.12};

    void declare(base::ParameterRegistry &registry);
  };

  struct BodyParameters
  {
    std::string         name;
    std::string         material;
    std::string         shape = "box";
    std::vector<double> lower_corner{0.0};
    std::vector<double> upper_corner{1.0};
    std::vector<double> center{0.0};
    double              radius = 0.0;
    std::vector<std::string> carve_out;
    std::vector<std::string> welded_to;
    bool                     fixed = false;
    double              spacing = 0.01;
    std::vector<double> lattice_origin{0.0};
    double              position_noise = 0.0;
    double              density  = 1.0;
    double              pressure = 0.0;
    std::vector<double> velocity{0.0};
    std::string         velocity_function;
    // FEM meshing and boundary conditions
    std::string              mesh_file;
    std::string              mesh_boundaries;
    std::vector<double>      grading{1.0};
    std::vector<std::string> fine_end{"lower"};
    std::vector<std::string> lower_faces{"free"};
    std::vector<std::string> upper_faces{"free"};
    std::string              traction = "0; 0";

    void declare(base::ParameterRegistry &registry);
  };

  struct FemEntries
  {
    unsigned int degree       = 1;
    double       cfl          = 0.8;
    double       mass_damping = 0.0;

    void declare(base::ParameterRegistry &registry);
  };

  struct DomainParameters
  {
    std::vector<double>      lower_corner{0.0};
    std::vector<double>      upper_corner{1.0};
    std::vector<std::string> lower_boundary{"free"};
    std::vector<std::string> upper_boundary{"free"};

    void declare(base::ParameterRegistry &registry);
  };

  struct TimeParameters
  {
    double       end_time  = 1.0;
    unsigned int max_steps = 10000000;

    void declare(base::ParameterRegistry &registry);
  };

  struct OutputParameters
  {
    double snapshot_interval = 0.0;
    bool   write_snapshots   = true;
    double progress_interval = 5.0;
    std::vector<double> picture_times;
    std::string         picture_field = "density";
    double              checkpoint_interval = 0.0;
    unsigned int        history_every       = 10;

    void declare(base::ParameterRegistry &registry);
  };

  struct SchemeEntries
  {
    std::string  reconstruction   = "second-order";
    std::string  limiter          = "van-leer";
    std::string  dissipation      = "full";
    std::string  impedance        = "acoustic";
    unsigned int shock_passes     = 3;
    double       shock_switch     = 0.0;
    double       smoothing_factor = 1.2;
    double       cfl              = 0.3;
    double       density_change   = 0.05;
    double       artificial_stress = 0.0;
    double       artificial_stress_exponent = 4.0;
    bool         corrected_forces = false;

    void                  declare(base::ParameterRegistry &registry);
    sph::SchemeParameters to_scheme() const;
    std::string           describe() const;
  };

  /// Mode = hybrid: where the bodies are SPH and how thick the interface layer is.
  struct HybridParameters
  {
    std::vector<double> zone_lower{0.0, 0.0};
    std::vector<double> zone_upper{0.0, 0.0};
    double              layer_thickness = 1.0; ///< in kernel supports 2 h
    std::string         force_return    = "face";
    std::string         interface_stress = "fe";

    void declare(base::ParameterRegistry &registry);
  };

  struct AnalysisParameters
  {
    std::string         reference  = "none";
    std::string         left_body  = "left";
    std::string         right_body = "right";
    std::vector<double> window{0.0, 1.0};
    std::string         body;
    std::string         gauge_points;
    double              pressure = 0.0;
    std::string         projectile = "projectile";
    std::string         target     = "plate";
    std::vector<double> time_window{0.0, 0.0};

    void declare(base::ParameterRegistry &registry);
  };

  struct SceneParameters
  {
    unsigned int dimension = 1;
    std::string  mode      = "sph";
    std::string  geometry  = "plane";

    TimeParameters                  time;
    OutputParameters                output;
    SchemeEntries                   scheme;
    FemEntries                      fem;
    DomainParameters                domain;
    AnalysisParameters              analysis;
    HybridParameters                hybrid;
    std::vector<MaterialParameters> materials;
    std::vector<BodyParameters>     bodies;

    std::string scene_name;
    std::string scene_file;

    /// Reads and checks a scene; throws base::InputError with FILE:LINE: ENTRY: reason.
    static SceneParameters read(const std::string &file, const std::vector<std::string> &overrides);
    /// Writes a complete default scene, every entry documented.
    static void print_defaults(std::ostream &out);
    /// The parameters as used, in PRM format.
    std::string used_parameters;

    unsigned int material_index(const std::string &name) const;
    unsigned int body_index(const std::string &name) const;
    /// The directory of the scene file (relative paths in the scene are taken from there).
    std::string scene_directory() const;
    /// 'Analysis/Gauge points' as points ("x, y; x, y; ...").
    std::vector<std::vector<double>> gauges() const;
    /// The bond group of every body: bodies welded together ('Welded to') share one; pairs of
    /// particles of different groups touch in compression only.
    std::vector<unsigned int> bond_groups() const;
    /// Mode = hybrid: whether x lies inside 'Hybrid/SPH zone'.
    bool in_sph_zone(const std::array<double, 3> &x) const;
    /// Index of 'Analysis/Body' (the first body if it is empty).
    unsigned int analysis_body() const;

  private:
    void declare(base::ParameterRegistry &registry,
                 const std::vector<std::string> &material_names,
                 const std::vector<std::string> &body_names);
    void broadcast_defaults(const base::SceneFile &scene);
    void validate(const base::SceneFile &scene) const;
    void validate_hybrid_body(const base::SceneFile &   scene,
                              const BodyParameters &    body,
                              const MaterialParameters &material) const;
    void validate_fem_body(const base::SceneFile &   scene,
                           const BodyParameters &    body,
                           const MaterialParameters &material) const;
  };

  /**
   * The small-strain elastic constants of a material: E and nu of a linear-elastic one; for a
   * Mie-Gruneisen solid K = rho0 c0^2 and G its shear modulus (the hybrid's FE far field).
   */
  materials::LinearElastic elastic_constants(const MaterialParameters &material);

  /// The strength and failure model a material's entries describe (a linear-elastic material
  /// without a strength entry is elastic with G = E / (2 (1 + nu)) in SPH).
  materials::StrengthModel strength_model(const MaterialParameters &material);

  /// Splits at `separator`, dropping blank items.
  std::vector<std::string> split(const std::string &text, char separator);
  /// A 2-component function of x, y (and t) from "expr; expr"; throws std::invalid_argument.
  std::unique_ptr<dealii::FunctionParser<2>> parse_vector_function(const std::string &text,
                                                                    bool time_dependent);
  /// A mesh body's 'Mesh boundaries' as tag -> condition; throws std::invalid_argument.
  std::map<unsigned int, std::string> mesh_boundary_conditions(const BodyParameters &body);
} // namespace sphfem::app
