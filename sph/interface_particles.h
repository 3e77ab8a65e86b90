#pragma once
/**
 * @file sph/interface_particles.h
 * Particles whose state another solver prescribes (DESIGN.md §7): the interface layer of the
 * hybrid, inside the finite-element region next to the SPH zone. The SPH package treats them
 * like ghosts: they complete the kernel support of the real particles near the zone's edge, the
 * pair forces between a real and an interface particle act on the real one, and the opposite
 * force, with the pair's contact power, is handed back here for the owner of the interface
 * particles (the coupling adapter) to apply. Pairs of two interface particles carry no force:
 * the material between them is the other solver's.
 *
 * The SPH package knows nothing about where the state comes from; `set_interface()` of
 * sph::RiemannHydro takes a pointer to this struct, which the adapter fills before each rate
 * evaluation.
 *
 * With `own_stress` the owner keeps the particles' stress as a state of their own, advanced
 * with the velocity gradient and continuity rate the evaluation returns (as a real particle's
 * stress is): the layer is then an SPH body whose motion the other solver prescribes. The pairs
 * of two interface particles carry force as well, every pair's contact power is taken at v*
 * as between real particles (the owner books the interface particles' share as their internal
 * energy), and their kernel correction of the pair forces is the identity (their support is cut
 * by the layer's edge, not by a free surface: the other solver carries the stress beyond it).
 */
#include <materials/strength.h>
#include <sph/particles.h>

#include <vector>

namespace sphfem::sph
{
  template <int dim>
  struct InterfaceParticles
  {
    // The prescribed state (written by the owner before each evaluation).
    std::vector<Vector<dim>>         position;
    std::vector<Vector<dim>>         velocity;
    std::vector<double>              density;
    std::vector<double>              pressure;
    std::vector<double>              sound_speed; ///< longitudinal c_L for a solid
    std::vector<double>              volume;      ///< as ParticleData::volume
    std::vector<double>              smoothing_length;
    std::vector<materials::Deviator> deviator;
    /// The velocity at which the owner takes the particle's force back (its work): the
    /// contact power of a pair with a real particle is f . work_velocity, so the owner receives
    /// exactly the power the SPH side gives up. Equal to `velocity` unless the force is
    /// returned elsewhere.
    std::vector<Vector<dim>>         work_velocity;
    std::vector<unsigned int>        material; ///< the SPH package's material index
    std::vector<unsigned int>        body;

    // What the evaluation returns.
    std::vector<Vector<dim>> force; ///< sum over its pairs of the force on it (N, or N/rad in r-z)
    std::vector<double>      work;  ///< sum over its pairs of (force on it) . v* (the contact power)
    std::size_t              n_pairs = 0; ///< real-interface pairs of the last evaluation

    /// The owner keeps the stress (see above); then the evaluation also returns:
    bool                     own_stress = false;
    std::vector<Matrix<dim>> velocity_gradient; ///< L = grad v (kernel-corrected), if any strength
    std::vector<double>      density_rate;      ///< d rho / dt of the pairs (continuity)

    unsigned int size() const
    {
      return static_cast<unsigned int>(position.size());
    }
    void resize(const unsigned int n)
    {
      position.resize(n);
      velocity.resize(n);
      work_velocity.resize(n);
      density.resize(n);
      pressure.resize(n);
      sound_speed.resize(n);
      volume.resize(n);
      smoothing_length.resize(n);
      deviator.resize(n);
      material.resize(n);
      body.resize(n);
      force.assign(n, Vector<dim>());
      work.assign(n, 0.0);
    }
  };
} // namespace sphfem::sph
