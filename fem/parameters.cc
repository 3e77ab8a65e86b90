#include <base/patterns.h>
#include <fem/parameters.h>

#include <algorithm>
#include <fstream>

namespace sphfem::fem
{
  using namespace base::patterns;

  void FemEntries::declare(base::ParameterRegistry &r)
  {
    r.add("Degree", degree, "Polynomial degree of the vector Lagrange elements: 1 (Q1) or 2 (Q2).",
          Integer(1, 2));
    r.add("CFL number", cfl,
          "C in dt = C min(h_cell / degree) / c_L, c_L = sqrt((lambda + 2G) / rho) (-), in (0, 1].",
          any_double);
    r.add("Mass damping", mass_damping,
          "alpha (1/s) of a damping force -alpha m v on every node, >= 0: 0 for dynamics; about "
          "twice the lowest angular frequency relaxes to the static state (dynamic relaxation).",
          non_negative);
    r.add("Solid", solid,
          "Mode = fem: which FE solid: linear (small-strain linear elastodynamics on the fixed "
          "mesh, fem/elastodynamics.h: linear-elastic materials without strength), "
          "large-deformation (updated Lagrangian, every equation of state and strength model, "
          "fem/solid.h) or auto (linear if every material is linear-elastic without strength).",
          Selection("auto|linear|large-deformation"));
    r.add("Integration", integration,
          "large-deformation: one-point (Q1 with one quadrature point and hourglass control; "
          "no volumetric locking) or full (2 x 2 Gauss points: locks under plastic flow; for "
          "comparison).",
          Selection("one-point|full"));
    r.add("Hourglass", hourglass,
          "large-deformation, one-point: Flanagan-Belytschko hourglass control: viscous (force "
          "4 kappa rho c sqrt(A) on the hourglass velocity), stiffness (an incremental force "
          "kappa G on the hourglass displacement) or none.",
          Selection("viscous|stiffness|none"));
    r.add("Hourglass coefficient", hourglass_coefficient,
          "kappa of 'Hourglass' (-), >= 0: LS-DYNA's default 0.1 (viscous), 0.03-0.1 (stiffness).",
          non_negative);
    r.add("Linear viscosity", linear_viscosity,
          "large-deformation: Q1 of the bulk viscosity q = rho l (Q2 l tr(D)^2 - Q1 c tr(D)) in "
          "compression (-), >= 0; LS-DYNA's default 0.06.",
          non_negative);
    r.add("Quadratic viscosity", quadratic_viscosity,
          "large-deformation: Q2 of the bulk viscosity (-), >= 0; LS-DYNA's default 1.5.",
          non_negative);
    r.add("Subcycles", subcycles,
          "large-deformation: the most substeps the fastest elements take in one step (-), "
          "1-64; 1: none, every element takes the step of the smallest. With more, the few "
          "elements whose stable step is far below the others' (sheared or crushed cells) and "
          "their nodes take m substeps of the step (velocity Verlet of their forces inside "
          "the kicks of the others': r-RESPA), and the step is the one that costs least per "
          "unit of time (fem/solid.h). One rank.",
          Integer(1, 64));
    r.add("Contact", contact,
          "large-deformation: none (bodies whose vertices coincide are welded into one mesh; "
          "bodies apart pass through each other) or penalty (every body is its own mesh; "
          "symmetric node-to-segment penalty contact between all bodies and the surfaces "
          "erosion exposes, fem/contact.h).",
          Selection("none|penalty"));
    r.add("Contact stiffness", contact_stiffness,
          "Contact = penalty: f_s of the stiffness k = f_s m* / dt0^2 (m* the reduced mass of "
          "the node and the segment point, dt0 the initial step) (-), in (0, 1]: a pressure p "
          "penetrates about p / (f_s rho c^2) element lengths.",
          any_double);
    r.add("Friction coefficient", friction_coefficient,
          "Contact = penalty: Coulomb's mu between the surfaces (-), >= 0; 0 is frictionless.",
          non_negative);
    r.add("Erosion", erosion,
          "large-deformation: whether elements erode (leave the force computation, their mass "
          "staying at their nodes and their internal energy booked as eroded) when a criterion "
          "below holds or they invert; without it an inverted element stops the run.",
          base::patterns::Bool());
    r.add("Erosion on failure", erosion_on_failure,
          "Erosion: an element whose point has failed (the material's Failure: Johnson-Cook "
          "damage D >= 1) erodes.",
          base::patterns::Bool());
    r.add("Erosion plastic strain", erosion_plastic_strain,
          "Erosion: the equivalent plastic strain at which an element erodes (-), >= 0; 0: none.",
          non_negative);
    r.add("Erosion time step", erosion_time_step,
          "Erosion: an element whose stable step falls under this fraction of the initial "
          "smallest one erodes (-), in [0, 1); 0: none.",
          non_negative);
    r.add("Erosion damage", erosion_damage,
          "Erosion: the Johnson-Cook damage D at which an element erodes (-), in [0, 1]; 0: "
          "none (Erosion on failure takes D = 1).",
          non_negative);
    r.add("Erosion pressure", erosion_pressure,
          "Erosion: the pressure (compression) at which an element erodes (Pa), >= 0; 0: none.",
          non_negative);
  }

  bool uses_solid(const scene::Scene &scene, const Parameters &parameters)
  {
    if (scene.mode == "adaptive")
      return true; // the adaptive hybrid's FE is the large-deformation solid
    if (scene.mode != "fem" || parameters.fem.solid == "linear")
      return false;
    if (parameters.fem.solid == "large-deformation")
      return true;
    for (const auto &b : scene.bodies)
      {
        const auto &m = scene.material_of(b);
        if (m.equation_of_state != "linear-elastic" || m.strength != "none")
          return true;
      }
    return false;
  }

  void Parameters::declare(base::ParameterRegistry &r, const scene::Scene &scene)
  {
    r.enter_subsection("FEM");
    fem.declare(r);
    r.leave_subsection();
    bodies.assign(scene.bodies.size(), BodyMeshEntries());
  }

  void Parameters::declare_body(base::ParameterRegistry &r, const unsigned int body)
  {
    auto &b = bodies[body];
    r.add("Mesh file", b.mesh_file,
          "mesh: Gmsh .msh file (relative to the scene file's folder); physical surfaces become "
          "the body, physical lines boundary tags.",
          any_text);
    r.add("Mesh boundaries", b.mesh_boundaries,
          "mesh: conditions of the Gmsh boundary tags, 'TAG: CONDITION, ...' with CONDITION "
          "free|fixed|fixed-x|fixed-y|traction; tags not named are free.",
          any_text);
    r.add("Grading", b.grading,
          "FEM box: ratio of neighbouring element sizes per direction (-), >= 1: 1 is uniform; "
          "above 1 the elements grow from 'Spacing' at the 'Fine end'.",
          coordinates);
    r.add("Fine end", b.fine_end,
          "FEM box: per direction, the face where the graded elements are finest: lower|upper.",
          List(Selection("lower|upper"), 1, 3, ","));
    r.add("Fine length", b.fine_length,
          "FEM box, graded: per direction, how far from the 'Fine end' the elements stay at "
          "'Spacing' before they grow (m), >= 0 (0: they grow from the first).",
          coordinates);
  }

  void Parameters::complete(const scene::Scene &scene, const base::SceneFile &file)
  {
    for (unsigned int k = 0; k < bodies.size(); ++k)
      {
        auto fill = [&](const std::string &entry, auto &v) {
          if (!file.is_set(scene.bodies[k].path(entry)) && v.size() == 1)
            v.resize(scene.dimension, v[0]);
        };
        fill("Grading", bodies[k].grading);
        fill("Fine end", bodies[k].fine_end);
        fill("Fine length", bodies[k].fine_length);
      }
  }

  namespace
  {
    /// The contact and erosion entries that differ from their defaults (a scene that writes
    /// every entry, as --print-parameters does, sets them all; only a value that asks for
    /// something counts).
    std::vector<std::string> active_contact_and_erosion(const FemEntries &e)
    {
      const FemEntries         d;
      std::vector<std::string> out;
      if (e.contact != d.contact)
        out.emplace_back("FEM/Contact");
      if (e.contact_stiffness != d.contact_stiffness)
        out.emplace_back("FEM/Contact stiffness");
      if (e.friction_coefficient != d.friction_coefficient)
        out.emplace_back("FEM/Friction coefficient");
      if (e.erosion != d.erosion)
        out.emplace_back("FEM/Erosion");
      if (e.erosion_on_failure != d.erosion_on_failure)
        out.emplace_back("FEM/Erosion on failure");
      if (e.erosion_plastic_strain != d.erosion_plastic_strain)
        out.emplace_back("FEM/Erosion plastic strain");
      if (e.erosion_time_step != d.erosion_time_step)
        out.emplace_back("FEM/Erosion time step");
      if (e.erosion_damage != d.erosion_damage)
        out.emplace_back("FEM/Erosion damage");
      if (e.erosion_pressure != d.erosion_pressure)
        out.emplace_back("FEM/Erosion pressure");
      return out;
    }
  } // namespace

  void Parameters::check_contact_and_erosion(const scene::Scene &scene, const base::SceneFile &file) const
  {
    const auto active = active_contact_and_erosion(fem);
    auto       is_active = [&](const std::string &entry) {
      return std::find(active.begin(), active.end(), entry) != active.end();
    };
    if (fem.contact == "none")
      for (const char *entry : {"FEM/Contact stiffness", "FEM/Friction coefficient"})
        if (is_active(entry))
          file.fail(entry, "applies to FEM/Contact = penalty (it is none)");
    if (fem.contact == "penalty" && !(fem.contact_stiffness > 0.0 && fem.contact_stiffness <= 1.0))
      file.fail("FEM/Contact stiffness", "must be in (0, 1] (got " + std::to_string(fem.contact_stiffness) + ")");
    if (!fem.erosion)
      for (const char *entry : {"FEM/Erosion on failure", "FEM/Erosion plastic strain", "FEM/Erosion time step",
                                "FEM/Erosion damage", "FEM/Erosion pressure"})
        if (is_active(entry))
          file.fail(entry, "applies when FEM/Erosion = true (it is false)");
    if (fem.erosion_damage > 1.0)
      file.fail("FEM/Erosion damage", "must be in [0, 1] (got " + std::to_string(fem.erosion_damage) + ")");
    if (fem.erosion_time_step >= 1.0)
      file.fail("FEM/Erosion time step", "must be < 1 (got " + std::to_string(fem.erosion_time_step) + ")");
    if (fem.erosion && fem.erosion_on_failure && file.is_set("FEM/Erosion on failure"))
      {
        bool any = false;
        for (const auto &m : scene.materials)
          any = any || m.failure != "none";
        if (!any)
          file.fail("FEM/Erosion on failure", "no material has a Failure law (Materials/*/Failure)");
      }
    if (fem.contact == "penalty" && scene.bodies.size() < 2 && !fem.erosion)
      file.fail("FEM/Contact", "one body without erosion has no surfaces to contact");
  }

  void Parameters::check_settings(const scene::Scene &scene, const base::SceneFile &file) const
  {
    // Contact and erosion belong to the large-deformation solid of Mode = fem.
    const bool solid = uses_solid(scene, *this);
    if (!solid)
      for (const auto &entry : active_contact_and_erosion(fem))
        file.fail(entry, scene.mode == "fem" ?
                           "contact and erosion need the large-deformation solid (FEM/Solid)" :
                           "contact and erosion are entries of Mode = fem (the large-deformation solid)");
    if (solid)
      check_contact_and_erosion(scene, file);
    if (fem.subcycles > 1 && !solid)
      file.fail("FEM/Subcycles", "applies to the large-deformation solid (Mode = fem or adaptive, FEM/Solid)");
    if (scene.mode == "sph")
      return;
    if (scene.dimension != 2)
      file.fail("Dimension", "Mode = " + scene.mode + " is two-dimensional (plane strain or axisymmetric)");
    file.require_positive("FEM/CFL number", fem.cfl);
    if (fem.cfl > 1.0)
      file.fail("FEM/CFL number", "must be <= 1 (got " + std::to_string(fem.cfl) + ")");
    if (scene.mode == "fem" && fem.solid == "linear")
      for (const auto &m : scene.materials)
        if (m.strength != "none")
          file.fail("Materials/" + m.name + "/Strength",
                    "FEM/Solid = linear has no strength; take large-deformation (or auto)");
  }

  void Parameters::check_bodies(const scene::Scene &scene, const base::SceneFile &file) const
  {
    // A box's grading entries: one per direction, ratios >= 1, lengths >= 0.
    const auto check_grading = [&](const scene::BodyParameters &b, const BodyMeshEntries &mesh) {
      if (mesh.fine_end.size() != scene.dimension)
        file.fail(b.path("Fine end"), "expected one value per direction");
      if (mesh.grading.size() != scene.dimension)
        file.fail(b.path("Grading"), "expected one ratio per direction");
      for (const double g : mesh.grading)
        if (!(g >= 1.0))
          file.fail(b.path("Grading"), "ratios must be >= 1 (got " + std::to_string(g) + ")");
      if (mesh.fine_length.size() != scene.dimension)
        file.fail(b.path("Fine length"), "expected one length per direction");
      for (const double l : mesh.fine_length)
        if (!(l >= 0.0))
          file.fail(b.path("Fine length"), "lengths must be >= 0 (got " + std::to_string(l) + ")");
    };
    if (scene.mode == "hybrid")
      {
        // The hybrid meshes its FE region at the particle spacing (the interface layer sits on
        // the lattice): a graded mesh would be ignored, so it is refused.
        for (unsigned int k = 0; k < scene.bodies.size(); ++k)
          {
            const auto &b = scene.bodies[k];
            for (const double g : bodies[k].grading)
              if (g != 1.0)
                file.fail(b.path("Grading"), "the hybrid's FE region is uniform at the particle "
                                             "spacing; Grading is for Mode = fem or adaptive");
            for (const char *entry : {"Fine end", "Fine length"})
              if (file.is_set(b.path(entry)))
                file.fail(b.path(entry), std::string("the hybrid's FE region is not graded; ") + entry +
                                           " is for Mode = fem or adaptive");
          }
        return;
      }
    if (scene.mode == "adaptive")
      {
        // Graded boxes (with a fixed SPH zone, the pieces outside it keep their body's
        // grading: coupling/adaptive_solver.cc).
        for (unsigned int k = 0; k < scene.bodies.size(); ++k)
          {
            check_grading(scene.bodies[k], bodies[k]);
          }
        return;
      }
    if (scene.mode != "fem")
      return;
    for (unsigned int k = 0; k < scene.bodies.size(); ++k)
      {
        const auto &b    = scene.bodies[k];
        const auto &mesh = bodies[k];
        const auto &m    = scene.material_of(b);
        if (b.fixed)
          file.fail(b.path("Fixed"), "FEM bodies are clamped with fixed faces, not 'Fixed'");
        if (!uses_solid(scene, *this) && m.equation_of_state != "linear-elastic")
          file.fail(b.path("Material"), "FEM/Solid = linear needs a linear-elastic material ('" +
                                          m.name + "' is " + m.equation_of_state + ")");
        if (uses_solid(scene, *this))
          for (const auto *faces : {&b.lower_faces, &b.upper_faces})
            for (const auto &f : *faces)
              if (f == "traction")
                file.fail(b.path(faces == &b.lower_faces ? "Lower faces" : "Upper faces"),
                          "the large-deformation solid (FEM/Solid) has no traction faces yet");
        if (b.shape == "ball")
          file.fail(b.path("Shape"), "Mode = fem meshes box or mesh bodies, not balls");
        if (b.shape == "mesh")
          {
            if (mesh.mesh_file.empty())
              file.fail(b.path("Mesh file"), "a mesh body needs a Gmsh file");
            const std::string path = mesh.mesh_file[0] == '/' ?
                                       mesh.mesh_file :
                                       scene.scene_directory() + "/" + mesh.mesh_file;
            if (!std::ifstream(path))
              file.fail(b.path("Mesh file"), "cannot open '" + path + "'");
            try
              {
                mesh_boundary_conditions(mesh);
              }
            catch (const std::exception &e)
              {
                file.fail(b.path("Mesh boundaries"), e.what());
              }
          }
        check_grading(b, mesh);
        if (scene.axisymmetric() && b.shape == "box" && b.lower_corner[0] < 0.0)
          file.fail(b.path("Lower corner"), "axisymmetric bodies lie at r = x >= 0");
      }
  }

  std::map<unsigned int, std::string> mesh_boundary_conditions(const BodyMeshEntries &b)
  {
    std::map<unsigned int, std::string> out;
    for (const auto &item : scene::split(b.mesh_boundaries, ','))
      {
        const auto colon = item.find(':');
        if (colon == std::string::npos)
          throw std::invalid_argument("expected 'TAG: CONDITION', got '" + item + "'");
        const int   tag       = std::stoi(item.substr(0, colon));
        std::string condition = item.substr(colon + 1);
        condition.erase(0, condition.find_first_not_of(" \t"));
        condition.erase(condition.find_last_not_of(" \t") + 1);
        if (condition != "free" && condition != "fixed" && condition != "fixed-x" &&
            condition != "fixed-y" && condition != "traction")
          throw std::invalid_argument("unknown condition '" + condition +
                                      "' (free|fixed|fixed-x|fixed-y|traction)");
        if (tag < 0)
          throw std::invalid_argument("negative tag " + std::to_string(tag));
        out[tag] = condition;
      }
    return out;
  }

} // namespace sphfem::fem
