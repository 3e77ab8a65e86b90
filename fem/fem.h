#pragma once
/**
 * @file fem/fem.h
 * The deal.II explicit elastodynamics engine lives here (issue 4). Nothing is built yet: a scene
 * that asks for `Mode = fem` or `Mode = hybrid` is rejected with a clear error by the scene reader.
 */
namespace sphfem::fem
{
  /// Whether this build has the FEM engine (false until issue 4 lands).
  bool is_available();
} // namespace sphfem::fem
