#include <base/patterns.h>
#include <coupling/parameters.h>
#include <fem/mesh.h>
#include <sph/parameters.h>

#include <algorithm>
#include <cmath>

namespace sphfem::coupling
{
  using namespace base::patterns;

  void HybridParameters::declare(base::ParameterRegistry &r, const scene::Scene &)
  {
    r.enter_subsection("Hybrid");
    r.add("SPH zone lower corner", zone_lower,
          "Mode = hybrid: lower corner 'x, y' (m) of the box in which the bodies are SPH "
          "particles; outside it they are finite elements. A body that reaches out of the box "
          "must be a box itself, and the zone must cross it from face to face in one direction; "
          "the cut lies on the body's lattice lines, so the elements continue the particle "
          "lattice.",
          List(Double(), 2, 2, ","));
    r.add("SPH zone upper corner", zone_upper, "Mode = hybrid: upper corner 'x, y' (m).",
          List(Double(), 2, 2, ","));
    r.add("Interface layer", layer_thickness,
          "Mode = hybrid: thickness of the interface particle layer inside the FE region, in "
          "kernel supports 2h (-), 1 to 4 (DESIGN.md section 7).",
          any_double);
    r.add("Force return", force_return,
          "Mode = hybrid: where the SPH forces on the interface particles go back to the FE. "
          "face: at the particles' projections P_p on the FE region's face, F_a = sum_p "
          "N_a(P_p) f_p, with the pairs' power taken at v(P_p) (the transpose of that gather: "
          "no work of the coupling's own); the elements keep their full stiffness. layer: at "
          "the particles themselves, N_a(X_p), with the layer's elements keeping only the "
          "stiffness fraction the pairs leave them; first order in the spacing (plane wave: "
          "R = 5.9 % at 29 particles per pulse width, against 0.9 % for face).",
          Selection("layer|face"));
    r.add("Interface stress", interface_stress,
          "Mode = hybrid: the interface particles' stress. fe: the FE stress at the particle "
          "(C eps(X_p)); sph: a stress of their own, advanced with the SPH rates of their pairs "
          "as a real particle's (elastic, the FE material's moduli), with the pairs of two "
          "interface particles carrying force too: the layer is part of the SPH body and the "
          "coupling is conservative (coupling/interface_layer.h). sph needs Force return = "
          "layer; fe does a net work on the interface over a long oscillation (the hybrid "
          "oscillating plate's motion grows 5 % every half period with it).",
          Selection("fe|sph"));
    r.add("Particles per element edge", particles_per_edge,
          "Mode = adaptive: an element that converts becomes n x n particles (-), 1 to 8, at the "
          "centres of its n x n sub-squares (coupling/conversion.h).",
          Integer(1, 8));
    r.add("Tie converted particles", tie_converted,
          "Mode = adaptive: a particle made next to elements that remain is tied to the face it was "
          "cut from (a spring of the contact's stiffness in every direction: the face carries "
          "tension and shear) until it fails or moves its radius away, and so are the fixed SPH "
          "zone's particles next to the elements at the start; false: contact only "
          "(compression, and friction per FEM/Friction coefficient: a fixed zone then comes "
          "apart from the elements at its edge). Without a fixed zone experimental: on the "
          "paper's case it did not bring the run closer to pure SPH and one run of four went "
          "unstable (README).",
          Bool());
    r.add("Conversion buffer", conversion_buffer,
          "Mode = adaptive: an element that converts takes the live elements of its body whose "
          "centres lie within this distance of its centre (m, >= 0) with it, in the same step; "
          "0: none. With Tie converted particles, the particles then meet the elements a "
          "margin away from the failing material, where the ties hold (README).",
          Double(0.0));
    r.leave_subsection();
  }

  void HybridParameters::check_settings(const scene::Scene &scene, const base::SceneFile &file) const
  {
    if (scene.mode == "adaptive")
      {
        // The fixed zone is optional (both corners equal: none, the run starts all-FE).
        const bool none = zone_lower == zone_upper;
        for (unsigned int k = 0; k < 2 && !none; ++k)
          if (!(zone_upper[k] > zone_lower[k]))
            file.fail("Hybrid/SPH zone upper corner",
                      "must be above 'SPH zone lower corner' in every direction (or equal to it: no zone)");
        // (Values other than the defaults: a printed default scene sets every entry.)
        const HybridParameters d;
        for (const auto &[entry, differs] :
             {std::pair<const char *, bool>{"Hybrid/Interface layer", layer_thickness != d.layer_thickness},
              {"Hybrid/Force return", force_return != d.force_return},
              {"Hybrid/Interface stress", interface_stress != d.interface_stress}})
          if (differs)
            file.fail(entry, "is an entry of Mode = hybrid (the adaptive hybrid joins particles and "
                             "elements by contact)");
        return;
      }
    {
      const HybridParameters d;
      if (particles_per_edge != d.particles_per_edge)
        file.fail("Hybrid/Particles per element edge", "is an entry of Mode = adaptive");
      if (tie_converted != d.tie_converted)
        file.fail("Hybrid/Tie converted particles", "is an entry of Mode = adaptive");
      if (conversion_buffer != d.conversion_buffer)
        file.fail("Hybrid/Conversion buffer", "is an entry of Mode = adaptive");
    }
    if (scene.mode != "hybrid")
      return;
    sph::check_one_rank(scene, file);
    for (unsigned int k = 0; k < 2; ++k)
      if (!(zone_upper[k] > zone_lower[k]))
        file.fail("Hybrid/SPH zone upper corner",
                  "must be above 'SPH zone lower corner' in every direction");
    if (!(layer_thickness >= 1.0 && layer_thickness <= 4.0))
      file.fail("Hybrid/Interface layer",
                "must be 1 to 4 kernel supports (got " + std::to_string(layer_thickness) + ")");
    if (interface_stress == "sph" && force_return != "layer")
      file.fail("Hybrid/Interface stress",
                "sph needs 'Force return = layer' (the layer's forces go back where its "
                "particles are; got Force return = " + force_return + ")");
  }

  void HybridParameters::check_bodies(const scene::Scene &scene, const base::SceneFile &file) const
  {
    if (scene.mode == "adaptive")
      {
        // What lies outside the zone is meshed as boxes, graded as the body is.
        for (unsigned int b = 0; b < scene.bodies.size(); ++b)
          {
            // Any element may become particles: the whole body lies in the particles' domain.
            const auto &body    = scene.bodies[b];
            const auto  points  = scene::fill_body(scene, b);
            bool        inside = false, outside = false;
            for (const auto &x : points)
              (in_zone(x) ? inside : outside) = true;
            sph::check_inside_domain(scene, file, b, points);
            if (inside && outside)
              check_zone_cut(scene, file, b);
            if (outside && body.shape != "box")
              file.fail(body.path("Shape"), "the adaptive hybrid meshes a body outside its SPH zone, so it "
                                            "must be a box (it is a " + body.shape + ")");
            if (body.fixed)
              file.fail(body.path("Fixed"), "the adaptive hybrid clamps its elements with fixed faces, not 'Fixed'");
          }
        return;
      }
    if (scene.mode != "hybrid")
      return;
    bool any_outside = false;
    for (unsigned int b = 0; b < scene.bodies.size(); ++b)
      {
        std::vector<scene::Point3> in_zone_points;
        bool                       outside = false;
        for (const auto &x : scene::fill_body(scene, b))
          if (in_zone(x))
            in_zone_points.push_back(x);
          else
            outside = true;
        sph::check_inside_domain(scene, file, b, in_zone_points);
        if (outside)
          check_body(scene, file, b, !in_zone_points.empty());
        any_outside = any_outside || outside;
      }
    if (!any_outside)
      file.fail("Hybrid/SPH zone lower corner", "the zone holds every body; there is no "
                                                "finite-element region (use Mode = sph)");
  }

  bool HybridParameters::in_zone(const scene::Point3 &x) const
  {
    return x[0] > zone_lower[0] && x[0] < zone_upper[0] && x[1] > zone_lower[1] && x[1] < zone_upper[1];
  }

  double HybridParameters::distance_to_zone(const scene::Point3 &x) const
  {
    double d2 = 0.0;
    for (unsigned int k = 0; k < 2; ++k)
      {
        const double out = std::max({zone_lower[k] - x[k], x[k] - zone_upper[k], 0.0});
        d2 += out * out;
      }
    return std::sqrt(d2);
  }

  void HybridParameters::check_body(const scene::Scene &scene, const base::SceneFile &file,
                                    const unsigned int body, const bool inside) const
  {
    const auto &      b = scene.bodies[body];
    const auto &      m = scene.material_of(b);
    const std::string p = "Bodies/" + b.name + "/";
    if (b.shape != "box")
      file.fail(p + "Shape", "a body that reaches out of 'Hybrid/SPH zone' is meshed there, so it "
                              "must be a box (it is a " + b.shape + ")");
    if (m.equation_of_state == "ideal-gas" ||
        (m.equation_of_state == "mie-gruneisen" && !(m.shear_modulus > 0.0)))
      file.fail(p + "Material", "the finite-element part of '" + b.name +
                                   "' needs an elastic solid: a linear-elastic material or a "
                                   "mie-gruneisen one with a shear modulus");
    if (inside)
      check_zone_cut(scene, file, body);
    for (const auto &[entry, list] :
         {std::pair<std::string, const std::vector<std::string> *>{"Lower faces", &b.lower_faces},
          {"Upper faces", &b.upper_faces}})
      for (const auto &f : *list)
        try
          {
            fem::face_type_from_string(f);
          }
        catch (const std::exception &e)
          {
            file.fail(p + entry, e.what());
          }
  }

  void HybridParameters::check_zone_cut(const scene::Scene &scene, const base::SceneFile &file,
                                        const unsigned int body) const
  {
    const auto &b = scene.bodies[body];
    // The zone crosses the body from face to face in one direction and cuts it in the other
    // on a lattice line.
    unsigned int n_cut = 0;
    for (unsigned int k = 0; k < 2; ++k)
      {
        const bool covers = zone_lower[k] <= b.lower_corner[k] &&
                            zone_upper[k] >= b.upper_corner[k];
        if (covers)
          continue;
        ++n_cut;
        for (const double c : {zone_lower[k], zone_upper[k]})
          if (c > b.lower_corner[k] && c < b.upper_corner[k])
            {
              const double cells = (c - b.lower_corner[k]) / b.spacing;
              if (std::abs(cells - std::round(cells)) > 1e-6)
                file.fail("Hybrid/SPH zone lower corner",
                           "the zone cuts body '" + b.name + "' at " + std::to_string(c) +
                             ", which is not on its lattice (lower corner + a multiple of the "
                             "spacing " + std::to_string(b.spacing) + ")");
            }
      }
    if (n_cut > 1)
      file.fail("Hybrid/SPH zone lower corner",
                 "the zone must cross body '" + b.name + "' from face to face in x or in y");
  }

} // namespace sphfem::coupling
