#pragma once
/**
 * @file coupling/coupling.h
 * The interface-particle adapter between SPH and FEM (issue 5). Nothing is built yet.
 */
namespace sphfem::coupling
{
  /// Whether this build has the hybrid adapter (false until issue 5 lands).
  bool is_available();
} // namespace sphfem::coupling
