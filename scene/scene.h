#pragma once
/**
 * @file scene/scene.h
 * What a scene describes, whatever the solver: the space dimension, the mode and the geometry,
 * the domain box, the materials and the bodies (scene/bodies.h). Everything else in a scene file
 * belongs to a module that declares, completes and checks its own entries beside the code that
 * uses them: a scene::Entries (in deal.II's ParameterAcceptor spirit) of run/ (Time, Output),
 * sph/ (SPH), fem/ (FEM), coupling/ (Hybrid) and analysis/ (Analysis). Scene::read() declares
 * the scene's entries and every module's, reads the file (base/scene.h: every error names the
 * file, the line and the entry), and checks in two rounds: the settings first (the top-level
 * entries and each module's own subsection), then the bodies and materials (the scene's rules,
 * then each module's rules on them: a hybrid zone that must cross a body is coupling/'s rule).
 */
#include <base/scene.h>
#include <materials/parameters.h>
#include <scene/bodies.h>

#include <deal.II/base/function_parser.h>

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace sphfem::scene
{
  /// The domain box with one boundary type per face (the particles' walls, axis, periodic faces).
  struct DomainParameters
  {
    std::vector<double>      lower_corner{0.0};
    std::vector<double>      upper_corner{1.0};
    std::vector<std::string> lower_boundary{"free"};
    std::vector<std::string> upper_boundary{"free"};

    void declare(base::ParameterRegistry &registry);
  };

  class Entries;

  struct Scene
  {
    unsigned int dimension = 1;
    std::string  mode      = "sph";
    std::string  geometry  = "plane";

    DomainParameters                            domain;
    std::vector<materials::MaterialParameters> materials;
    std::vector<BodyParameters>                 bodies;

    /// The most lattice points the scene's bodies may hold together (their boxes counted before
    /// anything is allocated); 0: the memory available (/proc/meminfo) over
    /// scene::bytes_per_lattice_point. The command line's --max-particles sets it.
    double max_points = 0.0;

    std::string scene_name;      ///< the file's name without folder and extension
    std::string scene_file;      ///< as given
    std::string used_parameters; ///< every entry as used, in PRM format

    /**
     * Reads and checks a scene with the entries of `modules` (which must outlive the call);
     * throws base::InputError with FILE:LINE: ENTRY: reason.
     */
    void read(const std::string &file, const std::vector<std::string> &overrides,
              const std::vector<Entries *> &modules);
    /// Writes a complete default scene with the modules' entries, every entry documented.
    void print_defaults(std::ostream &out, const std::vector<Entries *> &modules);

    unsigned int material_index(const std::string &name) const;
    unsigned int body_index(const std::string &name) const;
    const materials::MaterialParameters &material_of(const BodyParameters &body) const
    {
      return materials[material_index(body.material)];
    }
    bool axisymmetric() const
    {
      return geometry == "axisymmetric";
    }
    /// The directory of the scene file (relative paths in the scene are taken from there).
    std::string scene_directory() const;
    /// The bond group of every body: bodies welded together ('Welded to') share one; pairs of
    /// particles of different groups touch in compression only.
    std::vector<unsigned int> bond_groups() const;
    /// The smallest and the largest spacing of the bodies.
    double min_spacing() const;
    double max_spacing() const;

  private:
    void declare(base::ParameterRegistry &registry, const std::vector<std::string> &material_names,
                 const std::vector<std::string> &body_names, const std::vector<Entries *> &modules);
    void complete(const base::SceneFile &file);
    void check_settings(const base::SceneFile &file) const;
    void check_bodies(const base::SceneFile &file) const;
    /// max_points, or what the memory available holds.
    double point_limit() const;
  };

  /**
   * A module's part of the scene file. declare() binds each entry to a variable of the module
   * (the variable's value is the default); the checks throw through base::SceneFile::fail().
   */
  class Entries
  {
  public:
    virtual ~Entries() = default;
    /// Declares the module's own subsections (`scene` has its materials and bodies sized and
    /// named already).
    virtual void declare(base::ParameterRegistry &registry, const Scene &scene) = 0;
    /// Declares the module's entries of body `body`, inside its subsection Bodies/<name>.
    virtual void declare_body(base::ParameterRegistry &registry, unsigned int body);
    /// After the file is read: what the entries imply (one-value defaults for every direction).
    virtual void complete(const Scene &scene, const base::SceneFile &file);
    /// Rules on the module's own entries and on the top-level settings (first round).
    virtual void check_settings(const Scene &scene, const base::SceneFile &file) const;
    /// Rules on the bodies and materials as the module uses them (second round).
    virtual void check_bodies(const Scene &scene, const base::SceneFile &file) const;
  };

  /// Splits at `separator`, dropping blank items.
  std::vector<std::string> split(const std::string &text, char separator);
  /// A 2-component function of x, y (and t) from "expr; expr"; throws std::invalid_argument.
  std::unique_ptr<dealii::FunctionParser<2>> parse_vector_function(const std::string &text,
                                                                    bool time_dependent);
} // namespace sphfem::scene
