#pragma once
/**
 * @file app/hybrid_simulation.h
 * A hybrid run (Mode = hybrid, DESIGN.md §7): inside 'Hybrid/SPH zone' the bodies are Riemann-SPH
 * particles, outside it deal.II finite elements, joined by the interface particle layer of
 * coupling/interface_layer.h. One global time step, the smaller of the two solvers' stable steps.
 * Writes the particle and mesh snapshots (particles.pvd, fem.pvd, and hybrid.pvd with both as
 * parts), gauges.csv, history.csv and summary.json.
 */
#include <app/scene_parameters.h>
#include <app/sph_simulation.h>
#include <base/output.h>

#include <string>

namespace sphfem::app
{
  base::Summary run_hybrid(const SceneParameters &scene, const std::string &output_directory,
                           const RunOptions &options);
} // namespace sphfem::app
