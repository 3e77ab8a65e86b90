#pragma once
/**
 * @file sph/particle_system.h
 * The particles of a scene with their physics and integrator: the Riemann-SPH package
 * (sph/riemann_hydro.h) with the scene's equations of state, strength models, domain and
 * welds, and the kick-drift-kick integrator (sph/time_integrator.h). What every particle
 * solver needs besides the run's records: the pure-SPH solver (sph/solver.h) and the hybrid's
 * SPH zone (coupling/hybrid_solver.h) are built on it.
 *
 * The particles are the bodies' lattice points (scene::fill_body), optionally moved by the
 * body's 'Position noise' (a fixed seed per body), with the body's density, pressure (the
 * internal energy from the EOS) and velocity (or 'Velocity function' in 2D); masses are per
 * unit length / area (plane) or per radian (r-z: rho r spacing^2).
 *
 * On MPI (more than one rank; pure SPH and the hybrid's SPH zone) every rank makes the
 * scene's particles and keeps its share (sph/distribution.h); the records' figures are then
 * global (sums, extrema, the gathered particles in id order).
 */
#include <analysis/record.h>
#include <base/checksum.h>
#include <base/output.h>
#include <base/state_registry.h>
#include <scene/scene.h>
#include <sph/distribution.h>
#include <sph/parameters.h>
#include <sph/riemann_hydro.h>
#include <sph/time_integrator.h>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace sphfem::sph
{
  /// Totals whose conservation the summary reports.
  template <int dim>
  struct Totals
  {
    double      mass = 0, energy = 0, momentum_scale = 0;
    Vector<dim> momentum;
  };

  template <int dim>
  class ParticleSystem
  {
  public:
    /// The particles of the lattice points x for which `keep(x)` holds (empty: all).
    ParticleSystem(const scene::Scene &scene, const Parameters &parameters,
                   const std::function<bool(const scene::Point3 &)> &keep = {});

    /// Particles prescribed by another solver (the hybrid's interface layer); before start().
    void set_interface(InterfaceParticles<dim> *layer)
    {
      hydro.set_interface(layer);
    }

    /// The rates of the initial state (a new run; a restart reads them from the checkpoint).
    void start()
    {
      integrator.initialize(particles);
    }
    TimeStep stable_time_step() const
    {
      return integrator.stable_time_step(particles);
    }
    void step(const double dt)
    {
      integrator.step(particles, dt);
    }
    /// The step in two halves (sph/time_integrator.h): kick and drift, then evaluation and kick.
    void begin_step(const double dt)
    {
      integrator.begin(particles, dt);
    }
    void end_step()
    {
      integrator.finish(particles);
    }

    /**
     * Particles made during the run (the adaptive hybrid's converted elements: real particles
     * with their whole state and unique ids, coupling/conversion.h), appended between steps;
     * then the rates of all particles are evaluated again at the present state, the new
     * particles' and their neighbours' (the next half kick uses them; a checkpoint holds them,
     * so a restart continues bit for bit). One rank only (std::runtime_error on MPI).
     */
    void add_particles(const ParticleData<dim> &fresh);
    /// A run that adds particles: a checkpoint may hold more than the scene makes.
    void allow_added_particles()
    {
      growing = true;
    }
    /// An external force on each real particle (N, or N/rad in r-z; empty: none), in this
    /// order of the particles, until set again: it acts in the half kicks that follow
    /// (sph/time_integrator.h); particles added later get none.
    void set_external_forces(std::vector<Vector<dim>> forces)
    {
      integrator.set_external_forces(std::move(forces));
    }

    /// The guard: "" if every particle is physical, else the first bad one, where it is and
    /// what is wrong (a non-finite value, density <= 0, negative gas energy, far outside).
    std::string check_state() const;
    /// The guard's test: a NaN density in the middle particle.
    void inject_nan();

    Totals<dim> totals() const;
    /// The particles as a VTU snapshot (density, pressure, velocity, deviator, ...): on MPI
    /// all of them (collective).
    std::string snapshot_text() const;
    /// The same with one more point field, `value(id)` for each particle.
    std::string snapshot_text(const std::string &field, const std::function<double(unsigned int)> &value) const;
    /// All real particles: this rank's, or on MPI every rank's in id order (collective).
    const ParticleData<dim> &all_particles() const;
    /// The Shepard average around x over all ranks (2D; see shepard_sample()).
    std::array<double, 5> shepard(const Vector<dim> &x) const;
    /// The particle distribution on MPI, or nullptr.
    const ParticleDistribution<dim> *distribution() const
    {
      return mpi.get();
    }
    /// The number of MPI ranks the particles are distributed over (1 without).
    unsigned int n_ranks() const
    {
      return mpi ? mpi->n_ranks() : 1;
    }
    /// The sum of x over the ranks.
    double global_sum(double x) const
    {
      return mpi ? mpi->sum(x) : x;
    }
    void global_sum(std::vector<double> &x) const
    {
      if (mpi)
        mpi->sum(x);
    }
    double global_max(double x) const
    {
      return mpi ? mpi->max(x) : x;
    }
    double global_min(double x) const
    {
      return mpi ? mpi->min(x) : x;
    }
    /// On MPI, what the distribution costs: the halo (the last evaluation's; all ranks and the
    /// largest rank), its bytes per evaluation, the particles per rank, the migrations and new
    /// partitions (collective; nothing on one rank).
    void add_distribution_figures(base::Summary &summary) const;
    /// The x profile the case analyses read.
    analysis::Profile profile() const;

    /// The particles and the integrator's state into a checkpoint (groups particles/ and
    /// rates/), in id order: a run continues on any number of ranks; a checkpoint with another
    /// number of particles is refused.
    void register_state(base::StateRegistry &registry);
    /// The particle state in id order (positions, velocities, density, energy, stress and
    /// history variables): equal states, equal checksums, on any number of ranks.
    void add_to_checksum(base::Checksum &hash) const;

    const ParticleData<dim> &data() const
    {
      return particles;
    }
    const KickDriftKick<dim> &time_integrator() const
    {
      return integrator;
    }
    const RiemannHydro<dim> &physics() const
    {
      return hydro;
    }

  private:
    /// The checkpoint's copy (stored) of all particles in id order with the integrator's
    /// state and the neighbour list's search positions (collective).
    void gather_for_checkpoint();
    /// This rank's share of the copy read from a checkpoint.
    void scatter_from_checkpoint();

    const scene::Scene &                    scene;
    std::vector<materials::EquationOfState> equations_of_state;
    std::vector<materials::StrengthModel>   strength;
    Domain<dim>                             domain;
    RiemannHydro<dim>                       hydro;
    KickDriftKick<dim>                      integrator;
    ParticleData<dim>                       particles;
    unsigned int                            n_of_scene; ///< the particles the scene makes
    bool                                    growing = false; ///< allow_added_particles()
    typename KickDriftKick<dim>::State      saved;      ///< the integrator's, for checkpoints
    std::unique_ptr<ParticleDistribution<dim>> mpi;     ///< on more than one rank
    /// The checkpoint's particles (id order) and neighbour-list search positions and
    /// smoothing lengths (real particles, in id order, then interface particles).
    ParticleData<dim>        stored;
    std::vector<Vector<dim>> stored_reference_position;
    std::vector<double>      stored_reference_h;
    mutable ParticleData<dim> gathered; ///< all_particles() on MPI
  };

  /// The real particles as the penetration analysis reads them (2D r-z).
  analysis::ParticleSample penetration_sample(const ParticleData<2> &particles);
  /// The 3D sample: r = sqrt(x^2 + y^2), z, and every position.
  analysis::ParticleSample penetration_sample(const ParticleData<3> &particles);

  /**
   * The Shepard (kernel-weighted) average of the particles around x: velocity and the stress
   * components (xx, yy, xy) = -p + S. Zero where no particle is within reach.
   */
  std::array<double, 5> shepard_sample(const ParticleData<2> &particles, const Vector<2> &x);
  /// The sums of that average: the weighted velocity and stress components, then the weights.
  std::vector<base::ExactSum> shepard_sums(const ParticleData<2> &particles, const Vector<2> &x);
} // namespace sphfem::sph
