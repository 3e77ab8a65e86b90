#include <run/progress.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace sphfem::run
{
  namespace
  {
    volatile std::sig_atomic_t caught_signal = 0;

    extern "C" void on_signal(const int signal)
    {
      caught_signal = signal;
    }

    std::string clock_text(const double seconds)
    {
      if (!std::isfinite(seconds) || seconds < 0.0)
        return "?";
      std::ostringstream s;
      const long         total = std::lround(seconds);
      if (total >= 3600)
        s << total / 3600 << "h" << std::setw(2) << std::setfill('0') << (total / 60) % 60 << "m";
      else if (total >= 60)
        s << total / 60 << "m" << std::setw(2) << std::setfill('0') << total % 60 << "s";
      else
        s << std::fixed << std::setprecision(1) << seconds << "s";
      return s.str();
    }
  } // namespace

  SignalGuard::SignalGuard()
  {
    caught_signal = 0;
    previous_int  = std::signal(SIGINT, on_signal);
    previous_term = std::signal(SIGTERM, on_signal);
  }

  SignalGuard::~SignalGuard()
  {
    std::signal(SIGINT, previous_int);
    std::signal(SIGTERM, previous_term);
  }

  int SignalGuard::caught() const
  {
    return caught_signal;
  }

  const char *SignalGuard::name(const int signal)
  {
    return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "no signal";
  }

  Progress::Progress(const double interval, const double start_time, const double end_time)
    : interval(interval)
    , end_time(end_time)
    , terminal(interval > 0.0 && isatty(STDOUT_FILENO))
    , start(Clock::now())
    , last(Clock::now())
    , t_start(start_time)
  {}

  bool Progress::due() const
  {
    if (interval <= 0.0)
      return false;
    const double since = std::chrono::duration<double>(Clock::now() - last).count();
    return since >= (terminal ? std::min(0.2, interval) : interval);
  }

  void Progress::show(const double t, const unsigned int step, const base::TimeStep &dt,
                      const double energy_error)
  {
    last              = Clock::now();
    const double wall = std::chrono::duration<double>(last - start).count();
    // ETA from the simulated time covered so far in this process.
    const double rate = t > t_start ? (t - t_start) / wall : 0.0;
    const double eta  = rate > 0.0 ? (end_time - t) / rate : -1.0;
    std::ostringstream line;
    line << "t = " << std::setprecision(4) << std::scientific << t << " s (" << std::fixed
         << std::setprecision(1) << 100.0 * t / end_time << " %)  step " << step
         << "  dt = " << std::scientific << std::setprecision(3) << dt.dt << " (" << dt.reason
         << ")  wall " << clock_text(wall) << "  ETA " << clock_text(eta)
         << "  energy error " << std::setprecision(2) << energy_error;
    if (terminal)
      {
        std::cout << "\r\033[K" << line.str() << std::flush;
        shown = true;
      }
    else
      std::cout << "  " << line.str() << std::endl;
  }

  void Progress::finish()
  {
    if (terminal && shown)
      std::cout << std::endl;
    shown = false;
  }
} // namespace sphfem::run
