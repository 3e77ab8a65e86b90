#pragma once
/**
 * @file scene/bodies.h
 * A body of the scene (subsection Bodies/<name>): its region (a box, a ball or a mesh), the
 * lattice that fills it, its material, initial state and the conditions on its faces; every
 * entry with its SI unit. The solvers read a body in their own way (particles on the lattice
 * points, elements of the lattice spacing); what only one solver needs it declares itself in the
 * body's subsection (scene::Entries::declare_body()).
 */
#include <base/scene.h>

#include <array>
#include <string>
#include <vector>

namespace sphfem::scene
{
  using Point3 = std::array<double, 3>;
  struct Scene;

  struct BodyParameters
  {
    std::string              name;
    std::string              material;
    std::string              shape = "box";
    std::vector<double>      lower_corner{0.0};
    std::vector<double>      upper_corner{1.0};
    std::vector<double>      center{0.0};
    double                   radius = 0.0;
    std::vector<std::string> carve_out;
    std::vector<std::string> welded_to;
    bool                     fixed   = false;
    double                   spacing = 0.01;
    std::vector<double>      lattice_origin{0.0};
    double                   density  = 1.0;
    double                   pressure = 0.0;
    std::vector<double>      velocity{0.0};
    std::string              velocity_function;
    std::vector<std::string> lower_faces{"free"};
    std::vector<std::string> upper_faces{"free"};
    std::string              traction = "0; 0";
    double                   obliquity = 0.0; ///< degrees about the y axis through Center (3D)

    /// The rotation of 'Obliquity' applied to a vector (3D; the identity otherwise): about the
    /// y axis, turning +z towards +x.
    Point3 rotated(const Point3 &v, unsigned int dim) const;
    /// The body's initial velocity: 'Velocity' turned with the body.
    Point3 initial_velocity(unsigned int dim) const;

    /// Declares the entries in the registry's current subsection.
    void declare(base::ParameterRegistry &registry);
    /// A one-value default holds that value in every direction.
    void complete(const base::SceneFile &file, unsigned int dimension);
    /// The rules of the body's own entries in any mode.
    void check(const Scene &scene, const base::SceneFile &file) const;
    /// "Bodies/<name>/" + entry: the entry's path for messages.
    std::string path(const std::string &entry) const
    {
      return "Bodies/" + name + "/" + entry;
    }
  };

  /// Whether x lies in the body's shape (ignoring carve-outs).
  bool inside_shape(const BodyParameters &body, const Point3 &x, unsigned int dim);

  /// Whether x lies in body b's region: its shape minus the shapes it carves out.
  bool inside_body(const Scene &scene, unsigned int b, const Point3 &x);

  /// The lattice points origin + (k + 1/2) spacing inside body b's region.
  std::vector<Point3> fill_body(const Scene &scene, unsigned int b);

  /// How many lattice points fill_body() visits for body b (its bounding box's lattice, a
  /// floating-point count: it may exceed every integer type for a mistyped corner).
  double lattice_box_points(const Scene &scene, unsigned int b);

  /// The memory a lattice point costs a run (bytes), rounded up from the paper's case: an SPH
  /// particle 2.7 kB (resident memory at 7,200 and 28,800 particles), an FE node with its cell
  /// 2.4 kB.
  constexpr double bytes_per_lattice_point = 3000.0;

  /// Whether two bodies' shapes (not their lattices) overlap by more than round-off, ignoring
  /// the parts that carve-outs remove from either: sampled on a grid of the shapes' common
  /// bounding box, so an overlap thinner than the lattice spacing is found too.
  bool shapes_overlap(const Scene &scene, unsigned int a, unsigned int b);
} // namespace sphfem::scene
