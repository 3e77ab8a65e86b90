#pragma once
/**
 * @file app/fem_checkpoint.h
 * Checkpoints of FEM and hybrid runs in HDF5, beside the SPH ones of app/sph_checkpoint.h: the
 * finite-element solver's State (fem/elastodynamics.h: u, v^{n+1/2}, v^{n-1/2}, the coupling
 * force, the accounts and the clock, in global DoF order), for a hybrid run the particles and
 * the SPH integrator as well, the run loop's own variables and the scene as used, so that
 * `sphfem SCENE --restart FILE` continues bit for bit. Rank 0 writes `FILE.tmp` and renames it:
 * a writer killed half-way never leaves a half-written file under a real name. Every rank reads.
 *
 * Layout: attributes format, used_parameters and the loop's scalars on the root; the loop's
 * series as datasets (empty ones as a zero NAME_size attribute); group fem/ (the solver state);
 * for the hybrid, particles/ and rates/ of app/sph_checkpoint.h on the root.
 */
#include <app/sph_checkpoint.h>
#include <base/checksum.h>
#include <fem/elastodynamics.h>

#include <string>
#include <utility>
#include <vector>

namespace sphfem::app
{
  /**
   * The run loop's own variables, registered by reference once (the same list writes and
   * reads them): scalars, counters, series and lists of names.
   */
  class LoopState
  {
  public:
    void add(const std::string &name, double &x);
    void add(const std::string &name, unsigned int &x);
    void add(const std::string &name, std::vector<double> &x);
    void add(const std::string &name, std::vector<std::string> &x);

    void write(dealii::HDF5::Group &group) const;
    /// Throws if an entry is missing.
    void read(dealii::HDF5::Group &group);

  private:
    std::vector<std::pair<std::string, double *>>                   scalars;
    std::vector<std::pair<std::string, unsigned int *>>             counters;
    std::vector<std::pair<std::string, std::vector<double> *>>      series;
    std::vector<std::pair<std::string, std::vector<std::string> *>> names;
  };

  /// What a FEM (particles null) or hybrid checkpoint holds.
  struct SolverCheckpoint
  {
    std::string                                format; ///< "sphfem FEM checkpoint 1" or "sphfem hybrid checkpoint 1"
    std::string                                used_parameters;
    LoopState *                                loop       = nullptr;
    fem::ExplicitElastodynamics::State *       fem        = nullptr;
    sph::ParticleData<2> *                     particles  = nullptr;
    typename sph::KickDriftKick<2>::State *    integrator = nullptr;
  };

  /// Writes `file` atomically; call on rank 0 with the gathered solver state.
  void write_solver_checkpoint(const std::string &file, const SolverCheckpoint &checkpoint,
                               unsigned int checkpoint_number);
  /// Reads a checkpoint of checkpoint.format into the registered places; throws
  /// std::runtime_error naming the file and what is wrong.
  void read_solver_checkpoint(const std::string &file, SolverCheckpoint &checkpoint);

  /**
   * `--restart FILE` of a FEM or hybrid run: reads the checkpoint into the registered places,
   * checks that it was written for this scene (app/sph_checkpoint.h's scene_difference) and
   * restores the solver. Bad files get one-line base::InputError naming the file.
   */
  void continue_from(const std::string &file, const std::string &used_parameters,
                     SolverCheckpoint &checkpoint, fem::ExplicitElastodynamics &fem);

  /// The FE state (u, v^{n+1/2}, v^{n-1/2}) into the state checksum.
  void add_to_checksum(base::Checksum &hash, const fem::ExplicitElastodynamics::State &state);
} // namespace sphfem::app
