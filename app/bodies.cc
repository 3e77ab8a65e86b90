#include <app/bodies.h>

#include <cmath>

namespace sphfem::app
{
  bool inside_shape(const BodyParameters &body, const Point3 &x, const unsigned int dim)
  {
    if (body.shape == "box")
      {
        for (unsigned int d = 0; d < dim; ++d)
          if (!(x[d] > body.lower_corner[d] && x[d] < body.upper_corner[d]))
            return false;
        return true;
      }
    double r2 = 0.0;
    for (unsigned int d = 0; d < dim; ++d)
      r2 += (x[d] - body.center[d]) * (x[d] - body.center[d]);
    return r2 < body.radius * body.radius;
  }

  bool inside_body(const SceneParameters &scene, const unsigned int b, const Point3 &x)
  {
    const BodyParameters &body = scene.bodies[b];
    if (!inside_shape(body, x, scene.dimension))
      return false;
    for (const auto &name : body.carve_out)
      if (inside_shape(scene.bodies[scene.body_index(name)], x, scene.dimension))
        return false;
    return true;
  }

  std::vector<Point3> fill_body(const SceneParameters &scene, const unsigned int b)
  {
    const BodyParameters &body = scene.bodies[b];
    const unsigned int    dim  = scene.dimension;
    const double          s    = body.spacing;
    std::array<long, 3>   first{0, 0, 0}, last{0, 0, 0};
    for (unsigned int d = 0; d < dim; ++d)
      {
        const double lo = body.shape == "box" ? body.lower_corner[d] : body.center[d] - body.radius;
        const double hi = body.shape == "box" ? body.upper_corner[d] : body.center[d] + body.radius;
        first[d]        = static_cast<long>(std::floor((lo - body.lattice_origin[d]) / s - 0.5)) - 1;
        last[d]         = static_cast<long>(std::ceil((hi - body.lattice_origin[d]) / s - 0.5)) + 1;
      }
    std::vector<Point3> points;
    for (long k2 = first[2]; k2 <= last[2]; ++k2)
      for (long k1 = first[1]; k1 <= last[1]; ++k1)
        for (long k0 = first[0]; k0 <= last[0]; ++k0)
          {
            const std::array<long, 3> k{k0, k1, k2};
            Point3                    x{0.0, 0.0, 0.0};
            for (unsigned int d = 0; d < dim; ++d)
              x[d] = body.lattice_origin[d] + (k[d] + 0.5) * s;
            if (inside_body(scene, b, x))
              points.push_back(x);
          }
    return points;
  }
} // namespace sphfem::app
