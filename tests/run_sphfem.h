#pragma once
// Test helper: runs the sphfem binary (SPHFEM_BINARY, set by tests/CMakeLists.txt) with the given
// arguments, stdout and stderr together, and returns its exit status and output.
#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace sphfem::testing_support
{
  struct Result
  {
    int         status; ///< the exit status, -1 if it did not exit normally
    std::string output; ///< stdout and stderr
  };

  /// `environment` goes before the command (e.g. "VAR=1").
  inline Result run_sphfem(const std::string &arguments, const std::string &environment = "")
  {
    const std::string command =
      environment + " " + std::string(SPHFEM_BINARY) + " " + arguments + " 2>&1";
    Result r{-1, ""};
    FILE * pipe = popen(command.c_str(), "r");
    char   buffer[4096];
    while (pipe && fgets(buffer, sizeof(buffer), pipe))
      r.output += buffer;
    const int raw = pipe ? pclose(pipe) : -1;
    r.status      = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    return r;
  }
} // namespace sphfem::testing_support
