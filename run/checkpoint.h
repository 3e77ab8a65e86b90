#pragma once
/**
 * @file run/checkpoint.h
 * Checkpoint files (HDF5): the solver's `format` attribute, the scene as used, and whatever the
 * run loop and the solver registered (base/state_registry.h), so that `sphfem SCENE --restart
 * FILE` continues bit for bit as the uninterrupted run would. A checkpoint is written to
 * `FILE.tmp` and renamed: a writer killed half-way never leaves a half-written file under a
 * real name. One rank writes, every rank reads. Layout: the datasets format and
 * used_parameters (text), then the registered entries.
 */
#include <base/state_registry.h>

#include <string>

namespace sphfem::run
{
  /// Writes `file` atomically; call on one rank after registry.prepare_writing() on all.
  /// `number` counts the run's checkpoints from 0 (the test suite's killed writer, below).
  void write_checkpoint(const std::string &file, const std::string &format,
                        const std::string &used_parameters, const base::StateRegistry &registry,
                        unsigned int number);

  /**
   * Reads `file` into the registered places and runs the registry's after-reading hooks
   * (every rank). A file of another format, written for another scene, unreadable, or with a
   * state that does not fit this run throws base::InputError: one line naming the file.
   */
  void read_checkpoint(const std::string &file, const std::string &format,
                       const std::string &used_parameters, const base::StateRegistry &registry);

  /// The `format` attribute of a checkpoint, "" if the file is none.
  std::string checkpoint_format(const std::string &file);

  /// Whether two scenes (used_parameters texts) agree on everything but the run's length and
  /// its output and limits: 'End time', 'Max steps', 'Minimum step ratio' and the Output
  /// subsection. Returns the first differing line of `b`, or "" if they agree.
  std::string scene_difference(const std::string &a, const std::string &b);

  /// The test suite's way of killing a writer half-way through checkpoint number N (the
  /// environment variable SPHFEM_TEST_ABORT_IN_CHECKPOINT=N; tests/app/restart_test.cc).
  bool checkpoint_abort_requested(unsigned int number);
} // namespace sphfem::run
