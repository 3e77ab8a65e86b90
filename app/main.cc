/**
 * sphfem: Riemann-SPH (and, later, deal.II FEM and the hybrid) for high-velocity impact.
 *
 *   sphfem SCENE.prm [--output DIR] [--set "Subsection/entry=value"]... [--help]
 *   sphfem --print-parameters
 *
 * Exit status: 0 success, 2 bad input (one line FILE:LINE: ENTRY: reason on stderr), 3 the run
 * went unstable (diagnosis on stderr; the last good snapshot is kept, no summary.json).
 */
#include <app/scene_parameters.h>
#include <app/sph_simulation.h>

#include <deal.II/base/mpi.h>

#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace
{
  const char *usage =
    "usage: sphfem SCENE.prm [--output DIR] [--set \"Subsection/entry=value\"]... [--quiet]\n"
    "       sphfem --print-parameters      (a complete default scene, every entry documented)\n"
    "       sphfem --help\n"
    "Runs the scene and writes used_parameters.prm, git_revision.txt, particles.pvd + .vtu\n"
    "snapshots and summary.json to DIR (default output/<scene name>).\n"
    "Exit status: 0 done, 2 bad input, 3 the run went unstable.\n";
}

int main(int argc, char **argv)
{
  using namespace sphfem;
  // MPI (with deal.II's PETSc and p4est set-up, about a second) starts only when the run needs
  // it: under mpirun, or for a FEM scene. --help and serial SPH runs start at once.
  // One thread per rank (threads come with issue 7).
  std::optional<dealii::Utilities::MPI::MPI_InitFinalize> mpi;
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_RANK") || std::getenv("PMIX_RANK"))
    mpi.emplace(argc, argv, 1);
  const bool root = !mpi || dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  std::string              scene_file;
  std::vector<std::string> overrides;
  app::RunOptions          options;
  for (int k = 1; k < argc; ++k)
    {
      const std::string arg = argv[k];
      if (arg == "--help" || arg == "-h")
        {
          std::cout << usage;
          return 0;
        }
      if (arg == "--print-parameters")
        {
          app::SceneParameters::print_defaults(std::cout);
          return 0;
        }
      if ((arg == "--output" || arg == "--set") && k + 1 >= argc)
        {
          std::cerr << "sphfem: " << arg << " needs a value\n" << usage;
          return 2;
        }
      if (arg == "--output")
        options.output_directory = argv[++k];
      else if (arg == "--set")
        overrides.push_back(argv[++k]);
      else if (arg == "--quiet")
        options.quiet = true;
      else if (!arg.empty() && arg[0] == '-')
        {
          std::cerr << "sphfem: unknown option " << arg << "\n" << usage;
          return 2;
        }
      else if (scene_file.empty())
        scene_file = arg;
      else
        {
          std::cerr << "sphfem: more than one scene file given (" << scene_file << ", " << arg
                    << ")\n";
          return 2;
        }
    }
  if (scene_file.empty())
    {
      std::cerr << "sphfem: no scene file given\n" << usage;
      return 2;
    }

  try
    {
      const app::SceneParameters scene = app::SceneParameters::read(scene_file, overrides);
      if (!mpi && scene.mode == "fem")
        mpi.emplace(argc, argv, 1);
      if (!root)
        options.quiet = true;
      if (!options.quiet)
        std::cout << "sphfem: scene " << scene_file << " (" << scene.dimension << "D, "
                  << scene.mode << ", "
                  << (scene.mode == "fem" ? "Q" + std::to_string(scene.fem.degree) + " " + scene.geometry :
                                            scene.scheme.describe())
                  << ")" << std::endl;
      const base::Summary summary = app::run_scene(scene, options);
      if (!options.quiet)
        std::cout << summary.to_json();
      return 0;
    }
  catch (const base::InputError &e)
    {
      std::cerr << e.what() << std::endl;
      return 2;
    }
  catch (const app::InstabilityError &e)
    {
      std::cerr << "sphfem: " << e.what() << std::endl;
      return 3;
    }
  catch (const std::exception &e)
    {
      std::cerr << "sphfem: error: " << e.what() << std::endl;
      return 1;
    }
}
