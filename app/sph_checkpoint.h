#pragma once
/**
 * @file app/sph_checkpoint.h
 * Checkpoints of an SPH run in HDF5 (deal.II's HDF5 wrapper): every particle array, the
 * integrator's rates, impulses and step count, the run loop's clock and counters, the totals of
 * the initial state and the scene as used, so that `sphfem SCENE --restart FILE` continues bit
 * for bit as the uninterrupted run would. A checkpoint is written to `FILE.tmp` and renamed:
 * a writer killed half-way never leaves a half-written file under a real name.
 *
 * Layout: attributes on the root (time, n_steps, next_snapshot, n_pictures_done, dimension,
 * integrator_steps, the initial totals, used_parameters, ...); datasets particles/NAME and
 * rates/NAME (flattened row-major: n x dim for vectors, n x 4 for the deviator xx, yy, zz, xy);
 * snapshot_times (the VTU series so far, to continue particles.pvd).
 */
#include <sph/time_integrator.h>

#include <string>
#include <vector>

namespace sphfem::app
{
  /// The run loop's own state.
  template <int dim>
  struct RunState
  {
    double       time          = 0.0;
    unsigned int n_steps       = 0;
    double       next_snapshot = 0.0;
    unsigned int n_pictures_done = 0;
    unsigned int n_checkpoints   = 0;
    double       next_checkpoint = 0.0;
    /// Totals of the initial state (for the conservation errors of the summary).
    double           initial_mass = 0, initial_energy = 0, initial_momentum_scale = 0;
    sph::Vector<dim> initial_momentum;
    std::vector<double> snapshot_times;
  };

  template <int dim>
  struct Checkpoint
  {
    RunState<dim>                                 run;
    sph::ParticleData<dim>                        particles;
    typename sph::KickDriftKick<dim>::State       integrator;
    std::string                                   used_parameters;
  };

  /// Writes `file` atomically (through `file.tmp`).
  template <int dim>
  void write_checkpoint(const std::string &file, const Checkpoint<dim> &checkpoint);

  /// Reads a checkpoint; throws std::runtime_error naming the file and what is wrong.
  template <int dim>
  Checkpoint<dim> read_checkpoint(const std::string &file);

  /// The dimension a checkpoint was written for (0 if it is not a checkpoint).
  unsigned int checkpoint_dimension(const std::string &file);

  /// FNV-1a 64-bit hash of the particle state (positions, velocities, density, energy, stress
  /// and history variables), in id order, as 16 hex digits: equal states, equal checksums.
  template <int dim>
  std::string state_checksum(const sph::ParticleData<dim> &particles);

  /// Whether two scenes (used_parameters texts) agree on everything but the run's length and
  /// its output: 'End time', 'Max steps' and the Output subsection. Returns the first differing
  /// line of `b`, or "" if they agree.
  std::string scene_difference(const std::string &a, const std::string &b);
} // namespace sphfem::app
