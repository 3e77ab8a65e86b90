#include <base/patterns.h>
#include <scene/scene.h>

#include <deal.II/base/parameter_handler.h>
#include <deal.II/lac/vector.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <ostream>
#include <sstream>

namespace sphfem::scene
{
  using namespace base::patterns;

  namespace
  {
    const List boundary_list(Selection("free|wall|periodic|axis|clamped|symmetry"), 1, 3, ",");
  } // namespace

  void DomainParameters::declare(base::ParameterRegistry &r)
  {
    r.add("Lower corner", lower_corner,
          "Lowest corner of the domain box, one coordinate per dimension (m).", coordinates);
    r.add("Upper corner", upper_corner,
          "Highest corner of the domain box, one coordinate per dimension (m).", coordinates);
    r.add("Lower boundary", lower_boundary,
          "Boundary on the lower face of each direction: free (free surface), wall (free-slip "
          "mirror wall), periodic (both faces of that direction), axis (r-z SPH: the symmetry "
          "axis, lower x face at x = 0), clamped (SPH: a rigid no-slip face, mirror images "
          "with the velocity reversed and the stress kept: a built-in end) or symmetry (SPH: a "
          "symmetry plane of a half or quarter model, mirrored as a wall but not counted as "
          "one; FEM bodies take 'roller' faces there).",
          boundary_list);
    r.add("Upper boundary", upper_boundary, "As 'Lower boundary', for the upper faces.",
          boundary_list);
  }

  void Entries::declare_body(base::ParameterRegistry &, unsigned int)
  {}
  void Entries::complete(const Scene &, const base::SceneFile &)
  {}
  void Entries::check_settings(const Scene &, const base::SceneFile &) const
  {}
  void Entries::check_bodies(const Scene &, const base::SceneFile &) const
  {}

  void Scene::declare(base::ParameterRegistry &r, const std::vector<std::string> &material_names,
                      const std::vector<std::string> &body_names, const std::vector<Entries *> &modules)
  {
    materials.resize(material_names.size());
    for (unsigned int k = 0; k < materials.size(); ++k)
      materials[k].name = material_names[k];
    bodies.resize(body_names.size());
    for (unsigned int k = 0; k < bodies.size(); ++k)
      bodies[k].name = body_names[k];

    r.add("Dimension", dimension, "Space dimension (-): 1 or 2 (3 is accepted for SPH).",
          Integer(1, 3));
    r.add("Mode", mode,
          "sph: everything in particles; fem: the bodies are meshed with finite elements "
          "(linear elastodynamics, 2D); hybrid: SPH inside 'Hybrid/SPH zone', finite elements "
          "outside, joined by an interface particle layer (2D); adaptive: the large-deformation "
          "FE solid outside an optional 'Hybrid/SPH zone', whose elements that meet the FEM/Erosion "
          "criteria become particles (conversion), particles and elements in contact (2D, one "
          "rank).",
          Selection("sph|fem|hybrid|adaptive"));
    r.add("Geometry", geometry,
          "2D geometry: plane (plane strain for solids) or axisymmetric (x = r >= 0, y = z; "
          "SPH masses are per radian, the domain's lower x boundary is the axis).",
          Selection("plane|axisymmetric"));
    for (Entries *m : modules)
      m->declare(r, *this);
    r.enter_subsection("Domain");
    domain.declare(r);
    r.leave_subsection();
    r.enter_subsection("Materials");
    for (auto &m : materials)
      {
        r.enter_subsection(m.name);
        m.declare(r);
        r.leave_subsection();
      }
    r.leave_subsection();
    r.enter_subsection("Bodies");
    for (unsigned int k = 0; k < bodies.size(); ++k)
      {
        r.enter_subsection(bodies[k].name);
        bodies[k].declare(r);
        for (Entries *m : modules)
          m->declare_body(r, k);
        r.leave_subsection();
      }
    r.leave_subsection();
  }

  void Scene::read(const std::string &file_name, const std::vector<std::string> &overrides,
                   const std::vector<Entries *> &modules)
  {
    base::SceneFile          file(file_name);
    dealii::ParameterHandler prm;
    base::ParameterRegistry  registry(prm);
    declare(registry, file.subsections_of("Materials"), file.subsections_of("Bodies"), modules);
    file.apply(registry, overrides);
    complete(file);
    // The modules look the bodies' materials up as they complete their entries.
    for (const auto &b : bodies)
      if (material_index(b.material) == static_cast<unsigned int>(-1))
        file.fail(b.path("Material"), "unknown material '" + b.material + "'");
    for (Entries *m : modules)
      m->complete(*this, file);
    scene_name = file.scene_name();
    scene_file = file_name;
    check_settings(file);
    for (const Entries *m : modules)
      m->check_settings(*this, file);
    check_bodies(file);
    for (const Entries *m : modules)
      m->check_bodies(*this, file);
    std::ostringstream used;
    prm.print_parameters(used, dealii::ParameterHandler::PRM |
                                 dealii::ParameterHandler::KeepDeclarationOrder);
    used_parameters = used.str();
  }

  void Scene::print_defaults(std::ostream &out, const std::vector<Entries *> &modules)
  {
    dealii::ParameterHandler prm;
    base::ParameterRegistry  registry(prm);
    bodies.resize(1);
    bodies[0].material = "gas";
    bodies[0].pressure = 1.0;
    declare(registry, {"gas"}, {"block"}, modules);
    out << "# sphfem scene with every entry at its default value. SI units throughout.\n"
        << "# 'Materials' and 'Bodies' hold one subsection per material / body; the names\n"
        << "# ('gas', 'block') are the scene's own choice.\n";
    prm.print_parameters(out, dealii::ParameterHandler::PRM |
                                dealii::ParameterHandler::KeepDeclarationOrder);
  }

  void Scene::complete(const base::SceneFile &file)
  {
    // A vector entry left at its one-value default holds that value in every direction.
    auto fill = [&](const std::string &path, auto &v) {
      if (!file.is_set(path) && v.size() == 1)
        v.resize(dimension, v[0]);
    };
    fill("Domain/Lower corner", domain.lower_corner);
    fill("Domain/Upper corner", domain.upper_corner);
    fill("Domain/Lower boundary", domain.lower_boundary);
    fill("Domain/Upper boundary", domain.upper_boundary);
    for (auto &b : bodies)
      b.complete(file, dimension);
  }

  void Scene::check_settings(const base::SceneFile &file) const
  {
    const unsigned int d = dimension;
    if (geometry == "axisymmetric" && d != 2)
      file.fail("Geometry", "axisymmetric geometry needs Dimension = 2");
    for (const auto &[entry, corner] : {std::pair<std::string, const std::vector<double> *>{
                                          "Domain/Lower corner", &domain.lower_corner},
                                        {"Domain/Upper corner", &domain.upper_corner}})
      if (corner->size() != d)
        file.fail(entry, "expected " + std::to_string(d) + " comma-separated values for " +
                           std::to_string(d) + "D, got " + std::to_string(corner->size()));
    if (domain.lower_boundary.size() != d)
      file.fail("Domain/Lower boundary", "expected one boundary type per direction");
    if (domain.upper_boundary.size() != d)
      file.fail("Domain/Upper boundary", "expected one boundary type per direction");
    for (unsigned int k = 0; k < d; ++k)
      {
        if (!(domain.upper_corner[k] > domain.lower_corner[k]))
          file.fail("Domain/Upper corner", "must be above 'Lower corner' in every direction");
        if ((domain.lower_boundary[k] == "periodic") != (domain.upper_boundary[k] == "periodic"))
          file.fail("Domain/Upper boundary",
                    "direction " + std::to_string(k) + " is periodic on one face only");
      }
  }

  void Scene::check_bodies(const base::SceneFile &file) const
  {
    if (materials.empty())
      file.fail("Materials", "the scene defines no material");
    for (const auto &m : materials)
      m.check(file, dimension);
    if (bodies.empty())
      file.fail("Bodies", "the scene defines no body");
    for (const auto &b : bodies)
      b.check(*this, file);
    // The lattices are counted before any is filled: a mistyped corner or spacing (or an entry
    // left at its default) must not allocate until the kernel kills the run.
    const double limit = point_limit();
    double       total = 0.0, largest = 0.0;
    unsigned int largest_body = 0;
    for (unsigned int b = 0; b < bodies.size(); ++b)
      if (bodies[b].shape != "mesh")
        {
          const double n = lattice_box_points(*this, b);
          total += n;
          if (n > largest)
            {
              largest      = n;
              largest_body = b;
            }
        }
    if (!(total <= limit))
      {
        const BodyParameters &body = bodies[largest_body];
        std::string           entry = "Spacing";
        for (const std::string corner : {"Lower corner", "Upper corner"})
          if (body.shape == "box" && !file.is_set(body.path(corner)))
            entry = corner; // left at its default: the likely culprit
        std::ostringstream reason;
        reason.precision(3);
        reason << "body '" << body.name << "' spans " << largest << " lattice points at spacing "
               << body.spacing << " m (the bodies together " << total << ", about "
               << total * bytes_per_lattice_point / 1e9 << " GB), above the limit of " << limit
               << (max_points > 0.0 ? " (--max-particles)" : " (the memory available)")
               << ": check its 'Lower corner', 'Upper corner' / 'Radius' and 'Spacing'";
        file.fail(body.path(entry), reason.str());
      }
    std::vector<std::vector<Point3>> points(bodies.size());
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        if (bodies[b].shape == "mesh")
          continue;
        points[b] = fill_body(*this, b);
        if (points[b].empty())
          file.fail(bodies[b].path("Spacing"),
                    "the body holds no lattice point (spacing larger than the body?)");
      }
    for (unsigned int a = 0; a < bodies.size(); ++a)
      for (unsigned int b = 0; b < bodies.size(); ++b)
        if (a != b)
          for (const auto &x : points[b])
            if (inside_body(*this, a, x))
              file.fail(bodies[b].path("Shape"),
                        "body '" + bodies[b].name + "' overlaps body '" + bodies[a].name + "'");
    // Bodies may not overlap (unless one carves the other out): their shapes, so that an overlap
    // thinner than half a spacing (which no lattice point sees) is refused too.
    for (unsigned int a = 0; a < bodies.size(); ++a)
      for (unsigned int b = a + 1; b < bodies.size(); ++b)
        {
          if (bodies[a].shape == "mesh" || bodies[b].shape == "mesh")
            continue;
          const auto carves = [&](const unsigned int x, const unsigned int y) {
            const auto &c = bodies[x].carve_out;
            return std::find(c.begin(), c.end(), bodies[y].name) != c.end();
          };
          if (!carves(a, b) && !carves(b, a) && shapes_overlap(*this, a, b))
            file.fail(bodies[b].path(bodies[b].shape == "ball" ? "Center" : "Lower corner"),
                      "body '" + bodies[b].name + "' overlaps body '" + bodies[a].name + "'");
        }
  }

  double Scene::point_limit() const
  {
    if (max_points > 0.0)
      return max_points;
    std::ifstream meminfo("/proc/meminfo");
    std::string   key;
    double        kilobytes = 0.0;
    while (meminfo >> key >> kilobytes)
      {
        if (key == "MemAvailable:")
          return kilobytes * 1024.0 / bytes_per_lattice_point;
        meminfo.ignore(256, '\n');
      }
    return 1e8; // no /proc: a limit that a workstation holds
  }

  unsigned int Scene::material_index(const std::string &name) const
  {
    for (unsigned int k = 0; k < materials.size(); ++k)
      if (materials[k].name == name)
        return k;
    return static_cast<unsigned int>(-1);
  }

  unsigned int Scene::body_index(const std::string &name) const
  {
    for (unsigned int k = 0; k < bodies.size(); ++k)
      if (bodies[k].name == name)
        return k;
    return static_cast<unsigned int>(-1);
  }

  std::string Scene::scene_directory() const
  {
    const auto slash = scene_file.find_last_of('/');
    return slash == std::string::npos ? "." : scene_file.substr(0, slash);
  }

  double Scene::min_spacing() const
  {
    double s = 1e300;
    for (const auto &b : bodies)
      s = std::min(s, b.spacing);
    return s;
  }

  double Scene::max_spacing() const
  {
    double s = 0.0;
    for (const auto &b : bodies)
      s = std::max(s, b.spacing);
    return s;
  }

  std::vector<unsigned int> Scene::bond_groups() const
  {
    std::vector<unsigned int> group(bodies.size());
    for (unsigned int b = 0; b < group.size(); ++b)
      group[b] = b;
    auto root = [&](unsigned int b) {
      while (group[b] != b)
        b = group[b];
      return b;
    };
    for (unsigned int b = 0; b < bodies.size(); ++b)
      for (const auto &name : bodies[b].welded_to)
        {
          const unsigned int a = body_index(name);
          if (a < bodies.size())
            group[std::max(root(a), root(b))] = std::min(root(a), root(b));
        }
    for (unsigned int b = 0; b < group.size(); ++b)
      group[b] = root(b);
    return group;
  }

  std::vector<std::string> split(const std::string &text, const char separator)
  {
    std::vector<std::string> items;
    std::string              item;
    std::istringstream       in(text);
    while (std::getline(in, item, separator))
      if (item.find_first_not_of(" \t") != std::string::npos)
        items.push_back(item);
    return items;
  }

  std::unique_ptr<dealii::FunctionParser<2>>
  parse_vector_function(const std::string &text, const bool time_dependent)
  {
    const std::vector<std::string> expressions = split(text, ';');
    if (expressions.size() != 2)
      throw std::invalid_argument("expected 2 expressions separated by ';', got " +
                                  std::to_string(expressions.size()));
    auto f = std::make_unique<dealii::FunctionParser<2>>(2);
    // deal.II writes muparser's diagnosis to std::cerr before it throws: catch it there and
    // make its "Message: <...>" line the reason.
    std::ostringstream diagnosis;
    std::streambuf *   cerr_buffer = std::cerr.rdbuf(diagnosis.rdbuf());
    try
      {
        f->initialize(time_dependent ? "x,y,t" : "x,y", expressions, {{"pi", M_PI}},
                      time_dependent);
        dealii::Vector<double> value(2);
        f->vector_value(dealii::Point<2>(0.0, 0.0), value);
        std::cerr.rdbuf(cerr_buffer);
      }
    catch (const std::exception &)
      {
        std::cerr.rdbuf(cerr_buffer);
        std::string reason = diagnosis.str();
        const auto  open   = reason.find('<'), close = reason.find('>');
        reason = open != std::string::npos && close != std::string::npos && close > open ?
                   reason.substr(open + 1, close - open - 1) :
                   "not a valid expression";
        throw std::invalid_argument("cannot parse '" + text + "': " + reason);
      }
    return f;
  }

} // namespace sphfem::scene
