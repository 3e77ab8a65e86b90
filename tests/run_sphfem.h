#pragma once
// Test helpers: runs the sphfem binary (SPHFEM_BINARY, set by tests/CMakeLists.txt) with the given
// arguments, stdout and stderr together, and returns its exit status and output.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <chrono>
#include <csignal>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

namespace sphfem::testing_support
{
  struct Result
  {
    int         status; ///< the exit status, -1 if it did not exit normally
    std::string output; ///< stdout and stderr
  };

  /// Runs a shell command line; returns its exit status and what it printed on stdout.
  inline Result run_command(const std::string &command)
  {
    Result r{-1, ""};
    FILE * pipe = popen(command.c_str(), "r");
    char   buffer[4096];
    while (pipe && fgets(buffer, sizeof(buffer), pipe))
      r.output += buffer;
    const int raw = pipe ? pclose(pipe) : -1;
    r.status      = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    return r;
  }

  /// `environment` goes before the command (e.g. "VAR=1").
  inline Result run_sphfem(const std::string &arguments, const std::string &environment = "")
  {
    return run_command(environment + " " + std::string(SPHFEM_BINARY) + " " + arguments + " 2>&1");
  }

  /// Runs the binary with `arguments`, output to `log`, and sends it SIGTERM `seconds` after
  /// the file `started` has appeared (a run's used_parameters.prm: the end of its set-up, whose
  /// length varies between machines far more than a step's); returns its exit status (-1 if it
  /// did not exit normally).
  inline int run_sphfem_and_terminate(const std::string &arguments, const std::string &log,
                                      const int seconds, const std::filesystem::path &started)
  {
    const pid_t pid = fork();
    if (pid < 0)
      return -1;
    if (pid == 0)
      {
        const std::string command = "exec " + std::string(SPHFEM_BINARY) + " " + arguments + " > " + log + " 2>&1";
        execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char *>(nullptr));
        _exit(127);
      }
    int raw = 0;
    for (int n = 0; n < 1200 && !std::filesystem::exists(started); ++n)
      {
        if (waitpid(pid, &raw, WNOHANG) == pid) // ended before its set-up was done
          return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    std::this_thread::sleep_for(std::chrono::seconds(seconds));
    kill(pid, SIGTERM);
    waitpid(pid, &raw, 0);
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }

  inline std::string read_file(const std::filesystem::path &file)
  {
    std::ifstream      in(file);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  /// summary.json's state_checksum in a run's output folder ("none" if there is none).
  inline std::string state_checksum(const std::filesystem::path &dir)
  {
    std::smatch       m;
    const std::string text = read_file(dir / "summary.json");
    if (!std::regex_search(text, m, std::regex("\"state_checksum\": \"([0-9a-f]+)\"")))
      return "none";
    return m[1];
  }
} // namespace sphfem::testing_support
