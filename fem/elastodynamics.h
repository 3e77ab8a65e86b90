#pragma once
/**
 * @file fem/elastodynamics.h
 * Explicit linear elastodynamics on deal.II (DESIGN.md §6): vector Q1 (or Q2) elements on a
 * parallel::distributed::Triangulation, a lumped (diagonal) mass and the central-difference
 * (leapfrog) scheme
 *
 *   v^{n+1/2} = v^{n-1/2} + dt M^{-1} (f_ext(t_n) - K u^n),    u^{n+1} = u^n + dt v^{n+1/2},
 *
 * in plane strain or axisymmetric (x = r, y = z) geometry.
 *
 * - Mass: the row sum of the consistent mass integrated with Gauss quadrature (r-weighted in r-z,
 *   so axis nodes keep a positive mass; Gauss-Lobatto lumping would give them none).
 * - Stiffness: assembled once (the material is linear and the mesh fixed) into a compressed-row
 *   matrix whose rows are this rank's DoFs and whose columns index the ghosted displacement
 *   vector; every rank assembles its rows from its own and its ghost cells, so applying K needs
 *   one ghost exchange of u and no other communication, and the step loop allocates nothing.
 * - Axisymmetric integrals carry the weight r (quantities are per radian: a force is 1/(2 pi) of
 *   the total on the ring); the hoop strain is u_r / r at Gauss points (r > 0), and u_r = 0 is
 *   imposed on axis nodes.
 * - Boundary conditions per boundary id (fem/mesh.h): fixed / roller / single-component
 *   constraints set the constrained velocities to zero; a rigid wall stops nodes that would cross
 *   it (unilateral, frictionless) and records its reaction; a traction function f(x, y, t) is
 *   integrated on its faces every step.
 * - Optional mass-proportional damping alpha (dynamic relaxation to a static state).
 */
#include <base/folded_sum.h>
#include <base/sum_reduction.h>
#include <base/time_step.h>
#include <fem/cell_picture.h>
#include <fem/mesh.h>
#include <fem/point_coupling.h>
#include <materials/elastic.h>

#include <deal.II/base/function.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <functional>
#include <memory>
#include <map>
#include <string>
#include <vector>

namespace sphfem::fem
{
  enum class Geometry
  {
    plane_strain,
    axisymmetric
  };

  struct SolverParameters
  {
    Geometry     geometry     = Geometry::plane_strain;
    unsigned int degree       = 1;   ///< 1 (Q1) or 2 (Q2)
    double       cfl          = 0.8; ///< C in dt = C h_min / c_L
    double       mass_damping = 0.0; ///< alpha (1/s) of the damping force -alpha m v
    /// A factor w(x, body) in [0, 1] on the stiffness integrand (empty: 1). The hybrid uses it
    /// in the interface layer, where the SPH pairs carry part of the stress (coupling/).
    std::function<double(const dealii::Point<2> &, unsigned int)> stiffness_weight;
  };

  using TimeStep = base::TimeStep;

  /// Running energy account (J, or J per radian in r-z), summed over all ranks.
  struct EnergyAccount
  {
    double kinetic        = 0.0; ///< at the last completed step's time t_n
    double strain         = 0.0;
    double external_work  = 0.0; ///< work of the tractions since t = 0
    double coupling_work  = 0.0; ///< work of the point (coupling) forces since t = 0
    double damping_loss   = 0.0; ///< energy taken by the mass damping
    double contact_loss   = 0.0; ///< minus the work of the rigid walls' reactions
    double initial_total  = 0.0;
    /// (kinetic + strain + losses - work) - initial: zero for an exact integrator.
    double balance() const
    {
      return kinetic + strain + damping_loss + contact_loss - external_work - coupling_work -
             initial_total;
    }
  };

  class ExplicitElastodynamics : public PointCoupling
  {
  public:
    using VectorType = dealii::LinearAlgebra::distributed::Vector<double>;
    using Vector2    = dealii::Tensor<1, 2>;

    /// Meshes the bodies and sets up DoFs, mass, stiffness and boundary data. `materials[b]` is
    /// body b's material. Throws std::runtime_error for a mesh or condition that cannot be used.
    ExplicitElastodynamics(MPI_Comm                     communicator,
                           const std::vector<BodyMesh> &bodies,
                           const std::vector<Material> &materials,
                           const SolverParameters &     parameters);
    ~ExplicitElastodynamics() override;

    /// The traction (a 2-component function of x, y and time t, in Pa) on body b's faces of
    /// type traction.
    void set_traction(unsigned int body, std::shared_ptr<dealii::Function<2>> traction);
    /// Initial velocity at every node (constrained components are set to zero).
    void set_initial_velocity(const std::function<Vector2(const dealii::Point<2> &, unsigned int)> &v);
    /// Initial displacement at every node (constrained components are kept as given).
    void set_displacement(const std::function<Vector2(const dealii::Point<2> &)> &u);

    /// dt = C min_cells (h_cell / degree) / c_L, and the cell that sets it.
    TimeStep stable_time_step() const;

    /// Advances one central-difference step from t_n to t_n + dt. Collective.
    void step(double dt);

    /// A node whose displacement and velocity are recorded at every step: the support point
    /// nearest to x (over all ranks). Returns its index. Call before the first step.
    unsigned int add_probe(const dealii::Point<2> &x);
    /// Displacement and velocity of probe k at the last completed step's time (all ranks).
    Vector2          probe_displacement(unsigned int k) const;
    Vector2          probe_velocity(unsigned int k) const;
    dealii::Point<2> probe_position(unsigned int k) const;

    /// Normal reaction force of body b's rigid walls at the last step (N, or N per radian in
    /// r-z; per metre of thickness in plane strain), positive when the wall pushes.
    double wall_force(unsigned int body) const;

    /// The coupling's view of the solution (fem/point_coupling.h). On MPI the rank that owns
    /// the cell around X computes the interpolation and sends it to all; the coupled DoFs'
    /// displacement and predicted velocity are then gathered on every rank after every step
    /// (one MPI_Allreduce of 2 numbers a DoF, each from its owner alone: exact), and a point
    /// force is added by the owners of its DoFs.
    using PointInterpolation = fem::PointInterpolation;
    PointInterpolation interpolation_at(const dealii::Point<2> &x) override;
    Vector2            displacement_at(const PointInterpolation &point) const override;
    Vector2            predicted_velocity_at(const PointInterpolation &point) const override;
    materials::PlaneComponents strain_at(const PointInterpolation &point) const override;
    const Material &           material_of(const PointInterpolation &point) const override
    {
      return materials[point.body];
    }
    void add_point_force(const PointInterpolation &point, const Vector2 &f) override;
    void clear_point_forces() override;
    /// The coupling force at this rank's DoFs (the order of internal_force()).
    const std::vector<double> &point_forces() const
    {
      return point_force;
    }

    /// Total momentum at t_n (the time before the last step; KDK-consistent nodal velocity
    /// v^n = v^{n-1/2} + dt_{n-1}/2 a^n), and the impulses the tractions
    /// (`external`), the constraints and rigid walls (`reactions`) and the point forces
    /// (`coupling`) gave up to t_n.
    struct MomentumAccount
    {
      Vector2 momentum, external, reactions, coupling, initial;
      double  scale = 0.0; ///< sum of m |v| at t_n
    };
    const MomentumAccount &momentum() const
    {
      return momenta;
    }

    const EnergyAccount &energy() const
    {
      return energies;
    }
    double time() const
    {
      return current_time;
    }
    unsigned int n_steps() const
    {
      return step_count;
    }
    dealii::types::global_dof_index n_dofs() const;
    unsigned int                    n_cells() const;
    unsigned int                    n_ranks() const;

    /// The internal force K u at this rank's DoFs, with their support points and components
    /// (tests: patch tests).
    struct NodalValue
    {
      dealii::Point<2> x;
      unsigned int     component;
      double           value;
    };
    std::vector<NodalValue> internal_force();
    /// The stress (xx, yy, xy, zz) at every Gauss point of this rank's cells.
    std::vector<std::pair<dealii::Point<2>, materials::PlaneComponents>> quadrature_stresses();
    using CellPicture = fem::CellPicture;
    /// Every locally owned cell, at the present time.
    std::vector<CellPicture> cell_pictures() const;
    /// Total (r-weighted in r-z) lumped mass, all ranks.
    double total_mass() const;
    /// Largest omega^2 = u.Ku / u.Mu by power iteration on M^{-1} K (tests: stability bound).
    double max_eigenvalue(unsigned int n_iterations) const;

    /**
     * Everything one step carries to the next, for checkpoints: u^{n+1}, v^{n+1/2}, v^{n-1/2}
     * and the coupling force, the energy and momentum accounts with the rates of the last
     * step, the clock and the snapshot index. The DoFs are in a canonical order, by support
     * point (x, then y), component and body, which does not depend on the partition: a solver
     * built from the same scene continues from it on any number of ranks (bit for bit on the
     * same number, as the uninterrupted run would). Where two DoFs of one body and component
     * share a support point there is no such order: the DoFs are then in the global order
     * (every rank's owned entries in rank order) and the state fits the same rank count only.
     */
    struct State
    {
      unsigned int             n_ranks = 1, n_steps = 0;
      unsigned int             canonical = 1; ///< DoFs by position (else in the global order)
      std::vector<double>      displacement, velocity, previous_velocity, point_force;
      std::vector<double>      accounts; ///< the scalars (clock, accounts, last rates)
      std::vector<double>      snapshot_times;
      std::vector<std::string> snapshot_files;
    };
    /// Collective: rank 0 gets the whole state, the other ranks the scalars only.
    State state() const;
    /// Collective: every rank passes the whole state and takes its own DoFs from it. Throws
    /// std::runtime_error if the state was written for another number of DoFs, or (not in the
    /// canonical order) of ranks.
    void restore(const State &state);

    /// What the instability guard found wrong with the present state (empty `quantity`: none).
    struct StateProblem
    {
      std::string      quantity; ///< what is wrong, as a phrase ("is inverted ...")
      std::string      what;     ///< "node" or "cell N"
      dealii::Point<2> x;        ///< where (the node, or the cell's deformed centre)
      unsigned int     body = 0;
    };
    /**
     * The instability guard (collective, cheap: one pass over the owned DoFs and cells): the
     * first non-finite displacement or velocity, else the first inverted cell, i.e. one whose
     * deformed signed area at a corner (the Jacobian of a bilinear map there) has lost the
     * sign of the undeformed cell's; positive corner Jacobians make a Q1 map invertible.
     */
    StateProblem check_state() const;

    /// Writes `directory/base_name_NNNNN.vtu` (+ .pvtu) of displacement, velocity and stress
    /// and rewrites `base_name.pvd`. Collective. Returns the record's file name (.pvtu).
    std::string write_snapshot(const std::string &directory, const std::string &base_name);

  private:
    void setup_dofs();
    void assemble();
    void setup_boundaries();
    void apply_stiffness(const double *u_local, double *result) const;
    /// The slots of the per-step sums (again when a probe is added).
    void layout_sums();
    // The parts of step(): K u^n and f_ext(t_n); the kick to v^{n+1/2} (h the kick's length);
    // the constraints' and rigid walls' impulses; the sums at t_n with the drift to u^{n+1};
    // the energy and momentum accounts from the summed values.
    void compute_forces(double t);
    void kick(double h);
    void enforce_constraints(double dt, double h, bool first);
    void drift_and_sum(double dt, double h);
    void update_accounts(bool first);

    MPI_Comm                                  communicator;
    SolverParameters                          parameters;
    std::vector<Material>                     materials;
    std::vector<FaceCondition>                conditions;
    dealii::parallel::distributed::Triangulation<2> triangulation;
    dealii::FESystem<2>                       fe;
    dealii::MappingQ<2>                       mapping;
    dealii::DoFHandler<2>                     dof_handler;
    std::shared_ptr<const dealii::Utilities::MPI::Partitioner> partitioner;
    unsigned int                              n_owned = 0, n_local = 0;

    // Per local DoF (owned, then ghosts): support point and component.
    std::vector<dealii::Point<2>> support_point;
    std::vector<unsigned char>    component;

    // Stiffness rows of the owned DoFs, columns in local (ghosted) numbering.
    std::vector<unsigned int> row_start, column;
    std::vector<double>       value;

    std::vector<double>       mass, inverse_mass; // owned
    std::vector<unsigned int> constrained;        // owned local indices with v = 0

    struct WallDof
    {
      unsigned int local, body;
      int          side;
      double       plane;
    };
    std::vector<WallDof> wall_dofs;

    struct TractionPoint
    {
      dealii::Point<2> x;
      double           weight;
      unsigned int     body;
      unsigned int     first, last; // range in traction_rows / traction_shape
    };
    std::vector<TractionPoint>                        traction_points;
    std::vector<unsigned int>                         traction_rows;
    std::vector<unsigned char>                        traction_component;
    std::vector<double>                               traction_shape;
    std::vector<std::shared_ptr<dealii::Function<2>>> tractions; // per body
    dealii::Vector<double>                            traction_buffer{2};

    struct Probe
    {
      dealii::Point<2> x;
      bool             owned = false;
      unsigned int     local[2];
    };
    std::vector<Probe> probes;

    VectorType          displacement; // ghosted
    VectorType          velocity;     // v^{n+1/2}, owned entries used
    std::vector<double> previous_velocity, stiffness_times_u, external_force, point_force;
    /// The owned DoFs' places in a state (see State), and whether that order is canonical.
    void                      setup_state_order();
    /// Every local DoF's body (the material id of a cell holding it).
    std::vector<unsigned int> dof_bodies() const;
    std::vector<unsigned int> state_index;
    bool                      canonical_order = false;
    // The coupled DoFs (point interpolations): global index, local index of an owned one (else
    // -1), and their displacement and predicted velocity on every rank.
    void                                  refresh_coupled_values();
    std::vector<dealii::types::global_dof_index> coupled_dofs;
    std::map<dealii::types::global_dof_index, unsigned int> coupled_slot;
    std::vector<int>                      coupled_local;
    std::vector<double>                   coupled_u, coupled_v;
    double              last_kick = 0.0; ///< the last velocity update's time (dt_{n-1} + dt_n) / 2
    MomentumAccount     momenta;
    Vector2             previous_external_force, previous_reaction, previous_coupling_force;

    // Per-step diagnostics, summed over the ranks in one MPI call (layout_sums()); the sums of
    // many terms as folds (base/folded_sum.h), so that they are the same bits on any partition.
    base::SumReduction sums;
    struct Slots
    {
      base::SumReduction::Slot kinetic, strain, external_power, contact_loss, wall_force, probes,
        momentum, momentum_scale, external_force, reaction, coupling_power, coupling_force;
    } slots;
    /// Component k of a folded slot: this rank's folds, and the sum over the ranks.
    void   put(const base::SumReduction::Slot &slot, unsigned int k, const base::FoldedSum<> &sum);
    double summed(const base::SumReduction::Slot &slot, unsigned int k = 0) const;
    /// The kinds of terms of the folded sums, each with its own bound (fold grid).
    enum Term : unsigned int
    {
      kinetic_term,        ///< m v^2
      strain_term,         ///< u (K u)
      momentum_term,       ///< m v (momentum and its scale)
      power_term,          ///< traction force times v
      coupling_power_term, ///< point force times v
      force_term,          ///< traction force
      coupling_force_term, ///< point force
      reaction_term,       ///< a constraint's or wall's force
      contact_term,        ///< a wall's work
      wall_term,           ///< a wall's force on a body
      n_terms
    };
    /// A DoF's terms of the sums at t_n (v^n = vn), by Term (the last three 0).
    struct DofTerms
    {
      std::array<double, n_terms> value;
    };
    DofTerms dof_terms(unsigned int r, double vn) const;
    /// This rank's largest |term| of each kind in this step (then the largest of all ranks).
    struct TermBounds
    {
      std::array<double, n_terms> bound{};
      void                        include(const DofTerms &t);
    } bounds;
    /// The constraints' and walls' terms of this step (enforce_constraints()), added once the
    /// grids are known: the Term, the component (reaction) or body (wall), the value.
    struct ConstraintTerm
    {
      Term         term;
      unsigned int index;
      double       value;
    };
    std::vector<ConstraintTerm> constraint_terms;
    EnergyAccount       energies;
    double              previous_external_power = 0.0, previous_damping_power = 0.0;
    double              previous_coupling_power = 0.0;
    double              current_time = 0.0, last_dt = 0.0;
    unsigned int        step_count   = 0;
    unsigned int        n_bodies     = 0;

    std::vector<std::pair<double, std::string>> snapshot_records;

    /// The scalars of State::accounts, in their order.
    std::vector<double *> account_entries();
    /// Per owned cell, for the guard: the local indices of its four corners' (x, y) DoFs in
    /// counter-clockwise order, the undeformed cell's largest corner Jacobian (its sign gives
    /// the orientation) and its body.
    struct GuardCell
    {
      std::array<unsigned int, 8> dofs;
      std::array<double, 8>       corners; ///< the undeformed corners' x, y
      double                      orientation;
      unsigned int                body, index;
    };
    std::vector<GuardCell> guard_cells;
  };
} // namespace sphfem::fem
