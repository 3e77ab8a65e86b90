#pragma once
/**
 * @file coupling/adaptive_solver.h
 * The adaptive hybrid (Mode = adaptive, issue 20) in the run loop (run/solver.h): the bodies
 * start as elements of the large-deformation solid (fem/solid.h: plasticity, damage, its own
 * contact) outside an optional fixed SPH zone ('Hybrid/SPH zone'; empty: all-FE, and then the
 * bodies are meshed as in Mode = fem, graded boxes too; with a zone, uniform at the spacing), and an
 * element that meets the FE's erosion criteria (FEM/Erosion ...: plastic strain, damage,
 * pressure, time-step shrinkage, inversion) is converted instead of eroded: it becomes
 * n x n particles ('Hybrid/Particles per element edge') that carry its mass, momentum,
 * internal energy, stress, plastic strain, damage and temperature (coupling/conversion.h) and
 * join the Riemann-SPH particles (sph/particle_system.h).
 *
 * Particles and elements meet through penalty contact (coupling/particle_contact.h): each
 * particle a slave of the solid's live surface, whatever body it came from; a particle made
 * next to elements that remain is tied to the face it was cut from ('Hybrid/Tie converted
 * particles'), so that the face carries tension and shear until the particle fails or
 * moves a radius away; with ties, so are the fixed zone's particles next to the elements at
 * the start (untied, the zone comes apart from the elements at its edge: on the wide plate
 * with r < 0.3 mm the hole was the zone, 0.305 mm, against pure SPH's 0.252 mm). An element
 * that converts may take its live neighbours within 'Hybrid/Conversion buffer' with it
 * (fem::SolidParameters::Erosion::buffer), so that the particles meet the elements a margin
 * away from the failing material. The forces of the
 * configuration at t_{n+1} join the forces of both solvers' velocity Verlet (the second half
 * kick of the step and the first of the next; momentum exact); the two integrators return
 * their work exactly, booked as the contact's work. One global step, the smaller of the two
 * solvers' stable steps; each step: both first half kicks and drifts, the contact at the new
 * positions, both evaluations and second half kicks, then the conversions of the FE step (the
 * new particles, and all particles' rates evaluated again).
 *
 * The energy account: FE (kinetic + internal + hourglass + wall loss + its own contact +
 * erosion) + particles (kinetic + internal) + the conversions' kinetic cost (the change of
 * discretisation, coupling/conversion.h) - the particle contact's work = the initial total;
 * momentum: FE + particles = initial + the walls' and constraints' impulses (axial in r-z).
 * One rank (the particles that conversion makes are not distributed on MPI yet).
 */
#include <coupling/conversion.h>
#include <coupling/parameters.h>
#include <coupling/particle_contact.h>
#include <fem/parameters.h>
#include <fem/scene_engine.h>
#include <fem/solid.h>
#include <run/solver.h>
#include <sph/particle_system.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace sphfem::coupling
{
  class AdaptiveSolver : public run::Solver
  {
  public:
    AdaptiveSolver(const scene::Scene &scene, const sph::Parameters &sph_parameters,
                   const fem::Parameters &fem_parameters, const HybridParameters &parameters,
                   const run::RecordSettings &records);

    /// The SPH scheme + the FE solid's + "/conversion/particle-contact".
    std::string scheme() const override;
    std::string describe() const override;
    /// The particles' initial rates and the accounts' initial totals.
    void start() override;
    /// The smaller of the solid's and the particles' stable steps.
    base::TimeStep stable_time_step() override;
    /// Contact, FE step, SPH step, conversions; the accounts.
    void advance(const run::Step &step) override;
    std::string check_state() const override;
    void        inject_nan() override;
    /// |E - E_0| (the account above) relative to the initial total, the largest so far.
    double energy_error() const override;
    /// particles.pvd (with 'converted_at': the time a particle's element converted, -1 for
    /// the scene's particles) and mesh.pvd (the live elements).
    void write_snapshot(double t, bool for_picture) override;
    /// history.csv: time, FE and particle energies, contact work, conversion cost, the number
    /// of converted elements and the energy error.
    void write_records() const override;
    std::vector<std::string> write_failed_state() const override;
    /// "sphfem adaptive checkpoint 1".
    std::string checkpoint_format() const override;
    void        register_state(base::StateRegistry &registry) override;
    void        add_to_checksum(base::Checksum &hash) const override;
    /// Sizes, rates, n_converted_elements, the converted mass and particles, the energies and
    /// their errors, the contact's figures.
    void add_figures(base::Summary &summary, const run::Timings &timings) const override;
    /// The live cells and the particles as one sample (the penetration analysis).
    analysis::Record record() const override;

  private:
    /// FE (less what it handed over) + particles + conversion cost - contact work.
    double account_energy() const;
    double energy_error_now() const;
    void   account();
    void   add_history_row(double t);
    /// The particle contact at the present positions (mid-step: the drifted ones, velocities
    /// of the half step; dt the step), set on both sides for the half kicks that follow.
    void   update_contact(double dt);
    /// After a restart: the last evaluation's forces set again.
    void   restore_contact_forces();

    const scene::Scene &                scene;
    const fem::Parameters &             fem_parameters;
    const HybridParameters &            parameters;
    const run::RecordSettings           records;
    const std::string                   sph_scheme;
    const std::vector<fem::Block>       blocks;
    std::unique_ptr<fem::ExplicitSolid> solid;
    sph::ParticleSystem<2>              particles;
    const unsigned int                  n_scene_particles;
    const bool                          axisymmetric;
    base::SnapshotSeries                particle_series, mesh_series;

    // The accounts (a checkpoint holds them).
    double              initial_energy = 0.0, initial_momentum[2] = {0.0, 0.0}, momentum_scale = 0.0;
    double              contact_work = 0.0, conversion_cost = 0.0;
    double              worst_energy = 0.0, worst_momentum = 0.0;
    unsigned int        next_id = 0, max_contacts = 0;
    double              max_contact_penetration = 0.0;
    std::map<unsigned int, double> allowance; ///< particle id -> contact allowance
    std::map<unsigned int, Tie>    ties;      ///< particle id -> its tie to the solid
    std::vector<unsigned int>      untied;    ///< ids made in the last step, to be tied
    unsigned int                   n_ties_made = 0, n_ties_broken = 0;
    /// The last contact evaluation's forces: (vertex id, force) and (particle id, fx, fy) rows.
    std::vector<std::pair<unsigned long, dealii::Tensor<1, 2>>> node_force;
    std::vector<double>                                         particle_force;
    std::vector<double> converted_at;         ///< by particle id - n_scene_particles
    std::vector<double> history;              ///< rows of 8
    fem::ExplicitSolid::State solid_state;
  };
} // namespace sphfem::coupling
