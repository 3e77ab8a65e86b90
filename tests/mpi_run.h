#pragma once
// Whole runs under mpirun for the MPI tests (tests/sph/distribution_test.cc,
// tests/coupling/hybrid_mpi_test.cc): a scene on n ranks into a folder, and its summary.json.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace sphfem::testing_support
{
  inline std::string read(const std::string &file)
  {
    std::ifstream     in(file);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  /// Runs a scene of cases/ on n ranks (one thread each) into `dir` (its output in dir.log),
  /// without snapshots or pictures; returns the exit status.
  inline int run_on(const unsigned int n_ranks, const std::string &scene, const std::string &dir,
                    const std::string &extra)
  {
    // CI runs as root; Open MPI refuses that unless told, and may have fewer slots than ranks.
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    std::filesystem::remove_all(dir);
    const std::string command = std::string(MPIEXEC) + " --oversubscribe -np " + std::to_string(n_ranks) +
                                " " + SPHFEM_BINARY + " " + SPHFEM_SOURCE_DIR + "/cases/" + scene +
                                " --quiet --threads 1 --output " + dir +
                                " --set 'Output/Write snapshots=false' --set 'Output/Picture times=' " +
                                extra + " > " + dir + ".log 2>&1";
    const int status = std::system(command.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  /// summary.json's numbers and strings.
  struct Summary
  {
    std::map<std::string, double>      numbers;
    std::map<std::string, std::string> strings;
  };
  inline Summary summary_of(const std::string &dir)
  {
    Summary           s;
    const std::string text = read(dir + "/summary.json");
    const std::regex  number("\"([a-z_0-9]+)\": ([-+0-9.eE]+|nan|inf)[,\n]");
    const std::regex  string("\"([a-z_0-9]+)\": \"([^\"]*)\"");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), number); it != std::sregex_iterator(); ++it)
      s.numbers[(*it)[1]] = std::stod((*it)[2]);
    for (auto it = std::sregex_iterator(text.begin(), text.end(), string); it != std::sregex_iterator(); ++it)
      s.strings[(*it)[1]] = (*it)[2];
    return s;
  }
} // namespace sphfem::testing_support
