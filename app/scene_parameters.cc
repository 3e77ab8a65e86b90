#include <app/bodies.h>
#include <app/scene_parameters.h>
#include <fem/mesh.h>

#include <deal.II/base/function_parser.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/lac/vector.h>

#include <algorithm>
#include <cctype>
#include <iostream>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>

namespace sphfem::app
{
  using dealii::Patterns::Anything;
  using dealii::Patterns::Bool;
  using dealii::Patterns::Double;
  using dealii::Patterns::Integer;
  using dealii::Patterns::List;
  using dealii::Patterns::Selection;

  namespace
  {
    const Double   non_negative(0.0);
    const Double   any_double;
    const List     coordinates(Double(), 1, 3, ",");
    const List     boundary_list(Selection("free|wall|periodic|axis|clamped"), 1, 3, ",");
    const Anything any_text;
  } // namespace

  void MaterialParameters::declare(base::ParameterRegistry &r)
  {
    r.add("Equation of state", equation_of_state,
          "Equation of state: ideal-gas (p = (gamma - 1) rho e), mie-gruneisen "
          "(linear-Hugoniot reference, DESIGN.md section 4) or linear-elastic (small-strain "
          "isotropic elasticity from 'Young modulus' and 'Poisson ratio'; the FEM engine's "
          "material).",
          Selection("ideal-gas|mie-gruneisen|linear-elastic"));
    r.add("Gamma", gamma, "ideal-gas: ratio of specific heats gamma (-), > 1.", Double(1.0));
    r.add("Reference density", reference_density,
          "mie-gruneisen: reference density rho0 (kg/m^3), > 0.", non_negative);
    r.add("Bulk sound speed", bulk_sound_speed,
          "mie-gruneisen: c0 of the shock-velocity relation U_s = c0 + s u_p (m/s), > 0.",
          non_negative);
    r.add("Hugoniot slope", hugoniot_slope,
          "mie-gruneisen: s of U_s = c0 + s u_p (-), >= 0.", non_negative);
    r.add("Grueneisen coefficient", grueneisen,
          "mie-gruneisen: Grueneisen coefficient Gamma0 (-), >= 0.", non_negative);
    r.add("Young modulus", young_modulus, "linear-elastic: Young's modulus E (Pa), > 0.",
          non_negative);
    r.add("Poisson ratio", poisson_ratio,
          "linear-elastic: Poisson's ratio nu (-), in [0, 0.5).", any_double);
    r.add("Strength", strength,
          "SPH: deviatoric strength: none (hydrodynamic, as the founding paper), elastic "
          "(Jaumann-rate deviator, shear modulus), elastic-perfectly-plastic (von Mises, "
          "radial return to 'Yield stress') or johnson-cook (von Mises with the flow stress "
          "(A + B eps_p^n)(1 + C ln(rate / reference rate))(1 - T*^m)); needs a mie-gruneisen "
          "equation of state.",
          Selection("none|elastic|elastic-perfectly-plastic|johnson-cook"));
    r.add("Shear modulus", shear_modulus, "Strength: shear modulus G (Pa), > 0.", non_negative);
    r.add("Yield stress", yield_stress,
          "elastic-perfectly-plastic: von Mises yield stress Y (Pa), > 0.", non_negative);
    r.add("Johnson-Cook A", jc_a, "johnson-cook: initial yield stress A (Pa), > 0.", non_negative);
    r.add("Johnson-Cook B", jc_b, "johnson-cook: hardening modulus B (Pa), >= 0.", non_negative);
    r.add("Johnson-Cook n", jc_n, "johnson-cook: hardening exponent n (-), >= 0.", non_negative);
    r.add("Johnson-Cook C", jc_c, "johnson-cook: strain-rate coefficient C (-), >= 0.",
          non_negative);
    r.add("Johnson-Cook m", jc_m, "johnson-cook: thermal-softening exponent m (-), > 0.",
          non_negative);
    r.add("Reference strain rate", reference_strain_rate,
          "johnson-cook: reference strain rate of the rate term and of the fracture law (1/s), > 0.",
          non_negative);
    r.add("Room temperature", room_temperature,
          "Initial temperature, and T* = 0 of the Johnson-Cook laws (K), > 0.", non_negative);
    r.add("Melting temperature", melting_temperature,
          "johnson-cook: melting temperature, T* = 1 (K), > 'Room temperature'.", non_negative);
    r.add("Specific heat", specific_heat,
          "Specific heat c_p for the adiabatic heating by plastic work (J/(kg K)), >= 0; 0: "
          "the temperature stays at 'Room temperature'.",
          non_negative);
    r.add("Taylor-Quinney coefficient", taylor_quinney,
          "Fraction of the plastic work that heats (-), in [0, 1].", non_negative);
    r.add("Failure", failure,
          "Failure of a material point: none; plastic-strain (at 'Failure strain'); johnson-cook "
          "(damage D = sum d eps_p / eps_f reaches 1, eps_f from 'Johnson-Cook fracture'). A "
          "failed point carries no deviatoric and no tensile stress.",
          Selection("none|plastic-strain|johnson-cook"));
    r.add("Minimum pressure", minimum_pressure,
          "SPH: tensile limit of the pressure (spall cutoff), p >= this (Pa), <= 0; -1e30 (the "
          "default) is no limit. A hydrodynamic solid needs one: without it a stretched "
          "Mie-Gruneisen particle pair can feed its kinetic energy from an ever more negative "
          "internal energy (measured in the paper case at 2000 m/s).",
          any_double);
    r.add("Failure strain", failure_strain,
          "plastic-strain: the equivalent plastic strain at failure (-), > 0.", non_negative);
    r.add("Johnson-Cook fracture", jc_fracture,
          "johnson-cook failure: 'D1, D2, D3, D4, D5' of eps_f = (D1 + D2 exp(D3 s*))(1 + D4 "
          "ln rate*)(1 + D5 T*), s* = -p / sigma_eq (-).",
          List(Double(), 5, 5, ","));
  }

  materials::LinearElastic elastic_constants(const MaterialParameters &m)
  {
    if (m.equation_of_state == "linear-elastic")
      return materials::LinearElastic::from_young_poisson(m.young_modulus, m.poisson_ratio);
    return materials::LinearElastic::from_bulk_shear(
      m.reference_density * m.bulk_sound_speed * m.bulk_sound_speed, m.shear_modulus);
  }

  materials::StrengthModel strength_model(const MaterialParameters &m)
  {
    using Kind = materials::StrengthModel::Kind;
    using Failure = materials::StrengthModel::Failure;
    materials::StrengthModel model;
    model.kind = m.strength == "elastic"                   ? Kind::elastic :
                 m.strength == "elastic-perfectly-plastic" ? Kind::perfectly_plastic :
                 m.strength == "johnson-cook"              ? Kind::johnson_cook :
                                                             Kind::none;
    model.shear_modulus = m.shear_modulus;
    model.yield_stress  = m.yield_stress;
    model.johnson_cook  = {m.jc_a, m.jc_b, m.jc_n, m.jc_c, m.jc_m, m.reference_strain_rate,
                           m.room_temperature, m.melting_temperature};
    model.failure = m.failure == "plastic-strain" ? Failure::plastic_strain :
                    m.failure == "johnson-cook"   ? Failure::johnson_cook :
                                                    Failure::none;
    model.failure_strain = m.failure_strain;
    model.minimum_pressure = m.minimum_pressure <= -1e30 ? -std::numeric_limits<double>::infinity() :
                                                           m.minimum_pressure;
    model.fracture       = {m.jc_fracture[0], m.jc_fracture[1], m.jc_fracture[2], m.jc_fracture[3],
                            m.jc_fracture[4], m.reference_strain_rate};
    model.specific_heat  = m.specific_heat;
    model.taylor_quinney = m.taylor_quinney;
    if (m.equation_of_state == "linear-elastic" && m.strength == "none")
      {
        model.kind          = Kind::elastic;
        model.shear_modulus = elastic_constants(m).mu;
      }
    return model;
  }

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
  }

  void BodyParameters::declare(base::ParameterRegistry &r)
  {
    r.add("Material", material, "Name of a subsection of 'Materials' (mandatory).", any_text,
          true);
    r.add("Shape", shape,
          "Region of the body: box (Lower corner, Upper corner), ball (Center, Radius; SPH "
          "only) or mesh (a Gmsh file, 'Mesh file'; FEM only).",
          Selection("box|ball|mesh"));
    r.add("Lower corner", lower_corner, "box: lowest corner, one coordinate per dimension (m).",
          coordinates);
    r.add("Upper corner", upper_corner, "box: highest corner, one coordinate per dimension (m).",
          coordinates);
    r.add("Center", center, "ball: centre, one coordinate per dimension (m).", coordinates);
    r.add("Radius", radius, "ball: radius (m), > 0.", non_negative);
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
    r.add("Position noise", position_noise,
          "SPH: each particle is moved off its lattice node by a uniform random amount of up to "
          "this fraction of the spacing in every direction (-), in [0, 0.25) (a fixed seed: the "
          "same scene gives the same particles). 0: the perfect lattice.",
          non_negative);
    r.add("Density", density, "Initial density (kg/m^3), > 0 (mandatory).", any_double, true);
    r.add("Pressure", pressure,
          "Initial pressure (Pa); the internal energy follows from the EOS.", any_double);
    r.add("Velocity", velocity, "Initial velocity, one component per dimension (m/s).",
          coordinates);
    r.add("Velocity function", velocity_function,
          "FEM: initial velocity as expressions of x and y separated by ';' (m/s), e.g. "
          "'0; 0.01*sin(pi*x)'; empty: the constant 'Velocity'.",
          any_text);
    r.add("Mesh file", mesh_file,
          "mesh: Gmsh .msh file (relative to the scene file's folder); physical surfaces become "
          "the body, physical lines boundary tags.",
          any_text);
    r.add("Mesh boundaries", mesh_boundaries,
          "mesh: conditions of the Gmsh boundary tags, 'TAG: CONDITION, ...' with CONDITION "
          "free|fixed|fixed-x|fixed-y|traction; tags not named are free.",
          any_text);
    r.add("Grading", grading,
          "FEM box: ratio of neighbouring element sizes per direction (-), >= 1: 1 is uniform; "
          "above 1 the elements grow from 'Spacing' at the 'Fine end'.",
          coordinates);
    r.add("Fine end", fine_end,
          "FEM box: per direction, the face where the graded elements are finest: lower|upper.",
          List(Selection("lower|upper"), 1, 3, ","));
    r.add("Lower faces", lower_faces,
          "FEM box: condition of the lower face of each direction: free, fixed (u = 0), roller "
          "(normal u = 0), fixed-x, fixed-y, wall (rigid frictionless wall at the face, "
          "unilateral) or traction ('Traction').",
          List(Selection("free|fixed|roller|fixed-x|fixed-y|wall|traction"), 1, 3, ","));
    r.add("Upper faces", upper_faces, "FEM box: as 'Lower faces', for the upper faces.",
          List(Selection("free|fixed|roller|fixed-x|fixed-y|wall|traction"), 1, 3, ","));
    r.add("Traction", traction,
          "FEM: traction vector on the faces of type traction, expressions of x, y and time t "
          "separated by ';' (Pa), e.g. '-1e6*(t<1e-6); 0'. In r-z (x = r, y = z).",
          any_text);
  }

  void DomainParameters::declare(base::ParameterRegistry &r)
  {
    r.add("Lower corner", lower_corner,
          "Lowest corner of the domain box, one coordinate per dimension (m).", coordinates);
    r.add("Upper corner", upper_corner,
          "Highest corner of the domain box, one coordinate per dimension (m).", coordinates);
    r.add("Lower boundary", lower_boundary,
          "Boundary on the lower face of each direction: free (free surface), wall (free-slip "
          "mirror wall), periodic (both faces of that direction), axis (r-z SPH: the symmetry "
          "axis, lower x face at x = 0) or clamped (SPH: a rigid no-slip face, mirror images "
          "with the velocity reversed and the stress kept: a built-in end).",
          boundary_list);
    r.add("Upper boundary", upper_boundary, "As 'Lower boundary', for the upper faces.",
          boundary_list);
  }

  void TimeParameters::declare(base::ParameterRegistry &r)
  {
    r.add("End time", end_time, "Simulated end time (s), > 0.", any_double);
    r.add("Max steps", max_steps, "Stop with an error after this many steps (-).",
          Integer(1));
  }

  void OutputParameters::declare(base::ParameterRegistry &r)
  {
    r.add("Snapshot interval", snapshot_interval,
          "Simulated time between particle snapshots (s), >= 0; 0 writes the first and the "
          "last state only.",
          non_negative);
    r.add("Write snapshots", write_snapshots, "Write ParaView snapshots (.pvd + .vtu).", Bool());
    r.add("Progress interval", progress_interval,
          "Wall-clock seconds between progress lines on the terminal (s), >= 0.", non_negative);
    r.add("Picture times", picture_times,
          "Simulated times of PNG pictures of the particles and the deformed mesh (s), "
          "comma-separated; a snapshot (and for the finite elements mesh_NNNNN.vtu) is written "
          "at each and tools/render.py draws them into pictures/ (one PNG per time and the "
          "sequence in one). Empty: no pictures.",
          List(Double(0.0), 0, 100, ","));
    r.add("Picture field", picture_field,
          "The field that colours the pictures: density, pressure, speed, von_mises, "
          "plastic_strain, temperature, damage or body.",
          Selection("density|pressure|speed|von_mises|plastic_strain|temperature|damage|body"));
    r.add("Checkpoint interval", checkpoint_interval,
          "Simulated time between HDF5 checkpoints checkpoint_NNNNN.h5 (s), >= 0; a run "
          "continues from one with 'sphfem SCENE --restart FILE'. 0: only the final state "
          "(checkpoint_final.h5) and the one SIGINT / SIGTERM write.",
          non_negative);
    r.add("History every", history_every,
          "Steps between the rows of history.csv (SPH: time, energies, energy error, each "
          "body's mean velocity; hybrid: time, SPH and FE energies, traction work, energy "
          "error) (-), >= 1.",
          Integer(1));
  }

  void SchemeEntries::declare(base::ParameterRegistry &r)
  {
    r.add("Reconstruction", reconstruction,
          "first-order: particle values meet at the contact; second-order: p and U are "
          "reconstructed linearly to the contact point with a limiter.",
          Selection("first-order|second-order"));
    r.add("Limiter", limiter, "Slope limiter of the second-order reconstruction.",
          Selection("minmod|van-leer"));
    r.add("Dissipation", dissipation,
          "full: the Riemann solution's dissipation; low: the low-dissipation limiter of Zhang, "
          "Hu & Adams (2017), dissipation only in compression.",
          Selection("full|low"));
    r.add("Impedance", impedance,
          "acoustic: Z = rho c; shock: Z = rho W(du) from each EOS's shock speed (two-shock "
          "approximation).",
          Selection("acoustic|shock"));
    r.add("Shock impedance passes", shock_passes,
          "Fixed-point passes of the shock impedance (-), >= 1.", Integer(1, 20));
    r.add("Shock switch", shock_switch,
          "Pairs approaching faster than this many sound speeds use first order (-), >= 0; "
          "0 switches it off.",
          non_negative);
    r.add("Smoothing factor", smoothing_factor,
          "eta in h = eta (m/rho)^(1/dim) (-), > 0. 1.2 gives about 20 neighbours in 2D.",
          any_double);
    r.add("CFL number", cfl, "C in dt = C min h / (c + |v|) (-), in (0, 1].", any_double);
    r.add("Density change", density_change,
          "Largest relative density change allowed in one step (-), in (0, 0.5].", any_double);
    r.add("Artificial stress", artificial_stress,
          "Tensile-instability remedy (Monaghan 2000): eps of the artificial pressure "
          "(R_i + R_j) f^n added to the contact pressure, R = eps max(sigma_1, 0) (-), >= 0; "
          "0 switches it off, 0.3 is the usual value.",
          non_negative);
    r.add("Artificial stress exponent", artificial_stress_exponent,
          "n of the artificial stress, f = W(d, h) / W(h / eta, h) (-), > 0.", non_negative);
    r.add("Corrected forces", corrected_forces,
          "Second order, solids: the pair forces with the kernel correction (the pair stress on "
          "(B_i + B_j) e / 2, B = M^-1 the inverse kernel moment), so the particles next to a "
          "free surface transmit their full stress: a plate of 8 rows bends 5 % too softly "
          "without it, an axial wave runs 5 % slow (cases/oscillating_plate/sph.prm). Momentum "
          "stays conserved pair by pair; default false (the published cases were run without).",
          Bool());
  }

  sph::SchemeParameters SchemeEntries::to_scheme() const
  {
    sph::SchemeParameters s;
    s.reconstruction   = reconstruction == "first-order" ? sph::Reconstruction::first_order :
                                                           sph::Reconstruction::second_order;
    s.limiter          = limiter == "minmod" ? sph::Limiter::minmod : sph::Limiter::van_leer;
    s.dissipation      = dissipation == "low" ? sph::Dissipation::low : sph::Dissipation::full;
    s.impedance        = impedance == "shock" ? sph::Impedance::shock : sph::Impedance::acoustic;
    s.shock_passes     = shock_passes;
    s.shock_switch     = shock_switch;
    s.smoothing_factor = smoothing_factor;
    s.cfl              = cfl;
    s.density_change   = density_change;
    s.artificial_stress          = artificial_stress;
    s.artificial_stress_exponent = artificial_stress_exponent;
    s.corrected_forces           = corrected_forces;
    return s;
  }

  std::string SchemeEntries::describe() const
  {
    std::string d = reconstruction;
    if (reconstruction == "second-order")
      d += "/" + limiter;
    d += "/" + dissipation + "-dissipation/" + impedance + "-impedance";
    if (artificial_stress > 0.0)
      d += "/artificial-stress";
    if (corrected_forces)
      d += "/corrected-forces";
    return d;
  }

  void AnalysisParameters::declare(base::ParameterRegistry &r)
  {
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
          "head radius, crater lip height; no reference values).",
          Selection("none|riemann|noh|plate-impact|plane-wave|bar-wall|oscillating-plate|lame|penetration|interface-wave"));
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
  }

  void HybridParameters::declare(base::ParameterRegistry &r)
  {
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
          "kernel supports 2h (-), >= 1 (DESIGN.md section 7).",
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
  }

  void SceneParameters::declare(base::ParameterRegistry &r,
                                const std::vector<std::string> &material_names,
                                const std::vector<std::string> &body_names)
  {
    r.add("Dimension", dimension, "Space dimension (-): 1 or 2 (3 is accepted for SPH).",
          Integer(1, 3));
    r.add("Mode", mode,
          "sph: everything in particles; fem: the bodies are meshed with finite elements "
          "(linear elastodynamics, 2D); hybrid: SPH inside 'Hybrid/SPH zone', finite elements "
          "outside, joined by an interface particle layer (2D).",
          Selection("sph|fem|hybrid"));
    r.add("Geometry", geometry,
          "2D geometry: plane (plane strain for solids) or axisymmetric (x = r >= 0, y = z; "
          "SPH masses are per radian, the domain's lower x boundary is the axis).",
          Selection("plane|axisymmetric"));
    r.enter_subsection("Time");
    time.declare(r);
    r.leave_subsection();
    r.enter_subsection("Output");
    output.declare(r);
    r.leave_subsection();
    r.enter_subsection("SPH");
    scheme.declare(r);
    r.leave_subsection();
    r.enter_subsection("FEM");
    fem.declare(r);
    r.leave_subsection();
    r.enter_subsection("Domain");
    domain.declare(r);
    r.leave_subsection();
    r.enter_subsection("Analysis");
    analysis.declare(r);
    r.leave_subsection();
    r.enter_subsection("Hybrid");
    hybrid.declare(r);
    r.leave_subsection();

    materials.resize(material_names.size());
    bodies.resize(body_names.size());
    r.enter_subsection("Materials");
    for (unsigned int k = 0; k < materials.size(); ++k)
      {
        materials[k].name = material_names[k];
        r.enter_subsection(material_names[k]);
        materials[k].declare(r);
        r.leave_subsection();
      }
    r.leave_subsection();
    r.enter_subsection("Bodies");
    for (unsigned int k = 0; k < bodies.size(); ++k)
      {
        bodies[k].name = body_names[k];
        r.enter_subsection(body_names[k]);
        bodies[k].declare(r);
        r.leave_subsection();
      }
    r.leave_subsection();
  }

  unsigned int SceneParameters::material_index(const std::string &name) const
  {
    for (unsigned int k = 0; k < materials.size(); ++k)
      if (materials[k].name == name)
        return k;
    return static_cast<unsigned int>(-1);
  }

  std::string SceneParameters::scene_directory() const
  {
    const auto slash = scene_file.find_last_of('/');
    return slash == std::string::npos ? "." : scene_file.substr(0, slash);
  }

  unsigned int SceneParameters::analysis_body() const
  {
    return analysis.body.empty() ? 0 : body_index(analysis.body);
  }

  std::vector<std::vector<double>> SceneParameters::gauges() const
  {
    std::vector<std::vector<double>> points;
    for (const auto &item : split(analysis.gauge_points, ';'))
      {
        std::vector<double> x;
        for (const auto &c : split(item, ','))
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

  std::vector<unsigned int> SceneParameters::bond_groups() const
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

  bool SceneParameters::in_sph_zone(const std::array<double, 3> &x) const
  {
    return x[0] > hybrid.zone_lower[0] && x[0] < hybrid.zone_upper[0] &&
           x[1] > hybrid.zone_lower[1] && x[1] < hybrid.zone_upper[1];
  }

  void SceneParameters::validate_hybrid_body(const base::SceneFile &   scene,
                                             const BodyParameters &    b,
                                             const MaterialParameters &m) const
  {
    const std::string p      = "Bodies/" + b.name + "/";
    const auto        points = fill_body(*this, body_index(b.name));
    bool              outside = false, inside = false;
    for (const auto &x : points)
      (in_sph_zone(x) ? inside : outside) = true;
    if (!outside)
      return; // all SPH
    if (b.shape != "box")
      scene.fail(p + "Shape", "a body that reaches out of 'Hybrid/SPH zone' is meshed there, so it "
                              "must be a box (it is a " + b.shape + ")");
    if (m.equation_of_state == "ideal-gas" ||
        (m.equation_of_state == "mie-gruneisen" && !(m.shear_modulus > 0.0)))
      scene.fail(p + "Material", "the finite-element part of '" + b.name +
                                   "' needs an elastic solid: a linear-elastic material or a "
                                   "mie-gruneisen one with a shear modulus");
    // The zone crosses the body from face to face in one direction and cuts it in the other
    // on a lattice line.
    unsigned int n_cut = 0;
    for (unsigned int k = 0; k < 2 && inside; ++k)
      {
        const bool covers = hybrid.zone_lower[k] <= b.lower_corner[k] &&
                            hybrid.zone_upper[k] >= b.upper_corner[k];
        if (covers)
          continue;
        ++n_cut;
        for (const double c : {hybrid.zone_lower[k], hybrid.zone_upper[k]})
          if (c > b.lower_corner[k] && c < b.upper_corner[k])
            {
              const double cells = (c - b.lower_corner[k]) / b.spacing;
              if (std::abs(cells - std::round(cells)) > 1e-6)
                scene.fail("Hybrid/SPH zone lower corner",
                           "the zone cuts body '" + b.name + "' at " + std::to_string(c) +
                             ", which is not on its lattice (lower corner + a multiple of the "
                             "spacing " + std::to_string(b.spacing) + ")");
            }
      }
    if (n_cut > 1)
      scene.fail("Hybrid/SPH zone lower corner",
                 "the zone must cross body '" + b.name + "' from face to face in x or in y");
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
            scene.fail(p + entry, e.what());
          }
    try
      {
        parse_vector_function(b.traction, true);
      }
    catch (const std::exception &e)
      {
        scene.fail(p + "Traction", e.what());
      }
  }

  void SceneParameters::validate_fem_body(const base::SceneFile &   scene,
                                          const BodyParameters &    b,
                                          const MaterialParameters &m) const
  {
    const std::string p = "Bodies/" + b.name + "/";
    if (m.equation_of_state != "linear-elastic")
      scene.fail(p + "Material", "Mode = fem needs a linear-elastic material ('" + m.name +
                                   "' is " + m.equation_of_state + ")");
    if (b.shape == "ball")
      scene.fail(p + "Shape", "Mode = fem meshes box or mesh bodies, not balls");
    if (b.shape == "mesh")
      {
        if (b.mesh_file.empty())
          scene.fail(p + "Mesh file", "a mesh body needs a Gmsh file");
        const std::string path =
          b.mesh_file[0] == '/' ? b.mesh_file : scene_directory() + "/" + b.mesh_file;
        if (!std::ifstream(path))
          scene.fail(p + "Mesh file", "cannot open '" + path + "'");
        try
          {
            mesh_boundary_conditions(b);
          }
        catch (const std::exception &e)
          {
            scene.fail(p + "Mesh boundaries", e.what());
          }
      }
    for (const auto &[entry, list] :
         {std::pair<std::string, const std::vector<std::string> *>{"Lower faces", &b.lower_faces},
          {"Upper faces", &b.upper_faces},
          {"Fine end", &b.fine_end}})
      if (list->size() != dimension)
        scene.fail(p + entry, "expected one value per direction");
    if (b.grading.size() != dimension)
      scene.fail(p + "Grading", "expected one ratio per direction");
    for (const double g : b.grading)
      if (!(g >= 1.0))
        scene.fail(p + "Grading", "ratios must be >= 1 (got " + std::to_string(g) + ")");
    try
      {
        parse_vector_function(b.traction, true);
      }
    catch (const std::exception &e)
      {
        scene.fail(p + "Traction", e.what());
      }
    if (!b.velocity_function.empty())
      try
        {
          parse_vector_function(b.velocity_function, false);
        }
      catch (const std::exception &e)
        {
          scene.fail(p + "Velocity function", e.what());
        }
    if (geometry == "axisymmetric" && b.shape == "box" && b.lower_corner[0] < 0.0)
      scene.fail(p + "Lower corner", "axisymmetric bodies lie at r = x >= 0");
  }

  std::map<unsigned int, std::string> mesh_boundary_conditions(const BodyParameters &b)
  {
    std::map<unsigned int, std::string> out;
    for (const auto &item : split(b.mesh_boundaries, ','))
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

  unsigned int SceneParameters::body_index(const std::string &name) const
  {
    for (unsigned int k = 0; k < bodies.size(); ++k)
      if (bodies[k].name == name)
        return k;
    return static_cast<unsigned int>(-1);
  }

  SceneParameters SceneParameters::read(const std::string &file,
                                        const std::vector<std::string> &overrides)
  {
    base::SceneFile          scene(file);
    dealii::ParameterHandler prm;
    base::ParameterRegistry  registry(prm);
    SceneParameters          params;
    params.declare(registry, scene.subsections_of("Materials"), scene.subsections_of("Bodies"));
    scene.apply(registry, overrides);
    params.broadcast_defaults(scene);
    params.scene_name = scene.scene_name();
    params.scene_file = file;
    params.validate(scene);
    std::ostringstream used;
    prm.print_parameters(used, dealii::ParameterHandler::PRM |
                                 dealii::ParameterHandler::KeepDeclarationOrder);
    params.used_parameters = used.str();
    return params;
  }

  void SceneParameters::print_defaults(std::ostream &out)
  {
    dealii::ParameterHandler prm;
    base::ParameterRegistry  registry(prm);
    SceneParameters          params;
    params.bodies.resize(1);
    params.bodies[0].material = "gas";
    params.bodies[0].pressure = 1.0;
    params.declare(registry, {"gas"}, {"block"});
    out << "# sphfem scene with every entry at its default value. SI units throughout.\n"
        << "# 'Materials' and 'Bodies' hold one subsection per material / body; the names\n"
        << "# ('gas', 'block') are the scene's own choice.\n";
    prm.print_parameters(out, dealii::ParameterHandler::PRM |
                                dealii::ParameterHandler::KeepDeclarationOrder);
  }

  void SceneParameters::broadcast_defaults(const base::SceneFile &scene)
  {
    // A vector entry left at its one-value default holds that value in every direction.
    auto fill = [&](const std::string &path, auto &v) {
      if (!scene.is_set(path) && v.size() == 1)
        v.resize(dimension, v[0]);
    };
    fill("Domain/Lower corner", domain.lower_corner);
    fill("Domain/Upper corner", domain.upper_corner);
    fill("Domain/Lower boundary", domain.lower_boundary);
    fill("Domain/Upper boundary", domain.upper_boundary);
    for (auto &b : bodies)
      {
        const std::string p = "Bodies/" + b.name + "/";
        fill(p + "Lower corner", b.lower_corner);
        fill(p + "Upper corner", b.upper_corner);
        fill(p + "Center", b.center);
        fill(p + "Lattice origin", b.lattice_origin);
        fill(p + "Velocity", b.velocity);
        fill(p + "Grading", b.grading);
        fill(p + "Fine end", b.fine_end);
        fill(p + "Lower faces", b.lower_faces);
        fill(p + "Upper faces", b.upper_faces);
      }
  }

  void SceneParameters::validate(const base::SceneFile &scene) const
  {
    const unsigned int d = dimension;
    auto check_dim = [&](const std::string &path, const std::vector<double> &v) {
      if (v.size() != d)
        scene.fail(path, "expected " + std::to_string(d) + " comma-separated values for " +
                           std::to_string(d) + "D, got " + std::to_string(v.size()));
    };
    auto positive = [&](const std::string &path, const double v) {
      if (!(v > 0.0))
        scene.fail(path, "must be > 0 (got " + std::to_string(v) + ")");
    };

    const bool fem_mode    = mode == "fem";
    const bool hybrid_mode = mode == "hybrid";
    if (hybrid_mode)
      {
        if (d != 2)
          scene.fail("Dimension", "Mode = hybrid is two-dimensional (plane strain or axisymmetric)");
        for (unsigned int k = 0; k < 2; ++k)
          if (!(hybrid.zone_upper[k] > hybrid.zone_lower[k]))
            scene.fail("Hybrid/SPH zone upper corner",
                       "must be above 'SPH zone lower corner' in every direction");
        if (!(hybrid.layer_thickness >= 1.0))
          scene.fail("Hybrid/Interface layer",
                     "must be >= 1 kernel support (got " + std::to_string(hybrid.layer_thickness) + ")");
        if (hybrid.interface_stress == "sph" && hybrid.force_return != "layer")
          scene.fail("Hybrid/Interface stress",
                     "sph needs 'Force return = layer' (the layer's forces go back where its "
                     "particles are; got Force return = " + hybrid.force_return + ")");
        positive("FEM/CFL number", fem.cfl);
        if (fem.cfl > 1.0)
          scene.fail("FEM/CFL number", "must be <= 1 (got " + std::to_string(fem.cfl) + ")");
      }
    if (geometry == "axisymmetric" && d != 2)
      scene.fail("Geometry", "axisymmetric geometry needs Dimension = 2");
    if (geometry == "axisymmetric" && !fem_mode && d == 2)
      {
        if (domain.lower_boundary.size() != 2 || domain.lower_boundary[0] != "axis")
          scene.fail("Domain/Lower boundary", "axisymmetric SPH needs 'axis' on the lower x face");
        if (domain.lower_corner.size() == 2 && domain.lower_corner[0] != 0.0)
          scene.fail("Domain/Lower corner", "the axis of axisymmetric SPH is at x = 0");
      }
    for (unsigned int k = 0; k < domain.lower_boundary.size(); ++k)
      if ((domain.lower_boundary[k] == "axis" && (k != 0 || geometry != "axisymmetric")) ||
          (k < domain.upper_boundary.size() && domain.upper_boundary[k] == "axis"))
        scene.fail("Domain/Lower boundary",
                   "'axis' is the lower x face of an axisymmetric scene only");
    if (fem_mode && d != 2)
      scene.fail("Dimension", "Mode = fem is two-dimensional (plane strain or axisymmetric)");
    if (fem_mode)
      {
        positive("FEM/CFL number", fem.cfl);
        if (fem.cfl > 1.0)
          scene.fail("FEM/CFL number", "must be <= 1 (got " + std::to_string(fem.cfl) + ")");
      }
    positive("Time/End time", time.end_time);
    positive("SPH/Smoothing factor", scheme.smoothing_factor);
    positive("SPH/CFL number", scheme.cfl);
    if (scheme.cfl > 1.0)
      scene.fail("SPH/CFL number", "must be <= 1 (got " + std::to_string(scheme.cfl) + ")");
    positive("SPH/Density change", scheme.density_change);
    if (scheme.density_change > 0.5)
      scene.fail("SPH/Density change", "must be <= 0.5");
    if (scheme.corrected_forces && scheme.reconstruction != "second-order")
      scene.fail("SPH/Corrected forces", "needs 'Reconstruction = second-order'");

    check_dim("Domain/Lower corner", domain.lower_corner);
    check_dim("Domain/Upper corner", domain.upper_corner);
    if (domain.lower_boundary.size() != d)
      scene.fail("Domain/Lower boundary", "expected one boundary type per direction");
    if (domain.upper_boundary.size() != d)
      scene.fail("Domain/Upper boundary", "expected one boundary type per direction");
    for (unsigned int k = 0; k < d; ++k)
      {
        if (!(domain.upper_corner[k] > domain.lower_corner[k]))
          scene.fail("Domain/Upper corner", "must be above 'Lower corner' in every direction");
        if ((domain.lower_boundary[k] == "periodic") != (domain.upper_boundary[k] == "periodic"))
          scene.fail("Domain/Upper boundary",
                     "direction " + std::to_string(k) + " is periodic on one face only");
      }

    if (materials.empty())
      scene.fail("Materials", "the scene defines no material");
    for (const auto &m : materials)
      {
        const std::string p = "Materials/" + m.name + "/";
        if (m.equation_of_state == "ideal-gas" && !(m.gamma > 1.0))
          scene.fail(p + "Gamma", "must be > 1");
        if (m.equation_of_state == "mie-gruneisen")
          {
            positive(p + "Reference density", m.reference_density);
            positive(p + "Bulk sound speed", m.bulk_sound_speed);
          }
        if (m.strength != "none")
          {
            if (fem_mode)
              scene.fail(p + "Strength", "FEM materials are linear-elastic; strength is for SPH");
            if (m.equation_of_state != "mie-gruneisen")
              scene.fail(p + "Strength", "strength needs Equation of state = mie-gruneisen");
            if (d == 3)
              scene.fail(p + "Strength", "strength is available in 1D and 2D (plane strain, r-z)");
            positive(p + "Shear modulus", m.shear_modulus);
            if (m.strength == "elastic-perfectly-plastic")
              positive(p + "Yield stress", m.yield_stress);
            if (m.strength == "johnson-cook")
              {
                positive(p + "Johnson-Cook A", m.jc_a);
                positive(p + "Johnson-Cook m", m.jc_m);
                positive(p + "Reference strain rate", m.reference_strain_rate);
                if (!(m.melting_temperature > m.room_temperature))
                  scene.fail(p + "Melting temperature", "must be above 'Room temperature'");
              }
            if (m.taylor_quinney > 1.0)
              scene.fail(p + "Taylor-Quinney coefficient", "must be in [0, 1]");
          }
        if (m.failure != "none" && (m.strength == "none" || m.strength == "elastic"))
          scene.fail(p + "Failure", "failure needs a plastic strength model "
                                    "(elastic-perfectly-plastic or johnson-cook)");
        if (m.failure == "plastic-strain")
          positive(p + "Failure strain", m.failure_strain);
        if (m.minimum_pressure > 0.0)
          scene.fail(p + "Minimum pressure", "must be <= 0 (a tensile limit), got " +
                                               std::to_string(m.minimum_pressure));
        if (m.equation_of_state == "linear-elastic")
          {
            positive(p + "Young modulus", m.young_modulus);
            if (!(m.poisson_ratio >= 0.0 && m.poisson_ratio < 0.5))
              scene.fail(p + "Poisson ratio", "must be in [0, 0.5) (got " +
                                                std::to_string(m.poisson_ratio) + ")");
          }
      }

    if (bodies.empty())
      scene.fail("Bodies", "the scene defines no body");
    for (const auto &b : bodies)
      {
        const std::string p = "Bodies/" + b.name + "/";
        if (material_index(b.material) == static_cast<unsigned int>(-1))
          scene.fail(p + "Material", "unknown material '" + b.material + "'");
        positive(p + "Spacing", b.spacing);
        if (b.position_noise >= 0.25)
          scene.fail(p + "Position noise", "must be below 0.25 (got " +
                                             std::to_string(b.position_noise) + ")");
        positive(p + "Density", b.density);
        check_dim(p + "Velocity", b.velocity);
        check_dim(p + "Lattice origin", b.lattice_origin);
        if (b.shape == "box" || b.shape == "mesh")
          {
            check_dim(p + "Lower corner", b.lower_corner);
            check_dim(p + "Upper corner", b.upper_corner);
            for (unsigned int k = 0; k < d; ++k)
              if (!(b.upper_corner[k] > b.lower_corner[k]))
                scene.fail(p + "Upper corner", "must be above 'Lower corner' in every direction");
          }
        else
          {
            check_dim(p + "Center", b.center);
            positive(p + "Radius", b.radius);
          }
        for (const auto &c : b.carve_out)
          if (body_index(c) == static_cast<unsigned int>(-1) || c == b.name)
            scene.fail(p + "Carve out", "'" + c + "' is not another body of the scene");
        if (b.fixed && fem_mode)
          scene.fail(p + "Fixed", "FEM bodies are clamped with fixed faces, not 'Fixed'");
        for (const auto &c : b.welded_to)
          if (body_index(c) == static_cast<unsigned int>(-1) || c == b.name)
            scene.fail(p + "Welded to", "'" + c + "' is not another body of the scene");
        const auto &m = materials[material_index(b.material)];
        if (!fem_mode && m.equation_of_state == "ideal-gas" && !(b.pressure > 0.0))
          scene.fail(p + "Pressure", "an ideal gas needs a pressure > 0");
        if (fem_mode)
          validate_fem_body(scene, b, m);
        else
          {
            if (b.shape == "mesh")
              scene.fail(p + "Shape", "mesh bodies are for Mode = fem (SPH fills box or ball)");
            if (m.equation_of_state == "linear-elastic" && d == 3)
              scene.fail(p + "Material", "linear-elastic SPH (elastic strength) is 1D and 2D");
            if (hybrid_mode)
              validate_hybrid_body(scene, b, m);
          }
      }

    // Bodies may not overlap (unless one carves the other out), and must fit inside walls and
    // periodic faces.
    std::vector<std::vector<Point3>> points(bodies.size());
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        if (bodies[b].shape == "mesh")
          continue;
        points[b] = fill_body(*this, b);
        if (points[b].empty())
          scene.fail("Bodies/" + bodies[b].name + "/Spacing",
                     "the body holds no lattice point (spacing larger than the body?)");
        for (const auto &x : points[b])
          for (unsigned int k = 0; k < d && !fem_mode && (!hybrid_mode || in_sph_zone(x)); ++k)
            if ((domain.lower_boundary[k] != "free" && x[k] < domain.lower_corner[k]) ||
                (domain.upper_boundary[k] != "free" && x[k] > domain.upper_corner[k]))
              scene.fail("Bodies/" + bodies[b].name + "/Shape",
                         "the body does not fit inside the domain's walls / periodic faces");
      }
    for (unsigned int a = 0; a < bodies.size(); ++a)
      for (unsigned int b = 0; b < bodies.size(); ++b)
        if (a != b)
          for (const auto &x : points[b])
            if (inside_body(*this, a, x))
              scene.fail("Bodies/" + bodies[b].name + "/Shape",
                         "body '" + bodies[b].name + "' overlaps body '" + bodies[a].name + "'");

    const bool fem_reference = analysis.reference != "none" && analysis.reference != "riemann" &&
                               analysis.reference != "noh" && analysis.reference != "plate-impact" &&
                               analysis.reference != "penetration" &&
                               analysis.reference != "interface-wave" &&
                               !(analysis.reference == "oscillating-plate" && !fem_mode);
    if (hybrid_mode && analysis.reference != "none" && analysis.reference != "penetration" &&
        analysis.reference != "interface-wave" && analysis.reference != "oscillating-plate")
      scene.fail("Analysis/Reference", "Mode = hybrid has the references none, penetration, "
                                       "interface-wave and oscillating-plate, not '" +
                                         analysis.reference + "'");
    if (analysis.reference == "oscillating-plate" && !fem_mode && d != 2)
      scene.fail("Analysis/Reference", "oscillating-plate needs Dimension = 2");
    if (analysis.reference == "interface-wave")
      {
        if (!hybrid_mode)
          scene.fail("Analysis/Reference", "interface-wave is a reference for Mode = hybrid");
        if (!(analysis.time_window[1] > analysis.time_window[0] && analysis.time_window[0] > 0.0))
          scene.fail("Analysis/Time window", "interface-wave needs 0 < t0 < t1");
      }
    if (analysis.reference == "penetration")
      {
        if (d != 2)
          scene.fail("Analysis/Reference", "penetration needs Dimension = 2");
        for (const auto *entry : {&analysis.projectile, &analysis.target})
          {
            const unsigned int b = body_index(*entry);
            if (b == static_cast<unsigned int>(-1) || bodies[b].shape != "box")
              scene.fail(entry == &analysis.projectile ? "Analysis/Projectile" : "Analysis/Target",
                         "penetration needs the name of a box body, got '" + *entry + "'");
          }
      }
    for (const double t : output.picture_times)
      if (t > time.end_time)
        scene.fail("Output/Picture times", "a picture time is after 'Time/End time'");
    if (!output.picture_times.empty() && d != 2)
      scene.fail("Output/Picture times", "pictures are drawn for 2D scenes");
    if (analysis.reference == "plate-impact")
      for (const auto *entry : {&analysis.left_body, &analysis.right_body})
        {
          const unsigned int b = body_index(*entry);
          if (b == static_cast<unsigned int>(-1) || bodies[b].shape != "box" ||
              materials[material_index(bodies[b].material)].equation_of_state != "mie-gruneisen")
            scene.fail(entry == &analysis.left_body ? "Analysis/Left body" : "Analysis/Right body",
                       "plate-impact needs two box bodies of a mie-gruneisen material");
        }
    if (fem_reference && !fem_mode && !hybrid_mode)
      scene.fail("Analysis/Reference", "'" + analysis.reference + "' is a reference for Mode = fem");
    if (!fem_reference && fem_mode && analysis.reference != "none")
      scene.fail("Analysis/Reference", "'" + analysis.reference + "' is a reference for Mode = sph");
    if (!analysis.body.empty() && body_index(analysis.body) == static_cast<unsigned int>(-1))
      scene.fail("Analysis/Body", "unknown body '" + analysis.body + "'");
    std::vector<std::vector<double>> gauge_list;
    try
      {
        gauge_list = gauges();
      }
    catch (const std::exception &e)
      {
        scene.fail("Analysis/Gauge points", e.what());
      }
    for (const auto &g : gauge_list)
      if (g.size() != d)
        scene.fail("Analysis/Gauge points", "every point needs " + std::to_string(d) +
                                              " coordinates separated by ','");
    const std::map<std::string, unsigned int> gauges_needed = {
      {"plane-wave", 2}, {"interface-wave", 2}, {"oscillating-plate", 1}, {"lame", 1}, {"bar-wall", 0}};
    if (gauges_needed.count(analysis.reference) &&
        gauge_list.size() < gauges_needed.at(analysis.reference))
      scene.fail("Analysis/Gauge points", "'" + analysis.reference + "' needs " +
                                            std::to_string(gauges_needed.at(analysis.reference)) +
                                            " gauge point(s)");
    if (analysis.reference == "lame")
      {
        if (geometry != "axisymmetric")
          scene.fail("Analysis/Reference", "lame needs Geometry = axisymmetric");
        if (analysis.pressure == 0.0)
          scene.fail("Analysis/Pressure", "lame needs the internal pressure (nonzero)");
      }
    if (fem_reference && bodies[analysis_body()].shape != "box")
      scene.fail("Analysis/Body", "the '" + analysis.reference + "' reference needs a box body");
    if (analysis.reference == "bar-wall")
      {
        const auto &b   = bodies[analysis_body()];
        unsigned int n_walls = 0;
        for (unsigned int k = 0; k < d; ++k)
          n_walls += (b.lower_faces[k] == "wall") + (b.upper_faces[k] == "wall");
        if (n_walls != 1)
          scene.fail("Bodies/" + b.name + "/Lower faces", "bar-wall needs exactly one wall face");
      }

    if (analysis.reference == "riemann")
      {
        for (const auto *entry : {&analysis.left_body, &analysis.right_body})
          if (body_index(*entry) == static_cast<unsigned int>(-1))
            scene.fail(entry == &analysis.left_body ? "Analysis/Left body" : "Analysis/Right body",
                       "unknown body '" + *entry + "'");
        for (const auto *entry : {&analysis.left_body, &analysis.right_body})
          {
            const auto &b = bodies[body_index(*entry)];
            if (materials[material_index(b.material)].equation_of_state != "ideal-gas")
              scene.fail("Analysis/Reference", "riemann needs ideal-gas bodies");
          }
      }
    if (!(analysis.window[1] > analysis.window[0]))
      scene.fail("Analysis/Window", "x_max must be above x_min");
  }
} // namespace sphfem::app
