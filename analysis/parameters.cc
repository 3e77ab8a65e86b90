#include <analysis/parameters.h>
#include <base/patterns.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace sphfem::analysis
{
  using namespace base::patterns;

  void Parameters::declare(base::ParameterRegistry &r, const scene::Scene &)
  {
    r.enter_subsection("Analysis");
    r.add("Reference", reference,
          "Exact solution the result is compared with: none; riemann (shock tube: the exact "
          "Riemann solution between 'Left body' and 'Right body'); noh (planar Noh problem "
          "against a wall at the domain's lower x face); plate-impact (1D symmetric impact of "
          "'Left body' on 'Right body': Hugoniot velocity and pressure, elastic precursor speed "
          "and HEL with strength); plane-wave (FEM: a longitudinal pulse "
          "passing two 'Gauge points': speed against c_L, amplitude loss); bar-wall (FEM: "
          "'Body' strikes its rigid wall: contact stress against rho c_L v0, contact time "
          "against 2L/c_L); oscillating-plate (FEM: period of the clamped plate 'Body' at the "
          "first gauge against thin-plate theory); lame (FEM r-z: radial displacement of the "
          "pressurised thick cylinder 'Body' at the gauges against Lame's solution); penetration "
          "(SPH: 'Projectile' into the plate 'Target': residual velocity, hole radius, projectile "
          "head radius, crater lip height; no reference values); taylor-bar (FEM or SPH, r-z: "
          "'Body' struck the rigid wall at its lower z face: final_length, the largest axial "
          "extent; foot_radius, the largest radius within 10 % of that length from its lower "
          "end; contact_radius, the largest radius on the wall (0 if it rebounded); against 'Foot radius' and 'Final "
          "length').",
          Selection("none|riemann|noh|plate-impact|plane-wave|bar-wall|oscillating-plate|lame|penetration|interface-wave|taylor-bar"));
    r.add("Foot radius", foot_radius,
          "taylor-bar: the published final foot radius (m), >= 0; 0: no error is reported.",
          non_negative);
    r.add("Final length", final_length,
          "taylor-bar: the published final length (m), >= 0; 0: no error is reported.",
          non_negative);
    r.add("Left body", left_body, "riemann: the body holding the left state.", any_text);
    r.add("Right body", right_body, "riemann: the body holding the right state.", any_text);
    r.add("Window", window,
          "x-range over which errors are measured, 'x_min, x_max' (m).", List(Double(), 2, 2, ","));
    r.add("Body", body, "FEM references: the body analysed; empty: the first body.", any_text);
    r.add("Gauge points", gauge_points,
          "Points recorded every step, 'x, y; x, y' (m): FEM, the nearest node (gauges.csv); SPH "
          "(2D), the kernel (Shepard) average of the particles there; hybrid, the FE solution "
          "at the point in the FE region, else the particles' average (gauges.csv with "
          "velocity and stress, gauge_velocity.csv with the first gauge's velocity).",
          any_text);
    r.add("Pressure", pressure, "lame: the internal pressure (Pa).", any_double);
    r.add("Projectile", projectile, "penetration: the projectile body.", any_text);
    r.add("Target", target, "penetration: the plate body.", any_text);
    r.add("Time window", time_window,
          "interface-wave: 't0, t1' (s): the incident pulse passes gauge 1 before t0, the "
          "reflected one between t0 and t1; the transmitted peak is taken at gauge 2 before t1.",
          List(Double(), 2, 2, ","));
    r.leave_subsection();
  }

  void Parameters::check_bodies(const scene::Scene &scene, const base::SceneFile &file) const
  {
    const unsigned int d           = scene.dimension;
    const bool         fem_mode    = scene.mode == "fem";
    const bool         hybrid_mode = scene.mode == "hybrid";
    const bool fem_reference = reference != "none" && reference != "riemann" &&
                               reference != "noh" && reference != "plate-impact" &&
                               reference != "penetration" &&
                               reference != "interface-wave" && reference != "taylor-bar" &&
                               !(reference == "oscillating-plate" && !fem_mode);
    if (scene.mode == "adaptive" && reference != "none" && reference != "penetration")
      file.fail("Analysis/Reference", "Mode = adaptive has the references none and penetration, not '" +
                                        reference + "'");
    if (hybrid_mode && reference != "none" && reference != "penetration" &&
        reference != "interface-wave" && reference != "oscillating-plate")
      file.fail("Analysis/Reference", "Mode = hybrid has the references none, penetration, "
                                       "interface-wave and oscillating-plate, not '" +
                                         reference + "'");
    if (reference == "oscillating-plate" && !fem_mode && d != 2)
      file.fail("Analysis/Reference", "oscillating-plate needs Dimension = 2");
    if (reference == "interface-wave")
      {
        if (!hybrid_mode)
          file.fail("Analysis/Reference", "interface-wave is a reference for Mode = hybrid");
        if (!(time_window[1] > time_window[0] && time_window[0] > 0.0))
          file.fail("Analysis/Time window", "interface-wave needs 0 < t0 < t1");
      }
    if (reference == "penetration")
      {
        if (d == 1)
          file.fail("Analysis/Reference", "penetration needs Dimension = 2 or 3");
        // In 3D the projectile is a cylinder (its axis is the impact axis), the target a box
        // or a cylinder; in 2D both are boxes.
        for (const auto *entry : {&projectile, &target})
          {
            const unsigned int b     = scene.body_index(*entry);
            const std::string  shape = b == static_cast<unsigned int>(-1) ? "" : scene.bodies[b].shape;
            const bool         ok    = d == 2 ? shape == "box" :
                                       entry == &projectile ? shape == "cylinder" :
                                                              shape == "box" || shape == "cylinder";
            if (!ok)
              file.fail(entry == &projectile ? "Analysis/Projectile" : "Analysis/Target",
                        std::string("penetration needs the name of a ") +
                          (d == 2 ? "box body" : entry == &projectile ? "cylinder body" : "box or cylinder body") +
                          ", got '" + *entry + "'");
          }
      }
    if (reference == "taylor-bar")
      {
        if (d != 2 || !scene.axisymmetric() || hybrid_mode)
          file.fail("Analysis/Reference", "taylor-bar needs Dimension = 2, Geometry = axisymmetric "
                                          "and Mode = fem or sph");
        const unsigned int b = scene.body_index(body);
        if (b == static_cast<unsigned int>(-1) || scene.bodies[b].shape != "box")
          file.fail("Analysis/Body", "taylor-bar needs the name of a box body, got '" + body + "'");
      }
    if (reference == "plate-impact")
      for (const auto *entry : {&left_body, &right_body})
        {
          const unsigned int b = scene.body_index(*entry);
          if (b == static_cast<unsigned int>(-1) || scene.bodies[b].shape != "box" ||
              scene.materials[scene.material_index(scene.bodies[b].material)].equation_of_state != "mie-gruneisen")
            file.fail(entry == &left_body ? "Analysis/Left body" : "Analysis/Right body",
                       "plate-impact needs two box bodies of a mie-gruneisen material");
        }
    if (fem_reference && !fem_mode && !hybrid_mode)
      file.fail("Analysis/Reference", "'" + reference + "' is a reference for Mode = fem");
    if (!fem_reference && fem_mode && reference != "none" && reference != "taylor-bar" &&
        reference != "penetration")
      file.fail("Analysis/Reference", "'" + reference + "' is a reference for Mode = sph");
    if (!body.empty() && scene.body_index(body) == static_cast<unsigned int>(-1))
      file.fail("Analysis/Body", "unknown body '" + body + "'");
    std::vector<std::vector<double>> gauge_list;
    try
      {
        gauge_list = gauges();
      }
    catch (const std::exception &e)
      {
        file.fail("Analysis/Gauge points", e.what());
      }
    for (const auto &g : gauge_list)
      if (g.size() != d)
        file.fail("Analysis/Gauge points", "every point needs " + std::to_string(d) +
                                              " coordinates separated by ','");
    // A gauge reads the body it lies in (FEM: the nearest node; SPH: the nearest particles): one
    // away from every body would read the nearest node at any distance, or nothing.
    for (unsigned int g = 0; g < gauge_list.size(); ++g)
      {
        bool near_a_body = false;
        for (const auto &b : scene.bodies)
          {
            if (b.shape == "mesh")
              {
                near_a_body = true; // its extent is the Gmsh file's
                break;
              }
            double out2 = 0.0; // squared distance from the shape
            if (b.shape == "box")
              for (unsigned int k = 0; k < d; ++k)
                {
                  const double o =
                    std::max({b.lower_corner[k] - gauge_list[g][k], gauge_list[g][k] - b.upper_corner[k], 0.0});
                  out2 += o * o;
                }
            else
              {
                double r2 = 0.0;
                for (unsigned int k = 0; k < d; ++k)
                  r2 += (gauge_list[g][k] - b.center[k]) * (gauge_list[g][k] - b.center[k]);
                out2 = std::pow(std::max(std::sqrt(r2) - b.radius, 0.0), 2);
              }
            if (out2 <= b.spacing * b.spacing)
              near_a_body = true;
          }
        if (!near_a_body)
          file.fail("Analysis/Gauge points", "point " + std::to_string(g + 1) +
                                                " lies farther than a spacing from every body");
      }
    const std::map<std::string, unsigned int> gauges_needed = {
      {"plane-wave", 2}, {"interface-wave", 2}, {"oscillating-plate", 1}, {"lame", 1}, {"bar-wall", 0}};
    if (gauges_needed.count(reference) &&
        gauge_list.size() < gauges_needed.at(reference))
      file.fail("Analysis/Gauge points", "'" + reference + "' needs " +
                                            std::to_string(gauges_needed.at(reference)) +
                                            " gauge point(s)");
    if (reference == "lame")
      {
        if (scene.geometry != "axisymmetric")
          file.fail("Analysis/Reference", "lame needs Geometry = axisymmetric");
        if (pressure == 0.0)
          file.fail("Analysis/Pressure", "lame needs the internal pressure (nonzero)");
      }
    if (fem_reference && scene.bodies[analysis_body(scene)].shape != "box")
      file.fail("Analysis/Body", "the '" + reference + "' reference needs a box body");
    if (reference == "bar-wall")
      {
        const auto &b   = scene.bodies[analysis_body(scene)];
        unsigned int n_walls = 0;
        for (unsigned int k = 0; k < d; ++k)
          n_walls += (b.lower_faces[k] == "wall") + (b.upper_faces[k] == "wall");
        if (n_walls != 1)
          file.fail("Bodies/" + b.name + "/Lower faces", "bar-wall needs exactly one wall face");
      }

    if (reference == "riemann")
      {
        for (const auto *entry : {&left_body, &right_body})
          if (scene.body_index(*entry) == static_cast<unsigned int>(-1))
            file.fail(entry == &left_body ? "Analysis/Left body" : "Analysis/Right body",
                       "unknown body '" + *entry + "'");
        for (const auto *entry : {&left_body, &right_body})
          {
            const auto &b = scene.bodies[scene.body_index(*entry)];
            if (scene.materials[scene.material_index(b.material)].equation_of_state != "ideal-gas")
              file.fail("Analysis/Reference", "riemann needs ideal-gas bodies");
          }
      }
    if (!(window[1] > window[0]))
      file.fail("Analysis/Window", "x_max must be above x_min");
  }

  unsigned int Parameters::analysis_body(const scene::Scene &scene) const
  {
    return body.empty() ? 0 : scene.body_index(body);
  }

  std::vector<std::vector<double>> Parameters::gauges() const
  {
    std::vector<std::vector<double>> points;
    for (const auto &item : scene::split(gauge_points, ';'))
      {
        std::vector<double> x;
        for (const auto &c : scene::split(item, ','))
          {
            std::size_t used = 0;
            try
              {
                x.push_back(std::stod(c, &used));
              }
            catch (const std::exception &)
              {
                used = 0;
              }
            if (used == 0 || c.find_first_not_of(" \t", used) != std::string::npos)
              throw std::invalid_argument("'" + c + "' is not a number");
          }
        points.push_back(x);
      }
    return points;
  }

} // namespace sphfem::analysis
