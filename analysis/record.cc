#include <analysis/record.h>
#include <base/output.h>

#include <iomanip>
#include <sstream>

namespace sphfem::analysis
{
  void write_gauges(const std::string &directory, const GaugeSeries &gauges)
  {
    const auto &       time    = gauges.time;
    const auto &       samples = gauges.samples;
    std::ostringstream csv, velocity;
    csv << std::setprecision(12) << "t";
    for (unsigned int g = 0; g < samples.size(); ++g)
      for (const char *q : {"vx", "vy", "sxx", "syy", "sxy"})
        csv << ",g" << g << "_" << q;
    csv << "\n";
    velocity << std::setprecision(12) << "t,velocity_x,velocity_y\n";
    for (std::size_t n = 0; n < time.size(); ++n)
      {
        csv << time[n];
        for (const auto &g : samples)
          for (unsigned int k = 0; k < 5; ++k)
            csv << "," << g[5 * n + k];
        csv << "\n";
        if (!samples.empty())
          velocity << time[n] << "," << samples[0][5 * n] << "," << samples[0][5 * n + 1] << "\n";
      }
    base::write_file_atomically(directory + "/gauges.csv", csv.str());
    if (!samples.empty())
      base::write_file_atomically(directory + "/gauge_velocity.csv", velocity.str());
  }

  void write_fem_history(const std::string &directory, const FemHistory &h,
                         const std::vector<std::string> &body_names)
  {
    std::ostringstream csv;
    csv << std::setprecision(12) << "# t";
    for (unsigned int g = 0; g < h.n_gauges; ++g)
      csv << ", g" << g << "_ux, g" << g << "_uy, g" << g << "_vx, g" << g << "_vy";
    for (unsigned int b = 0; b < h.n_bodies; ++b)
      csv << ", wall_force_" << body_names[b];
    csv << "\n# gauge nodes:";
    for (unsigned int g = 0; g < h.n_gauges; ++g)
      csv << " (" << h.gauge_x[g] << ", " << h.gauge_y[g] << ")";
    csv << "\n";
    for (std::size_t n = 0; n < h.time.size(); ++n)
      {
        csv << h.time[n];
        for (unsigned int g = 0; g < h.n_gauges; ++g)
          for (unsigned int k = 0; k < 4; ++k)
            csv << ", " << h.gauge[g][4 * n + k];
        for (unsigned int b = 0; b < h.n_bodies; ++b)
          csv << ", " << h.wall[b][n];
        csv << "\n";
      }
    base::write_file_atomically(directory + "/gauges.csv", csv.str());
  }
} // namespace sphfem::analysis
