#pragma once
/**
 * @file run/progress.h
 * What a long run needs besides its physics, for every mode (the run loop uses both):
 *  - SignalGuard: while it lives, SIGINT and SIGTERM only set a flag; the run loop checks it
 *    after each step, writes a checkpoint and stops with a clear message (exit 128 + signal);
 *  - Progress: a progress line (simulated time, step, dt and the reason that set it, wall time,
 *    ETA, energy error). On a terminal it is refreshed in place every 0.2 s (or 'Output/Progress
 *    interval' if that is shorter); otherwise (CI, logs) one plain line every 'Output/Progress
 *    interval' seconds.
 */
#include <base/time_step.h>

#include <chrono>
#include <csignal>
#include <string>

namespace sphfem::run
{
  class SignalGuard
  {
  public:
    SignalGuard();
    ~SignalGuard();
    SignalGuard(const SignalGuard &) = delete;
    SignalGuard &operator=(const SignalGuard &) = delete;

    /// The signal caught since construction (SIGINT or SIGTERM), 0 if none.
    int caught() const;
    /// "SIGINT" or "SIGTERM".
    static const char *name(int signal);

  private:
    using Handler = void (*)(int);
    Handler previous_int, previous_term;
  };

  class Progress
  {
  public:
    /// interval: seconds between plain lines (0: silent); the run goes from start_time to end_time.
    Progress(double interval, double start_time, double end_time);

    /// Whether a line is due now.
    bool due() const;
    void show(double t, unsigned int step, const base::TimeStep &dt, double energy_error);
    /// Ends the in-place line on a terminal.
    void finish();

  private:
    using Clock = std::chrono::steady_clock;
    double            interval, end_time;
    bool              terminal, shown = false;
    Clock::time_point start, last;
    double            t_start = -1.0;
  };
} // namespace sphfem::run
