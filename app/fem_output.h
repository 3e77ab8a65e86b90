#pragma once
/**
 * @file app/fem_output.h
 * The finite elements for the pictures (tools/render.py) and for a failed state: the deformed
 * cells of every rank as one ASCII VTU of quadrilaterals with the cell fields the pictures
 * colour by (density, pressure, von_mises, speed, body).
 */
#include <fem/elastodynamics.h>

#include <string>

namespace sphfem::app
{
  /// Collective: rank 0 gets the VTU text of all cells, the other ranks "".
  std::string mesh_text(const fem::ExplicitElastodynamics &fem);
} // namespace sphfem::app
