#pragma once
/**
 * @file fem/solid.h
 * The large-deformation explicit FE solid (DESIGN.md section 10): the FEM-only mode's solver for
 * impact, on deal.II, in plane strain or r-z (x = r, y = z), on MPI.
 *
 * - Kinematics: updated Lagrangian; the mesh moves with the nodes. Velocity Verlet in time
 *   (the central-difference scheme of the explicit codes, with a step that changes):
 *     v^{n+1/2} = v^n + dt/2 a^n,  x^{n+1} = x^n + dt v^{n+1/2},
 *     stress and forces at n+1 from v^{n+1/2} on the mid-step configuration,
 *     v^{n+1} = v^{n+1/2} + dt/2 a^{n+1}.
 * - Elements: bilinear quadrilaterals with a lumped mass (a quarter of the element's mass at each
 *   node; per radian in r-z). 'one-point': one quadrature point at the centre (no volumetric
 *   locking under isochoric plastic flow) with Flanagan-Belytschko hourglass control, viscous
 *   f = -4 kappa rho c sqrt(A) (gamma . v) gamma or stiffness (an incremental force
 *   kappa G (A b:b / 2) (gamma . v) dt, rotated with the element); 'full': 2 x 2 Gauss points
 *   (the naive element, which locks; no hourglass modes to control).
 * - Material points: fem/solid_element.h (the materials/ laws of the particles: Mie-Gruneisen or
 *   linear equation of state, elastic / perfectly plastic / linear hardening / Johnson-Cook
 *   strength with heating, damage, spall cutoff; the bulk viscosity in compression).
 * - r-z: the integrals carry the weight r (per radian), the hoop rate v_r / r and the hoop stress
 *   enter the point update and the radial force; u_r = 0 on the axis.
 * - Boundaries (fem/mesh.h): fixed / roller / fixed-x / fixed-y set the velocity components to
 *   zero; a rigid wall (box faces) is unilateral and frictionless: a node that would cross it
 *   is stopped on it, and the momentum and kinetic energy this takes are booked (the wall's
 *   impulse and its loss).
 * - The time step is recomputed every step from the current element lengths, sound speeds and
 *   viscosities, and reports the cell that set it.
 * - Energy account: kinetic + internal (including the viscous heating) + hourglass work + wall
 *   loss + contact work + eroded energy = the initial total, each work booked with the mean of
 *   the forces at the step's two ends (the forces the two half kicks apply); the momentum
 *   changes only by the walls' and constraints' impulses.
 * - Contact (optional, fem/contact.h): every body is its own mesh (never welded); node-to-segment
 *   penalty contact between all surfaces, those that erosion exposes included, computed each
 *   step from the surfaces gathered on every rank (the same bits everywhere); its work is
 *   booked as contact energy (trapezoidal: -dt (f^n + f^{n+1}) / 2 . v^{n+1/2}).
 * - Erosion (optional): an element whose point has failed (Johnson-Cook damage D >= 1), whose
 *   equivalent plastic strain reaches a limit, whose stable step falls under a fraction of the
 *   initial one, or that inverts, leaves the force computation, the time step and the energy
 *   of the live elements. Its mass stays at its nodes (the lumped masses do not change, so mass
 *   and momentum are exact); a node whose elements have all eroded flies on as a free mass
 *   point and stays a contact node. Its internal energy at erosion is booked as eroded energy
 *   (the nodes keep the kinetic energy), and its edges open to the contact surfaces. Further
 *   criteria: a damage D or a pressure p reached.
 * - Conversion (optional, `Erosion::convert`): an element that meets the erosion criteria leaves
 *   the solid with its mass, to become particles (coupling/conversion.h). It finishes the step
 *   in which it met them (its forces act in the second half kick, so the step's energy
 *   identity holds as in any other step; an element that inverts converts at once, with no
 *   forces, as it would erode), and leaves at its end with its state of that time: its record
 *   (corners, their velocities, the lumped mass it gave each corner, its points) goes to every
 *   rank (converted()), the lumped masses are summed again from the remaining cells and the
 *   next step's forces assembled without it; the next stable step is not its. The
 *   solid books what left: the internal energy of its points and the kinetic energy and
 *   momentum its corners' mass carried (the energy account and the momentum balance hold to
 *   round-off across a conversion); its edges open to the contact surfaces.
 * - Subcycling (optional, `SolidParameters::max_subcycles` > 1, one rank): where a few
 *   elements are sheared or crushed, their stable step falls far below the others' and would
 *   set everyone's. Instead, after each force evaluation the cells are ranked by their stable
 *   step s_c; with the k fastest cells "fast" the step is dt = min(s_(k+1), M s_(1)) (M the
 *   most substeps) and costs about 1.5 n + k (m - 1) cell updates (the rest of a step's work
 *   taken as half the element loop's; m = ceil(dt / s_(1))); the k of least cost per unit
 *   of time wins (at most a twentieth of the cells, at least 16; none at a rigid wall, whose
 *   reaction acts in the outer kicks). The fast nodes are all the nodes of fast cells. A
 *   step is then r-RESPA (Tuckerman, Berne and Martyna 1992) with the force split by cells:
 *     v += dt/2 M^-1 F_slow(x^n)      (every node: slow cells, contact, external forces)
 *     x += dt v                        (slow nodes)
 *     fast nodes: velocity Verlet in substeps h of F_fast (the fast cells alone, with their
 *       points updated over h), h = what is left of dt divided evenly at the fast cells'
 *       present stable step
 *     forces at n+1: slow cells over dt with the fast nodes' mean velocity (x^{n+1} - x^n) / dt,
 *       the fast cells over their last substep; contact
 *     v += dt/2 M^-1 F_slow(x^{n+1}), fast nodes also h/2 M^-1 F_fast(x^{n+1}).
 *   Each group's forces act on all its nodes with the same weights: momentum is conserved to
 *   round-off as in the single step; the energy account is the same (the fast cells' points
 *   book their own work each substep; the contact's work takes the mean velocity). The set
 *   chosen after a step is the next step's (its forces split again); it travels in the
 *   state, so a restart continues bit for bit.
 * - MPI: p4est partitions the cells; each rank computes its own and its ghost cells (the ghost
 *   cells to the same bits as their owners), sums at each of its nodes the forces of the node's
 *   cells in the order of their global index, and one ghost exchange a step brings the new
 *   velocities: the motion is the same to the last bit on any number of ranks.
 */
#include <base/sum_reduction.h>
#include <base/time_step.h>
#include <fem/cell_picture.h>
#include <fem/contact.h>
#include <fem/elastodynamics.h>
#include <fem/mesh.h>
#include <fem/solid_element.h>

#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/lac/la_parallel_vector.h>

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace sphfem::fem
{
  struct SolidParameters
  {
    enum class Integration
    {
      one_point,
      full
    };
    enum class Hourglass
    {
      viscous,
      stiffness,
      none
    };
    Geometry          geometry              = Geometry::plane_strain;
    Integration       integration           = Integration::one_point;
    Hourglass         hourglass             = Hourglass::viscous;
    double            hourglass_coefficient = 0.1;
    double            cfl                   = 0.8;
    /// Subcycling: the most substeps the fastest elements take in one step (1: none; see
    /// the file's comment).
    unsigned int      max_subcycles         = 1;
    solid::Viscosity  viscosity;
    std::vector<std::string> body_names; ///< for the time step's reason (empty: numbers)
    struct Contact
    {
      bool   enabled          = false;
      double stiffness_factor = 0.5; ///< f_s of fem/contact.h
      double friction         = 0.0; ///< Coulomb's mu
    } contact;
    struct Erosion
    {
      bool   enabled        = false;
      bool   on_failure     = true; ///< a failed point (damage D >= 1) erodes its element
      double plastic_strain = 0.0;  ///< erode at this equivalent plastic strain (0: never)
      double dt_ratio       = 0.0;  ///< erode when the element's step < ratio x the initial (0: never)
      double damage         = 0.0;  ///< erode at this Johnson-Cook damage D (0: never)
      double pressure       = 0.0;  ///< erode at this pressure p (Pa, compression; 0: never)
      /// Convert instead of erode: the element leaves the solid with its mass (see
      /// ExplicitSolid::converted()).
      bool convert = false;
      /// With conversion: an element that converts (by a criterion, or inverted) takes the
      /// live elements of its body whose centres lie within this distance of its centre
      /// (m, current configuration) with it, in the same step (0: none). The particles then
      /// meet the elements a margin away from the failing material, where the interface's
      /// ties hold.
      double buffer = 0.0;
    } erosion;
  };

  /// The solid's energy account (J, or J per radian in r-z), all ranks.
  struct SolidEnergy
  {
    double kinetic = 0.0, internal = 0.0;
    double viscous   = 0.0; ///< the bulk viscosity's work so far (part of `internal`)
    double hourglass = 0.0; ///< the work of the hourglass forces so far
    double wall_loss = 0.0; ///< kinetic energy taken by the rigid walls so far
    double contact   = 0.0; ///< work done against the contact forces so far
    double eroded    = 0.0; ///< internal energy of the eroded elements when they eroded
    /// Kinetic (their nodes' share) and internal energy of the converted elements when they
    /// left the solid
    double converted     = 0.0;
    double initial_total = 0.0;
    double total() const
    {
      return kinetic + internal + hourglass + wall_loss + contact + eroded + converted;
    }
    double balance() const
    {
      return total() - initial_total;
    }
  };

  /**
   * An element that left the solid by conversion (`SolidParameters::Erosion::convert`), as it
   * was at the end of the step in which it met the criterion: its corners now (counter-clockwise),
   * their velocities, the lumped mass each corner gave up (its share of the element's mass:
   * sum_q m_q N_k(xi_q)), and its material points with their masses (per radian in r-z). The
   * solid no longer holds any of it: the momentum sum_k node_mass_k v_k, the kinetic energy
   * sum_k node_mass_k |v_k|^2 / 2 and the internal energy sum_q m_q e_q are booked as converted.
   */
  struct ConvertedElement
  {
    unsigned int                        index = 0; ///< global (coarse) cell index
    unsigned int                        body  = 0;
    std::array<dealii::Point<2>, 4>     corner;
    std::array<dealii::Tensor<1, 2>, 4> velocity;
    std::array<double, 4>               node_mass{{0.0, 0.0, 0.0, 0.0}};
    std::vector<solid::PointState>      points;
    std::vector<double>                 point_mass;
  };

  class ExplicitSolid
  {
  public:
    using VectorType = dealii::LinearAlgebra::distributed::Vector<double>;
    using Vector2    = dealii::Tensor<1, 2>;

    /// Meshes the bodies (material id = body), one material per body. Throws
    /// std::runtime_error for a mesh or condition the solid cannot use.
    ExplicitSolid(MPI_Comm communicator, const std::vector<BodyMesh> &bodies,
                  const std::vector<solid::Material> &materials, const SolidParameters &parameters);
    ~ExplicitSolid();

    /// Initial velocity at every node (constrained components are set to zero); then the
    /// accounts start. Collective.
    void set_initial_velocity(const std::function<Vector2(const dealii::Point<2> &, unsigned int)> &v);
    /// The initial stable step (the contact stiffness refers to it).
    double initial_step() const
    {
      return initial_dt;
    }
    /// The stable step of the present state, and the cell that sets it.
    const base::TimeStep &stable_time_step() const
    {
      return stable;
    }
    /// One step of length dt. Collective.
    void step(double dt);
    /// The step in two halves, for a coupling whose forces depend on the positions at t_{n+1}
    /// (step() is both): the first half kick (with the external forces of t_n) and the
    /// drift; then, after set_external_forces() with the forces at t_{n+1} if any, the forces
    /// at t_{n+1}, the second half kick and the accounts. Collective.
    void begin_step(double dt);
    void end_step();

    /// The live surfaces as the contact sees them (fem/contact.h): the surface and free nodes
    /// (those with mass) in id order, the surface segments in (cell, edge) order, on every
    /// rank. Collective.
    void contact_surface(std::vector<contact::Node> &nodes, std::vector<contact::Segment> &segments) const;
    /// External forces on nodes (coarse vertex id, force: N, or N/rad in r-z; ids a rank does
    /// not own are left to their owner) for the following steps, until set again (empty:
    /// none): they act in both half kicks; their work goes to the kinetic energy and is
    /// external_work(), not part of the energy account.
    void set_external_forces(const std::vector<std::pair<unsigned long, Vector2>> &forces);
    /// The external forces' work in the last step (sum of dt/2 f . vbar over both half kicks,
    /// vbar the kick's mean velocity), all ranks.
    double external_work() const
    {
      return step_external_work;
    }

    const SolidEnergy &energy() const
    {
      return energies;
    }
    /// Momentum now, and the impulse the walls and constraints gave since t = 0 (all ranks).
    struct Momentum
    {
      Vector2 momentum, initial, impulse;
      Vector2 converted;   ///< handed to the particles with the converted elements' mass
      double  scale = 0.0; ///< sum of m |v| at t = 0
    };
    const Momentum &momentum() const
    {
      return momenta;
    }
    /// Body b's rigid-wall force over the last step (impulse / dt, positive when pushing).
    double wall_force(unsigned int body) const;
    double time() const
    {
      return current_time;
    }
    unsigned int n_steps() const
    {
      return step_count;
    }
    /// Subcycling: the substeps the fast cells took beyond the steps so far, and the most
    /// cells that took them in one step.
    unsigned long n_extra_substeps() const
    {
      return extra_substeps;
    }
    unsigned int max_fast_cells() const
    {
      return fast_cells_max;
    }
    unsigned int n_cells() const;
    unsigned int n_nodes() const;
    unsigned int n_ranks() const;
    /// Quadrature points per element (1 or 4).
    unsigned int n_points() const
    {
      return n_qp;
    }
    /// A probe at the node nearest to `x` (in the reference configuration; of the nearest the
    /// lowest vertex id): its index. Collective.
    unsigned int add_probe(const dealii::Point<2> &x);
    /// The probe's node: reference position, and displacement and velocity now (u_x, u_y,
    /// v_x, v_y), on every rank. Collective.
    dealii::Point<2>      probe_position(unsigned int probe) const;
    std::array<double, 4> probe(unsigned int probe) const;
    /// The current position of every node of body `body` on rank 0 (other ranks: empty).
    std::vector<dealii::Point<2>> node_positions(unsigned int body) const;
    /// Every locally owned cell, at the present time. Collective.
    std::vector<CellPicture> cell_pictures() const;
    /// The largest equivalent plastic strain of the live elements (all ranks).
    double max_plastic_strain() const;
    /// Eroded elements so far and their mass (per radian in r-z), all ranks.
    unsigned int n_eroded() const
    {
      return eroded_count;
    }
    double eroded_mass() const
    {
      return eroded_mass_total;
    }
    /// Converted elements so far and their mass (per radian in r-z), all ranks.
    unsigned int n_converted() const
    {
      return converted_count;
    }
    double converted_mass() const
    {
      return converted_mass_total;
    }
    /// The elements the last step converted, on every rank, in the order of their global
    /// index (the same on any number of ranks); empty after a step that converted none.
    const std::vector<ConvertedElement> &converted() const
    {
      return last_converted;
    }
    /// The last step's contact: node-segment pairs in contact, deepest penetration (m), and the
    /// wall time the contact (search, forces, gather) took over the run (s, this rank).
    unsigned int n_contacts() const
    {
      return last_contacts;
    }
    /// The total contact force on body b's nodes at the last evaluation (all ranks).
    Vector2 contact_force_on(const unsigned int body) const
    {
      return Vector2({body_contact[2 * body], body_contact[2 * body + 1]});
    }
    double max_penetration() const
    {
      return worst_penetration;
    }
    double contact_seconds() const
    {
      return contact_wall;
    }
    /// Every cell (live or eroded) as a sample on rank 0 (other ranks: empty): centroid, the
    /// mean of its nodes' velocities, its mass (per radian in r-z), body, eroded or not.
    struct CellSample
    {
      dealii::Point<2> centre;
      Vector2          velocity;
      double           mass = 0.0;
      double           size = 0.0; ///< its longest edge, initially (m): graded meshes
      unsigned int     body = 0;
      bool             eroded = false;
    };
    std::vector<CellSample> cell_samples() const;

    /// Everything a step carries to the next (a checkpoint): node positions, velocities and
    /// forces (by vertex index and component: the same order on any partition), the points'
    /// states (with their cells' indices), the accounts and the clock: a run continues on any
    /// number of ranks (bit for bit as the uninterrupted run on that number).
    struct State
    {
      unsigned int        n_ranks = 1, n_steps = 0;
      std::vector<double>      position, velocity, force, contact, points, accounts;
      std::vector<double>      allowance; ///< contact: (node id, allowance) pairs
      std::vector<std::string> reason; ///< the stable step's
      /// Subcycling (empty without): the substep limit, the substeps and largest fast set so
      /// far, the fast cells (count, global indices) and their forces (by vertex index and
      /// component).
      std::vector<double> subcycle;

    };
    /// Collective: rank 0 gets the whole state, the other ranks the scalars only.
    State state() const;
    /// Collective: every rank passes the whole state. Throws std::runtime_error for a state
    /// of another size.
    void restore(const State &state);
    /// Writes NaN into one node's velocity (the guard's test). Collective.
    void inject_nan();

    /// The guard: the first non-finite node value, else the first inverted element (a corner
    /// Jacobian <= 0), else the first non-finite point state. Collective.
    struct StateProblem
    {
      std::string      quantity, what;
      dealii::Point<2> x;
      unsigned int     body = 0;
    };
    StateProblem check_state() const;

  private:
    struct Cell
    {
      std::array<unsigned int, 8> dofs; ///< local indices, x and y of the ccw corners
      unsigned int                body  = 0;
      unsigned int                index = 0; ///< global (coarse) cell index
      std::array<unsigned int, 4> vertex{{0, 0, 0, 0}}; ///< the corners' coarse vertex ids
      std::array<double, 2>       hourglass{{0.0, 0.0}}; ///< the hourglass force (stiffness: its state; viscous: the last, for the work)
      double                      length = 0.0;
      double                      size   = 0.0; ///< its longest edge, initially (m)
    };
    void   setup(const std::vector<BodyMesh> &bodies);
    /// The element loop over this rank's and its ghost cells: point updates over dt (dt = 0:
    /// the forces of the present state), the forces at the owned DoFs, the stable step, this
    /// rank's sums (owned cells).
    void   element_loop(double dt);
    /// One cell's points, hourglass state and forces over dt (dt = 0: the present state's
    /// forces), its fate and sums in cell_outcome[c]; `substep`: a fast cell inside a step
    /// (no erosion decision but inversion).
    void   update_cell(std::size_t c, double dt, bool substep);
    /// Subcycling: the fast cells' substeps of the step dt after the outer kick (the slow
    /// nodes drift over dt, the fast ones in m substeps with their forces), leaving the fast
    /// nodes' mean velocity over the step in mean_velocity.
    void   subcycle(double dt);
    /// Subcycling: from the cells' stable steps of the last loop, the fast set and the step
    /// that costs least per unit of time (next_fast_cell, stable).
    void   choose_partition(double dt_min, unsigned int dt_cell);
    /// Subcycling: the chosen fast set becomes the present one (forces split again).
    void   apply_partition();
    /// fast_force[l] at the fast DoFs: the sum of the fast cells' forces.
    void   assemble_fast_forces();
    /// v += h fast_force / m at the fast DoFs.
    void   fast_kick(double h);
    void   finish_step(double dt);
    /// force[l] = the sum of the cell forces at owned DoF l, in the cells' global order (with
    /// a fast set and `split`: of the slow cells, the fast ones' in fast_force).
    void   assemble_forces(bool split = true);
    /// This rank's surface nodes (`mine`: their owned_nodes indices) and everyone's nodes and
    /// segments, sorted.
    void   gather_surface(std::vector<contact::Node> &nodes, std::vector<contact::Segment> &segments,
                          std::vector<unsigned int> &mine) const;
    /// v += h (force + external) / m over the owned DoFs, the external work booked.
    void   half_kick(double h);
    /// The constrained DoFs' velocities to zero, their impulse booked.
    void   constrain();
    /// Adds the contact forces of the present configuration to `force` and books their work
    /// over the step dt (collective).
    void   contact_forces(double dt);
    /// Erodes cell c: books its internal energy (owned cells) and zeroes its forces; with
    /// conversion, marks it converted (2) and books its internal energy as converted.
    void   erode(unsigned int c);
    /// After a step that converted cells (collective): their records on every rank
    /// (last_converted), the lumped masses without them, the kinetic energy and momentum they
    /// took booked as converted.
    void   hand_over();
    /// The lumped mass of the owned DoFs from the cells that are not converted, summed as
    /// setup() sums it (the same bits where nothing converted); a node without mass stops.
    void   assemble_mass();
    bool   axisymmetric() const
    {
      return parameters.geometry == Geometry::axisymmetric;
    }

    MPI_Comm                                         communicator;
    std::vector<solid::Material>                     materials;
    SolidParameters                                  parameters;
    std::vector<FaceCondition>                       conditions;
    dealii::parallel::distributed::Triangulation<2> triangulation;
    dealii::FESystem<2>                              fe;
    dealii::DoFHandler<2>                            dof_handler;
    std::shared_ptr<const dealii::Utilities::MPI::Partitioner> partitioner;
    unsigned int                                     n_owned = 0, n_local = 0, n_qp = 1, n_bodies = 0;
    std::vector<dealii::Point<2>>                    reference; ///< per local node DoF pair
    std::vector<unsigned int>                        dof_body;  ///< per local DoF
    /// The owned DoFs' places in a state: by vertex index and component (fem/dof_order.h).
    std::vector<unsigned int>                        state_index;
    VectorType                                       position, velocity;
    std::vector<double>                              force;      ///< owned DoFs
    std::vector<double>                              cell_force; ///< 8 a cell, the last loop's
    std::vector<unsigned int>                        gather_start, gather_entry; ///< owned DoF -> cell_force
    unsigned int                                     n_owned_cells = 0; ///< cells[0, n) owned, then ghosts
    std::vector<double>                              mass, inverse_mass; // owned DoFs
    std::vector<unsigned int>                        constrained;
    struct WallDof
    {
      unsigned int local, body;
      int          side;
      double       plane;
    };
    std::vector<WallDof>             wall_dofs;
    std::vector<bool>                in_contact; ///< per wall DoF: stopped by the wall this step
    std::vector<Cell>                cells;
    // Contact and erosion.
    std::vector<int>                         edge_partner; ///< 4 a cell: the local cell across, or -1
    std::vector<char>                        eroded;       ///< per cell: 0 live, 1 eroded, 2 converted
    /// The surface's topology as gather_surface() last found it (this rank's surface and free
    /// nodes as indices into owned_nodes, its owned cells' surface edges as 4 c + k); it changes
    /// only when a cell erodes or converts or the masses are summed again, which clear `valid`.
    struct SurfaceTopology
    {
      bool                      valid = false;
      std::vector<unsigned int> nodes, edges;
    };
    mutable SurfaceTopology surface;
    struct OwnedNode
    {
      unsigned int id, x, y; ///< vertex id, local DoFs
      std::vector<std::pair<unsigned int, unsigned int>> edges; ///< (cell, edge) through it
      std::vector<unsigned int>                          cells; ///< cells with it
    };
    std::vector<OwnedNode>           owned_nodes;
    struct Probe
    {
      dealii::Point<2> reference;
      int              node = -1; ///< owned_nodes index on the owner, -1 elsewhere
    };
    std::vector<Probe>               probes;
    std::vector<double>              contact_force; ///< owned DoFs, the last evaluation's
    std::vector<double>              body_contact;  ///< 2 a body: the last evaluation's total
    std::map<unsigned long, double>  contact_allowance; ///< node id -> allowance (fem/contact.h)
    double                           initial_dt = 0.0, initial_point_dt = 0.0;
    double                           eroded_mass_total = 0.0, worst_penetration = 0.0;
    double                           contact_wall = 0.0;
    unsigned int                     eroded_count = 0, last_contacts = 0;
    double                           local_contact = 0.0, local_eroded = 0.0, local_eroded_mass = 0.0;
    unsigned int                     local_eroded_count = 0;
    // Conversion.
    /// Local cells converted in this step; true: it took part in the step (its internal
    /// energy is in this step's sum), false: it converted when it inverted.
    std::vector<std::pair<unsigned int, bool>> pending;
    std::vector<ConvertedElement>    last_converted;
    double                           converted_mass_total = 0.0;
    unsigned int                     converted_count = 0, step_converted = 0;
    unsigned int                     local_converted_count = 0;
    std::vector<double>              external; ///< owned DoFs (empty: none)
    double                           step_dt = 0.0; ///< between begin_step() and end_step()
    std::vector<double>              step_body_impulse;
    double                           local_external_work = 0.0, step_external_work = 0.0;
    /// What the threaded part of element_loop() found for a cell, for its serial pass.
    struct CellOutcome
    {
      enum Fate : char
      {
        skipped,  ///< eroded or converted before
        inverted, ///< erodes (converts) now, without forces
        erodes,   ///< meets the criterion without conversion: erodes now
        converts, ///< meets it with conversion: keeps its forces for this step
        live
      };
      Fate   fate      = skipped;
      double internal  = 0.0; ///< its points' internal energy
      double hourglass = 0.0; ///< the hourglass work of the step
      double dt        = 0.0; ///< its stable step
    };
    /// Conversion buffer (Erosion::buffer): the live cells of a converting cell's body within
    /// the buffer distance of it convert too (their outcomes set to converts), in cell order.
    void widen_conversion();
    /// The mean of a cell's four node positions (current configuration).
    dealii::Point<2> cell_centre(unsigned int c) const;
    std::vector<CellOutcome>         cell_outcome;       ///< per cell, the last loop's
    std::vector<double>              point_viscous_work; ///< per point, the last loop's
    std::vector<solid::PointState>   points;       ///< n_qp per cell
    std::vector<double>              point_mass;   ///< per point (per radian in r-z)
    std::vector<double>              point_volume; ///< current, per point
    base::TimeStep                   stable;
    SolidEnergy                      energies;
    Momentum                         momenta;
    std::vector<double>              wall_impulse; ///< per body, the last step
    double                           current_time = 0.0, last_dt = 0.0;
    unsigned int                     step_count   = 0;
    // Per-step sums of the element loop (this rank) before the reduction.
    double local_internal = 0.0, local_viscous = 0.0, local_hourglass = 0.0;
    double local_wall_loss = 0.0;
    Vector2 local_impulse;
    // Subcycling (one rank): the present step's fast cells, their nodes, the forces of the
    // fast cells at the fast DoFs, the fast nodes' positions at t_n and mean velocities.
    std::vector<char>         fast_cell, fast_dof, next_fast_cell, substep_inverted, wall_cell;
    std::vector<unsigned int> fast_cells, fast_dofs;
    std::vector<double>       fast_force, step_start, mean_velocity;
    double                    smallest_step = 0.0; ///< the last loop's smallest cell step (CFL included)
    double                    substep_limit = 0.0, next_substep_limit = 0.0, sub_dt = 0.0;
    double                    substep_viscous = 0.0, substep_hourglass = 0.0;
    unsigned long             extra_substeps = 0;
    bool                      in_subcycled_step = false; ///< from subcycle() to the last kick
    /// The velocity of DoF l over the step (the contact's approach and work): v^{n+1/2}, at a
    /// fast node inside a subcycled step the mean (x^{n+1} - x^n) / dt.
    double step_velocity(const unsigned int l) const
    {
      return in_subcycled_step && fast_dof[l] ? mean_velocity[l] : velocity.local_element(l);
    }
    unsigned int              fast_cells_max = 0;
  };
} // namespace sphfem::fem
