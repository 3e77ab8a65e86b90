/**
 * sphfem: Riemann-SPH, deal.II FEM and their hybrid for high-velocity impact.
 *
 *   sphfem SCENE.prm [--output DIR] [--set "Subsection/entry=value"]... [--restart FILE]
 *                    [--threads N] [--max-particles N] [--help]
 *   sphfem --print-parameters
 *
 * Exit status: 0 success, 2 bad input (one line FILE:LINE: ENTRY: reason on stderr), 3 the run
 * went unstable (diagnosis on stderr; the snapshots and checkpoints written so far are kept, no
 * summary.json), 4 a file could not be written (a full disk: one line naming it and the last good
 * checkpoint, no summary.json), 130 / 143 stopped by SIGINT / SIGTERM after writing a checkpoint.
 */
#include <app/run_scene.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>

#include <cctype>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace
{
  const char *usage =
    "usage: sphfem SCENE.prm [--output DIR] [--set \"Subsection/entry=value\"]... [--quiet]\n"
    "                        [--restart CHECKPOINT.h5] [--inject-nan STEP] [--threads N]\n"
    "                        [--max-particles N]\n"
    "       sphfem --print-parameters      (a complete default scene, every entry documented)\n"
    "       sphfem --help\n"
    "Runs the scene and writes used_parameters.prm, git_revision.txt, particles.pvd + .vtu\n"
    "snapshots, history.csv, HDF5 checkpoints and summary.json to DIR (default\n"
    "output/<scene name>). --restart continues a run from one of its checkpoints (same\n"
    "scene; End time and Output entries may differ; on any number of MPI ranks).\n"
    "--inject-nan puts a NaN into the state\n"
    "after STEP (to see the instability guard at work). --threads N: threads per MPI rank\n"
    "(default: the cores, shared among the ranks of a node, or DEAL_II_NUM_THREADS); the\n"
    "results are the same for any number of threads, bit for bit. --max-particles N: refuse\n"
    "a scene whose bodies span more lattice points than N (default: what the memory\n"
    "available holds, 3 kB a point), before anything is allocated.\n"
    "Exit status: 0 done, 2 bad input (the output folder included), 3 the run went\n"
    "unstable, 4 a file could not be written (disk full), 130/143 stopped by\n"
    "SIGINT/SIGTERM (a checkpoint is written first).\n";
}

int main(int argc, char **argv)
{
  using namespace sphfem;
  // MPI (with deal.II's PETSc and p4est set-up, about a second) starts only when the run needs
  // it: under mpirun, or for a FEM scene. --help and serial SPH runs start at once.
  // Threads per rank: --threads N (which wins over DEAL_II_NUM_THREADS), else deal.II's
  // default (the cores of the node shared among its ranks, or DEAL_II_NUM_THREADS).
  unsigned int n_threads = dealii::numbers::invalid_unsigned_int;
  for (int k = 1; k + 1 < argc; ++k)
    if (std::string(argv[k]) == "--threads")
      {
        const std::string value = argv[k + 1];
        if (value.empty() || value.size() > 4 ||
            value.find_first_not_of("0123456789") != std::string::npos || std::stoul(value) == 0)
          {
            std::cerr << "sphfem: --threads needs a number >= 1, got '" << value << "'\n";
            return 2;
          }
        n_threads = std::stoul(value);
        unsetenv("DEAL_II_NUM_THREADS");
        dealii::MultithreadInfo::set_thread_limit(n_threads);
      }
  std::optional<dealii::Utilities::MPI::MPI_InitFinalize> mpi;
  // Every rank of a FEM run reads the same checkpoint at once: HDF5's file locks would refuse
  // all readers but one (read-only access needs none; writers rename a finished file).
  setenv("HDF5_USE_FILE_LOCKING", "FALSE", 0);
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_RANK") || std::getenv("PMIX_RANK"))
    mpi.emplace(argc, argv, n_threads);
  const bool root = !mpi || dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  std::string              scene_file;
  std::vector<std::string> overrides;
  app::RunOptions          options;
  double                   max_points = 0.0;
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
      if ((arg == "--output" || arg == "--set" || arg == "--restart" || arg == "--inject-nan" ||
           arg == "--threads" || arg == "--max-particles") &&
          k + 1 >= argc)
        {
          std::cerr << "sphfem: " << arg << " needs a value\n" << usage;
          return 2;
        }
      if (arg == "--output")
        options.output_directory = argv[++k];
      else if (arg == "--set")
        overrides.push_back(argv[++k]);
      else if (arg == "--threads")
        ++k; // read above, before MPI starts
      else if (arg == "--quiet")
        options.quiet = true;
      else if (arg == "--restart")
        options.restart_file = argv[++k];
      else if (arg == "--max-particles")
        {
          const std::string value = argv[++k];
          if (value.empty() || value.size() > 15 ||
              value.find_first_not_of("0123456789") != std::string::npos || std::stod(value) < 1.0)
            {
              std::cerr << "sphfem: --max-particles needs a number >= 1, got '" << value << "'\n";
              return 2;
            }
          max_points = std::stod(value);
        }
      else if (arg == "--inject-nan")
        {
          const std::string value = argv[++k];
          if (value.empty() || value.find_first_not_of("0123456789") != std::string::npos ||
              std::stoul(value) == 0)
            {
              std::cerr << "sphfem: --inject-nan needs a step number >= 1, got '" << value << "'\n";
              return 2;
            }
          options.inject_nan_step = std::stoul(value);
        }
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
      const app::SceneParameters scene = app::SceneParameters::read(scene_file, overrides, max_points);
      if (!mpi && scene.mode != "sph")
        mpi.emplace(argc, argv, n_threads);
      if (!root)
        options.quiet = true;
      const base::Summary summary = app::run_scene(scene, options);
      if (!options.quiet)
        std::cout << summary.to_json();
      return 0;
    }
  catch (const base::InputError &e)
    {
      // Every rank reads the same scene and fails alike: one line, from the first rank.
      if (root)
        std::cerr << e.what() << std::endl;
      return 2;
    }
  catch (const run::InstabilityError &e)
    {
      std::cerr << "sphfem: " << e.what() << std::endl;
      return 3;
    }
  catch (const base::OutputError &e)
    {
      std::cerr << "sphfem: " << e.what() << std::endl;
      return 4;
    }
  catch (const run::InterruptedError &e)
    {
      std::cerr << "sphfem: " << e.what() << std::endl;
      return 128 + e.signal;
    }
  catch (const std::exception &e)
    {
      // A defect of the program, not of the input: one line still (deal.II's exceptions span
      // many, with a stack trace).
      std::string what = e.what();
      what             = what.substr(0, what.find("Stacktrace:"));
      std::string line;
      for (const char c : what)
        if (!std::isspace(static_cast<unsigned char>(c)) || (!line.empty() && line.back() != ' '))
          line += std::isspace(static_cast<unsigned char>(c)) ? ' ' : c;
      while (!line.empty() && (line.back() == ' ' || line.back() == '-'))
        line.pop_back();
      std::cerr << "sphfem: error: " << line << std::endl;
      return 1;
    }
}
