#pragma once
/**
 * @file base/time_step.h
 * A proposed time step and the reason that set it: every solver's stable_time_step() returns one
 * (run/solver.h), the run loop takes the smallest and shows its reason in the progress line.
 */
#include <string>

namespace sphfem::base
{
  struct TimeStep
  {
    double      dt;
    std::string reason;
  };
} // namespace sphfem::base
