#include <app/run_scene.h>
#include <coupling/adaptive_solver.h>
#include <coupling/hybrid_solver.h>
#include <fem/solid_solver.h>
#include <fem/solver.h>
#include <sph/solver.h>

#include <deal.II/base/mpi.h>

#include <stdexcept>

namespace sphfem::app
{
  std::unique_ptr<run::Solver> make_solver(const SceneParameters &scene, const run::RecordSettings &records)
  {
    const bool mpi = dealii::Utilities::MPI::job_supports_mpi();
    if (scene.mode != "sph" && !mpi)
      throw std::runtime_error("a FEM or hybrid run needs MPI initialised (MPI_InitFinalize)");
    if (scene.mode == "fem" && fem::uses_solid(scene, scene.fem))
      return std::make_unique<fem::SolidSolver>(scene, scene.fem, records);
    if (scene.mode == "fem")
      return std::make_unique<fem::Solver>(scene, scene.fem, records);
    if (scene.mode == "adaptive")
      return std::make_unique<coupling::AdaptiveSolver>(scene, scene.sph, scene.fem, scene.hybrid, records);
    if (scene.mode == "hybrid")
      return std::make_unique<coupling::HybridSolver>(scene, scene.sph, scene.fem, scene.hybrid, records);
    if (scene.dimension == 1)
      return std::make_unique<sph::Solver<1>>(scene, scene.sph, records);
    if (scene.dimension == 2)
      return std::make_unique<sph::Solver<2>>(scene, scene.sph, records);
    return std::make_unique<sph::Solver<3>>(scene, scene.sph, records);
  }

  base::Summary run_scene(const SceneParameters &scene, const RunOptions &options)
  {
    run::Loop loop(scene, scene.run, scene.analysis, options);
    const auto solver = make_solver(scene, {loop.output_directory(), scene.run.output.history_every,
                                            scene.analysis.gauges()});
    return loop.run(*solver);
  }
} // namespace sphfem::app
