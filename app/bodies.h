#pragma once
/**
 * @file app/bodies.h
 * The geometry of the scene's bodies: which points a body's region holds (its shape minus the
 * bodies it carves out), and the lattice points that fill it.
 */
#include <app/scene_parameters.h>

#include <array>
#include <vector>

namespace sphfem::app
{
  using Point3 = std::array<double, 3>;

  /// Whether x lies in the body's shape (ignoring carve-outs).
  bool inside_shape(const BodyParameters &body, const Point3 &x, unsigned int dim);

  /// Whether x lies in body b's region: its shape minus the shapes it carves out.
  bool inside_body(const SceneParameters &scene, unsigned int b, const Point3 &x);

  /// The lattice points origin + (k + 1/2) spacing inside body b's region.
  std::vector<Point3> fill_body(const SceneParameters &scene, unsigned int b);
} // namespace sphfem::app
