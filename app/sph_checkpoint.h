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
#include <base/checksum.h>
#include <sph/time_integrator.h>

#include <deal.II/base/hdf5.h>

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
    unsigned int n_checkpoints   = 0; ///< written so far, this one included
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

  /// A dataset that may be empty: its size goes in the attribute NAME_size, the dataset only if
  /// it is not empty (HDF5 has no empty arrays).
  template <typename T>
  void put(dealii::HDF5::Group &group, const std::string &name, const std::vector<T> &data)
  {
    group.set_attribute(name + "_size", static_cast<unsigned int>(data.size()));
    if (!data.empty())
      group.write_dataset(name, data);
  }
  template <typename T>
  std::vector<T> get(dealii::HDF5::Group &group, const std::string &name)
  {
    if (group.get_attribute<unsigned int>(name + "_size") == 0)
      return {};
    return group.open_dataset(name).template read<std::vector<T>>();
  }

  /// The particles and the integrator's state into a group (groups particles/ and rates/, and
  /// attributes on `group`); shared by the SPH and the hybrid checkpoints.
  template <int dim>
  void write_particle_state(dealii::HDF5::Group &                          group,
                            const sph::ParticleData<dim> &                 particles,
                            const typename sph::KickDriftKick<dim>::State &integrator,
                            unsigned int                                   checkpoint_number);
  template <int dim>
  void read_particle_state(dealii::HDF5::Group &                    group,
                           const std::string &                      file,
                           sph::ParticleData<dim> &                 particles,
                           typename sph::KickDriftKick<dim>::State &integrator);

  /// The test suite's way of killing a writer half-way through checkpoint number N (the
  /// environment variable SPHFEM_TEST_ABORT_IN_CHECKPOINT=N; tests/app/restart_test.cc).
  bool checkpoint_abort_requested(unsigned int checkpoint_number);

  /// The `format` attribute of a checkpoint ("sphfem SPH checkpoint 1", "sphfem FEM
  /// checkpoint 1", "sphfem hybrid checkpoint 1"), "" if the file is none.
  std::string checkpoint_format(const std::string &file);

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
  /// The same hash continued (the hybrid adds the FE state after the particles).
  template <int dim>
  void add_to_checksum(base::Checksum &hash, const sph::ParticleData<dim> &particles);

  /// Whether two scenes (used_parameters texts) agree on everything but the run's length and
  /// its output: 'End time', 'Max steps' and the Output subsection. Returns the first differing
  /// line of `b`, or "" if they agree.
  std::string scene_difference(const std::string &a, const std::string &b);
} // namespace sphfem::app
