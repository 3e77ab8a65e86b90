#include <base/patterns.h>
#include <scene/bodies.h>
#include <scene/scene.h>

#include <cmath>

namespace sphfem::scene
{
  using namespace base::patterns;

  void BodyParameters::declare(base::ParameterRegistry &r)
  {
    r.add("Material", material, "Name of a subsection of 'Materials' (mandatory).", any_text,
          true);
    r.add("Shape", shape,
          "Region of the body: box (Lower corner, Upper corner), ball (Center, Radius; SPH "
          "only), cylinder (3D SPH: the box cut to the points closer than Radius to the axis "
          "through Center along the last direction, z; a quarter cylinder is the box from the "
          "axis to Radius in x and y) or mesh (a Gmsh file, 'Mesh file'; FEM only).",
          Selection("box|ball|cylinder|mesh"));
    r.add("Lower corner", lower_corner, "box: lowest corner, one coordinate per dimension (m).",
          coordinates);
    r.add("Upper corner", upper_corner, "box: highest corner, one coordinate per dimension (m).",
          coordinates);
    r.add("Center", center,
          "ball: centre; cylinder: a point of the axis (its last coordinate is not used); one "
          "coordinate per dimension (m).",
          coordinates);
    r.add("Radius", radius, "ball, cylinder: radius (m), > 0.", non_negative);
    r.add("Carve out", carve_out,
          "Comma-separated names of other bodies whose regions are removed from this one "
          "(for a body with an inclusion). Empty: none.",
          List(Anything(), 0, 100, ","));
    r.add("Welded to", welded_to,
          "Comma-separated names of other bodies this one is welded to: their particles' pairs "
          "carry tension and shear like those inside one body (a bonded material interface). "
          "Empty: the bodies only touch (compression, no friction).",
          List(Anything(), 0, 100, ","));
    r.add("Fixed", fixed,
          "SPH: the body's particles are held at rest (weld it to the body it holds; their "
          "stresses still answer their neighbours' motion, so the block yields like a soft "
          "support: a rigid built-in end is a 'clamped' domain face instead). "
          "FEM bodies are clamped with 'Lower faces' / 'Upper faces' = fixed instead.",
          Bool());
    r.add("Spacing", spacing,
          "Particle spacing of the cubic lattice (m), > 0 (mandatory). Particle mass = density * "
          "spacing^dim. In FEM mode the (finest) element edge of a box body.",
          non_negative, true);
    r.add("Lattice origin", lattice_origin,
          "A lattice node is at origin + (k + 1/2) spacing in every direction (m).", coordinates);
    r.add("Density", density, "Initial density (kg/m^3), > 0 (mandatory).", any_double, true);
    r.add("Pressure", pressure,
          "Initial pressure (Pa); the internal energy follows from the EOS.", any_double);
    r.add("Velocity", velocity, "Initial velocity, one component per dimension (m/s).",
          coordinates);
    r.add("Velocity function", velocity_function,
          "2D: initial velocity as expressions of x and y separated by ';' (m/s), e.g. "
          "'0; 0.01*sin(pi*x)'; empty: the constant 'Velocity'.",
          any_text);
    r.add("Lower faces", lower_faces,
          "FEM box: condition of the lower face of each direction: free, fixed (u = 0), roller "
          "(normal u = 0), fixed-x, fixed-y, wall (rigid frictionless wall at the face, "
          "unilateral) or traction ('Traction').",
          List(Selection("free|fixed|roller|fixed-x|fixed-y|wall|traction"), 1, 3, ","));
    r.add("Upper faces", upper_faces, "FEM box: as 'Lower faces', for the upper faces.",
          List(Selection("free|fixed|roller|fixed-x|fixed-y|wall|traction"), 1, 3, ","));
    r.add("Obliquity", obliquity,
          "3D SPH: the body's shape is turned by this angle (degrees, in (-90, 90)) about the "
          "axis parallel to y through Center, +z towards +x, and its Velocity with it (an "
          "oblique projectile: a cylinder along z, moving along -z, becomes one along and "
          "moving along (-sin, 0, -cos)); the lattice stays axis-aligned. 0: as given.",
          any_double);
    r.add("Traction", traction,
          "FEM: traction vector on the faces of type traction, expressions of x, y and time t "
          "separated by ';' (Pa), e.g. '-1e6*(t<1e-6); 0'. In r-z (x = r, y = z).",
          any_text);
  }

  void BodyParameters::complete(const base::SceneFile &file, const unsigned int dimension)
  {
    auto fill = [&](const std::string &entry, auto &v) {
      if (!file.is_set(path(entry)) && v.size() == 1)
        v.resize(dimension, v[0]);
    };
    fill("Lower corner", lower_corner);
    fill("Upper corner", upper_corner);
    fill("Center", center);
    fill("Lattice origin", lattice_origin);
    fill("Velocity", velocity);
    fill("Lower faces", lower_faces);
    fill("Upper faces", upper_faces);
  }

  void BodyParameters::check(const Scene &scene, const base::SceneFile &file) const
  {
    const unsigned int d = scene.dimension;
    auto check_dim = [&](const std::string &entry, const std::vector<double> &v) {
      if (v.size() != d)
        file.fail(path(entry), "expected " + std::to_string(d) + " comma-separated values for " +
                                 std::to_string(d) + "D, got " + std::to_string(v.size()));
    };
    auto positive = [&](const std::string &entry, const double v) { file.require_positive(path(entry), v); };
    if (scene.material_index(material) == static_cast<unsigned int>(-1))
      file.fail(path("Material"), "unknown material '" + material + "'");
    positive("Spacing", spacing);
    positive("Density", density);
    check_dim("Velocity", velocity);
    check_dim("Lattice origin", lattice_origin);
    if (obliquity != 0.0 && (d != 3 || !(std::abs(obliquity) < 90.0)))
      file.fail(path("Obliquity"), d != 3 ? "a body is turned in 3D only" : "must lie in (-90, 90) degrees");
    if (shape == "cylinder" && d != 3)
      file.fail(path("Shape"), "a cylinder is a 3D shape (in r-z a box is one)");
    if (shape == "box" || shape == "mesh" || shape == "cylinder")
      {
        check_dim("Lower corner", lower_corner);
        check_dim("Upper corner", upper_corner);
        for (unsigned int k = 0; k < d; ++k)
          if (!(upper_corner[k] > lower_corner[k]))
            file.fail(path("Upper corner"), "must be above 'Lower corner' in every direction");
      }
    if (shape == "ball" || shape == "cylinder")
      {
        check_dim("Center", center);
        positive("Radius", radius);
      }
    for (const auto &[entry, others] : {std::pair<std::string, const std::vector<std::string> *>{
                                          "Carve out", &carve_out},
                                        {"Welded to", &welded_to}})
      for (const auto &c : *others)
        if (scene.body_index(c) == static_cast<unsigned int>(-1) || c == name)
          file.fail(path(entry), "'" + c + "' is not another body of the scene");
    for (const auto &[entry, faces] :
         {std::pair<std::string, const std::vector<std::string> *>{"Lower faces", &lower_faces},
          {"Upper faces", &upper_faces}})
      if (faces->size() != d)
        file.fail(path(entry), "expected one value per direction");
    for (const auto *faces : {&lower_faces, &upper_faces})
      for (const auto &f : *faces)
        if (f == "traction" && traction.empty())
          file.fail(path("Traction"), "the body has traction faces: give the traction vector "
                                      "(e.g. '0; 0')");
    for (const auto &[entry, text, time_dependent] :
         {std::tuple<std::string, const std::string *, bool>{"Traction", &traction, true},
          {"Velocity function", &velocity_function, false}})
      if (!text->empty())
        try
          {
            parse_vector_function(*text, time_dependent);
          }
        catch (const std::exception &e)
          {
            file.fail(path(entry), e.what());
          }
  }

  Point3 BodyParameters::rotated(const Point3 &v, const unsigned int dim) const
  {
    if (dim != 3 || obliquity == 0.0)
      return v;
    const double a = obliquity * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
    return {c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]};
  }

  Point3 BodyParameters::initial_velocity(const unsigned int dim) const
  {
    Point3 v{0.0, 0.0, 0.0};
    for (unsigned int d = 0; d < dim && d < velocity.size(); ++d)
      v[d] = velocity[d];
    return rotated(v, dim);
  }

  bool inside_shape(const BodyParameters &body, const Point3 &given, const unsigned int dim)
  {
    // A turned body: x in the body's own frame, C + R^T (x - C).
    Point3 x = given;
    if (dim == 3 && body.obliquity != 0.0)
      {
        const double a = body.obliquity * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
        const Point3 d{given[0] - body.center[0], given[1] - body.center[1], given[2] - body.center[2]};
        x = {body.center[0] + c * d[0] - s * d[2], given[1], body.center[2] + s * d[0] + c * d[2]};
      }
    if (body.shape == "box" || body.shape == "cylinder")
      {
        for (unsigned int d = 0; d < dim; ++d)
          if (!(x[d] > body.lower_corner[d] && x[d] < body.upper_corner[d]))
            return false;
        if (body.shape == "box")
          return true;
        // The axis is along the last direction: the distance in the others.
        double r2 = 0.0;
        for (unsigned int d = 0; d + 1 < dim; ++d)
          r2 += (x[d] - body.center[d]) * (x[d] - body.center[d]);
        return r2 < body.radius * body.radius;
      }
    double r2 = 0.0;
    for (unsigned int d = 0; d < dim; ++d)
      r2 += (x[d] - body.center[d]) * (x[d] - body.center[d]);
    return r2 < body.radius * body.radius;
  }

  bool inside_body(const Scene &scene, const unsigned int b, const Point3 &x)
  {
    const BodyParameters &body = scene.bodies[b];
    if (!inside_shape(body, x, scene.dimension))
      return false;
    for (const auto &name : body.carve_out)
      if (inside_shape(scene.bodies[scene.body_index(name)], x, scene.dimension))
        return false;
    return true;
  }

  namespace
  {
    /// The bounding box of body b's shape (of a turned one: of the box's turned corners).
    std::pair<Point3, Point3> bounding_box(const BodyParameters &body, const unsigned int dim)
    {
      Point3 lo{0.0, 0.0, 0.0}, hi{0.0, 0.0, 0.0};
      for (unsigned int d = 0; d < dim; ++d)
        {
          lo[d] = body.shape == "ball" ? body.center[d] - body.radius : body.lower_corner[d];
          hi[d] = body.shape == "ball" ? body.center[d] + body.radius : body.upper_corner[d];
        }
      if (dim == 3 && body.obliquity != 0.0 && body.shape != "ball")
        {
          Point3 tlo{1e300, 1e300, 1e300}, thi{-1e300, -1e300, -1e300};
          for (unsigned int k = 0; k < 8; ++k)
            {
              Point3 corner{(k & 1) ? hi[0] : lo[0], (k & 2) ? hi[1] : lo[1], (k & 4) ? hi[2] : lo[2]};
              Point3 d{corner[0] - body.center[0], corner[1] - body.center[1], corner[2] - body.center[2]};
              d = body.rotated(d, dim);
              for (unsigned int c = 0; c < 3; ++c)
                {
                  tlo[c] = std::min(tlo[c], body.center[c] + d[c]);
                  thi[c] = std::max(thi[c], body.center[c] + d[c]);
                }
            }
          return {tlo, thi};
        }
      return {lo, hi};
    }
  } // namespace

  double lattice_box_points(const Scene &scene, const unsigned int b)
  {
    const BodyParameters &body = scene.bodies[b];
    const auto [lo, hi]        = bounding_box(body, scene.dimension);
    double n                   = 1.0;
    for (unsigned int d = 0; d < scene.dimension; ++d)
      n *= std::floor((hi[d] - lo[d]) / body.spacing) + 3.0;
    return n;
  }

  bool shapes_overlap(const Scene &scene, const unsigned int a, const unsigned int b)
  {
    const unsigned int dim = scene.dimension;
    const auto [lo_a, hi_a] = bounding_box(scene.bodies[a], dim);
    const auto [lo_b, hi_b] = bounding_box(scene.bodies[b], dim);
    Point3 lo{0.0, 0.0, 0.0}, hi{0.0, 0.0, 0.0};
    for (unsigned int d = 0; d < dim; ++d)
      {
        lo[d] = std::max(lo_a[d], lo_b[d]);
        hi[d] = std::min(hi_a[d], hi_b[d]);
        // Faces that touch (or miss by round-off) are no overlap.
        const double scale = std::max({std::abs(lo[d]), std::abs(hi[d]),
                                       std::min(scene.bodies[a].spacing, scene.bodies[b].spacing)});
        if (!(hi[d] - lo[d] > 1e-9 * scale))
          return false;
      }
    // 24 samples per direction at cell centres of the common box: the common box of two boxes
    // lies in both, so its first sample decides; balls and carve-outs need the grid.
    const unsigned int n = 24;
    std::array<unsigned int, 3> k{0, 0, 0};
    const unsigned int n_total = dim == 1 ? n : dim == 2 ? n * n : n * n * n;
    for (unsigned int i = 0; i < n_total; ++i)
      {
        k = {i % n, (i / n) % n, i / (n * n)};
        Point3 x{0.0, 0.0, 0.0};
        for (unsigned int d = 0; d < dim; ++d)
          x[d] = lo[d] + (k[d] + 0.5) / n * (hi[d] - lo[d]);
        if (inside_body(scene, a, x) && inside_body(scene, b, x))
          return true;
      }
    return false;
  }

  std::vector<Point3> fill_body(const Scene &scene, const unsigned int b)
  {
    const BodyParameters &body = scene.bodies[b];
    const unsigned int    dim  = scene.dimension;
    const double          s    = body.spacing;
    std::array<long, 3>   first{0, 0, 0}, last{0, 0, 0};
    const auto [box_lo, box_hi] = bounding_box(body, dim);
    for (unsigned int d = 0; d < dim; ++d)
      {
        const double lo = box_lo[d], hi = box_hi[d];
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
} // namespace sphfem::scene
