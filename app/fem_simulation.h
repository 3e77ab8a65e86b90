#pragma once
/**
 * @file app/fem_simulation.h
 * An FEM-only run of a scene (Mode = fem): the bodies are meshed (fem/mesh.h) and advanced with
 * the explicit elastodynamics engine (fem/elastodynamics.h) to the end time on all MPI ranks of
 * MPI_COMM_WORLD; rank 0 writes `gauges.csv`, the `.pvd` index and `summary.json`.
 */
#include <app/scene_parameters.h>
#include <app/sph_simulation.h>
#include <base/output.h>

#include <string>

namespace sphfem::app
{
  base::Summary run_fem(const SceneParameters &scene, const std::string &output_directory,
                        const RunOptions &options);
} // namespace sphfem::app
