#pragma once
/**
 * @file app/sph_setup.h
 * The pieces of an SPH run that the pure-SPH and the hybrid runs share: the materials and the
 * domain of a scene, the conserved totals, the state check that stops an unstable run, the
 * particle snapshot and the pictures.
 */
#include <app/case_analysis.h>
#include <app/scene_parameters.h>
#include <app/sph_simulation.h>
#include <base/output.h>
#include <sph/boundaries.h>
#include <sph/kernel.h>
#include <sph/particles.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace sphfem::app
{
  namespace sph_setup
  {
    /// The SPH equation of state of every material (a linear-elastic one as the equivalent
    /// Mie-Gruneisen form, see scene_parameters.h).
    inline std::vector<materials::EquationOfState> make_materials(const SceneParameters &scene)
    {
      std::vector<materials::EquationOfState> eos;
      for (const auto &m : scene.materials)
        if (m.equation_of_state == "ideal-gas")
          eos.emplace_back(materials::IdealGas{m.gamma});
        else if (m.equation_of_state == "linear-elastic")
          {
            // p = K (1 - rho0 / rho): the small-strain bulk response; the shear part is the
            // elastic strength model (strength_model()).
            double rho0 = 0.0;
            for (const auto &b : scene.bodies)
              if (b.material == m.name && rho0 == 0.0)
                rho0 = b.density;
            const double bulk = elastic_constants(m).bulk_modulus();
            eos.emplace_back(materials::MieGruneisen{rho0 > 0.0 ? rho0 : 1.0,
                                                     std::sqrt(bulk / (rho0 > 0.0 ? rho0 : 1.0)),
                                                     0.0, 0.0});
          }
        else
          eos.emplace_back(materials::MieGruneisen{m.reference_density, m.bulk_sound_speed,
                                                   m.hugoniot_slope, m.grueneisen});
      return eos;
    }

    template <int dim>
    sph::Domain<dim> make_domain(const SceneParameters &scene)
    {
      sph::Domain<dim> domain;
      for (unsigned int d = 0; d < dim; ++d)
        {
          domain.lower[d]   = scene.domain.lower_corner[d];
          domain.upper[d]   = scene.domain.upper_corner[d];
          domain.type[d][0] = sph::boundary_type_from_string(scene.domain.lower_boundary[d]);
          domain.type[d][1] = sph::boundary_type_from_string(scene.domain.upper_boundary[d]);
        }
      return domain;
    }

    /// Totals whose conservation the summary reports.
    template <int dim>
    struct Totals
    {
      double           mass = 0, energy = 0, momentum_scale = 0;
      sph::Vector<dim> momentum;
    };

    template <int dim>
    Totals<dim> totals(const sph::ParticleData<dim> &p)
    {
      Totals<dim> t;
      for (unsigned int i = 0; i < p.n_real; ++i)
        {
          t.mass += p.mass[i];
          t.energy += p.mass[i] * (p.internal_energy[i] + 0.5 * p.velocity[i].norm_square());
          t.momentum += p.mass[i] * p.velocity[i];
          t.momentum_scale += p.mass[i] * p.velocity[i].norm();
        }
      return t;
    }

    /**
     * history.csv: one row every 'Output/History every' steps: time, step, kinetic, internal
     * and total energy, the energy error, and each body's mean (mass-weighted) velocity. Kept in
     * memory and written atomically by flush(); after a restart the rows up to the checkpoint's
     * step are kept and the rest is the continued run's.
     */
    template <int dim>
    void check_state(const sph::ParticleData<dim> &p,
                     const SceneParameters &       scene,
                     const sph::Domain<dim> &      domain,
                     const double                  t,
                     const unsigned int            step)
    {
      double extent = 0;
      for (unsigned int d = 0; d < dim; ++d)
        extent = std::max(extent, domain.upper[d] - domain.lower[d]);
      for (unsigned int i = 0; i < p.n_real; ++i)
        {
          std::string what;
          bool        finite = std::isfinite(p.density[i]) && std::isfinite(p.internal_energy[i]);
          for (unsigned int d = 0; d < dim; ++d)
            finite = finite && std::isfinite(p.position[i][d]) && std::isfinite(p.velocity[i][d]);
          if (!finite)
            what = "a non-finite value (NaN or Inf)";
          else if (!(p.density[i] > 0.0))
            what = "density " + std::to_string(p.density[i]) + " <= 0";
          else if (scene.materials[p.material[i]].equation_of_state == "ideal-gas" &&
                   p.internal_energy[i] < 0.0)
            what = "internal energy " + std::to_string(p.internal_energy[i]) + " < 0";
          else
            for (unsigned int d = 0; d < dim; ++d)
              if (p.position[i][d] < domain.lower[d] - 10.0 * extent ||
                  p.position[i][d] > domain.upper[d] + 10.0 * extent)
                what = "escaped far outside the domain";
          if (!what.empty())
            {
              std::ostringstream s;
              s << "unstable at step " << step << ", t = " << t << ": particle " << p.id[i]
                << " (body '" << scene.bodies[p.body[i]].name << "') at x = (" << p.position[i]
                << ") has " << what;
              throw InstabilityError(s.str());
            }
        }
    }

    template <int dim>
    std::string snapshot_text(const sph::ParticleData<dim> &p)
    {
      const unsigned int  n = p.n_real;
      std::vector<double> xyz(3 * n, 0.0);
      base::PointField    rho{"density", 1, {}}, pres{"pressure", 1, {}}, e{"internal_energy", 1, {}},
        h{"smoothing_length", 1, {}}, m{"mass", 1, {}}, id{"id", 1, {}}, body{"body", 1, {}},
        vel{"velocity", 3, std::vector<double>(3 * n, 0.0)}, sxx{"deviator_xx", 1, {}},
        eps{"plastic_strain", 1, {}}, vm{"von_mises", 1, {}}, temp{"temperature", 1, {}},
        dmg{"damage", 1, {}}, fail{"failed", 1, {}};
      for (unsigned int i = 0; i < n; ++i)
        {
          for (unsigned int d = 0; d < dim; ++d)
            {
              xyz[3 * i + d]       = p.position[i][d];
              vel.values[3 * i + d] = p.velocity[i][d];
            }
          rho.values.push_back(p.density[i]);
          pres.values.push_back(p.pressure[i]);
          e.values.push_back(p.internal_energy[i]);
          h.values.push_back(p.smoothing_length[i]);
          m.values.push_back(p.mass[i]);
          id.values.push_back(p.id[i]);
          body.values.push_back(p.body[i]);
          sxx.values.push_back(p.deviator[i].xx);
          eps.values.push_back(p.plastic_strain[i]);
          vm.values.push_back(p.deviator[i].von_mises());
          temp.values.push_back(p.temperature[i]);
          dmg.values.push_back(p.damage[i]);
          fail.values.push_back(p.failed[i]);
        }
      return base::vtu_points(xyz, {rho, pres, e, vel, h, m, id, body, sxx, eps, vm, temp, dmg, fail});
    }

    /**
     * Draws the pictures of a finished run with tools/render.py (Debian's python3-matplotlib)
     * into OUT/pictures/; returns where they are, or why there are none (a missing renderer
     * does not fail the run, but it is said on stderr and in the summary).
     */
    inline std::string render_pictures(const SceneParameters &    scene,
                                const std::string &        out_dir,
                                const std::vector<double> &times,
                                const bool                 quiet)
    {
      std::ostringstream command, list;
      for (unsigned int k = 0; k < times.size(); ++k)
        list << (k ? "," : "") << std::setprecision(10) << times[k];
      const std::string script = std::string(SPHFEM_SOURCE_DIR) + "/tools/render.py";
      command << "/usr/bin/python3 '" << script << "' '" << out_dir << "' --field "
              << scene.output.picture_field << " --times " << list.str()
              << (scene.geometry == "axisymmetric" ? " --mirror" : "") << " --title '"
              << scene.scene_name << "'" << (quiet ? " > /dev/null" : "");
      const int status = std::system(command.str().c_str());
      if (status != 0)
        {
          std::cerr << "sphfem: warning: the pictures were not drawn (" << command.str()
                    << " exited with " << status << ")" << std::endl;
          return "failed: tools/render.py exited with status " + std::to_string(status);
        }
      return out_dir + "/pictures";
    }

    /// The real particles as the penetration analysis reads them (2D r-z).
    inline ParticleSample penetration_sample(const sph::ParticleData<2> &particles)
    {
      ParticleSample sample;
      for (unsigned int i = 0; i < particles.n_real; ++i)
        {
          sample.r.push_back(particles.position[i][0]);
          sample.z.push_back(particles.position[i][1]);
          sample.v_r.push_back(particles.velocity[i][0]);
          sample.v_z.push_back(particles.velocity[i][1]);
          sample.mass.push_back(particles.mass[i]);
          sample.body.push_back(particles.body[i]);
        }
      return sample;
    }

    /**
     * The Shepard (kernel-weighted) average of the particles around x: velocity and the stress
     * components (xx, yy, xy) = -p + S. Zero where no particle is within reach.
     */
    inline std::array<double, 5> shepard_sample(const sph::ParticleData<2> &p,
                                                const sph::Vector<2> &      x)
    {
      std::array<double, 5> out{{0, 0, 0, 0, 0}};
      double                w_sum = 0.0;
      for (unsigned int i = 0; i < p.n_real; ++i)
        {
          const double w = sph::CubicSpline<2>::value((p.position[i] - x).norm(), p.smoothing_length[i]);
          if (w <= 0.0)
            continue;
          w_sum += w;
          out[0] += w * p.velocity[i][0];
          out[1] += w * p.velocity[i][1];
          out[2] += w * (p.deviator[i].xx - p.pressure[i]);
          out[3] += w * (p.deviator[i].yy - p.pressure[i]);
          out[4] += w * p.deviator[i].xy;
        }
      if (w_sum > 0.0)
        for (double &v : out)
          v /= w_sum;
      return out;
    }

    /**
     * gauges.csv (every gauge: vx, vy, sxx, syy, sxy per time) and gauge_velocity.csv (the
     * first gauge's velocity history: t, v_x, v_y), written atomically.
     */
    inline void write_gauges(const std::string &dir, const std::vector<double> &time,
                             const std::vector<std::vector<double>> &samples)
    {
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
      base::write_file_atomically(dir + "/gauges.csv", csv.str());
      if (!samples.empty())
        base::write_file_atomically(dir + "/gauge_velocity.csv", velocity.str());
    }
    /**
     * oscillating-plate in SPH and hybrid runs: the period from the upward zero crossings of
     * the first gauge's v_y, against thin-plate theory for the analysed body (DESIGN.md
     * section 8; the same reference as the FEM analysis).
     */
    inline void analyse_plate_period(const SceneParameters &scene, const std::vector<double> &time,
                                     const std::vector<std::vector<double>> &samples,
                                     base::Summary &summary)
    {
      if (samples.empty())
        return;
      const auto & body   = scene.bodies[scene.analysis_body()];
      const auto   m      = elastic_constants(scene.materials[scene.material_index(body.material)]);
      const double length = body.upper_corner[0] - body.lower_corner[0];
      const double height = body.upper_corner[1] - body.lower_corner[1];
      const double k = 1.875 / length, nu = m.poisson(), e = m.young();
      const double omega =
        std::sqrt(e * height * height * std::pow(k, 4) / (12.0 * body.density * (1.0 - nu * nu)));
      std::vector<double> crossings;
      for (std::size_t n = 1; n < time.size(); ++n)
        {
          const double a = samples[0][5 * (n - 1) + 1], b = samples[0][5 * n + 1];
          if (a < 0.0 && b >= 0.0)
            crossings.push_back(time[n - 1] + (time[n] - time[n - 1]) * (-a) / (b - a));
        }
      const double period =
        crossings.size() < 2 ? 0.0 : (crossings.back() - crossings.front()) / (crossings.size() - 1);
      summary.set_compared("period", period, 2.0 * M_PI / omega);
      double peak = 0.0;
      for (std::size_t n = 0; n < time.size(); ++n)
        peak = std::max(peak, std::abs(samples[0][5 * n + 1]));
      summary.set("tip_peak_velocity", peak);
      // The peak of the last whole half period (between the last two sign changes): against
      // tip_peak_velocity, how much of the motion is left (an elastic plate keeps it all).
      std::vector<std::size_t> changes;
      for (std::size_t n = 1; n < time.size(); ++n)
        if ((samples[0][5 * (n - 1) + 1] < 0.0) != (samples[0][5 * n + 1] < 0.0))
          changes.push_back(n);
      double last_peak = 0.0;
      if (changes.size() >= 2)
        for (std::size_t n = changes[changes.size() - 2]; n < changes.back(); ++n)
          last_peak = std::max(last_peak, std::abs(samples[0][5 * n + 1]));
      summary.set("tip_last_peak_velocity", last_peak);
    }
  } // namespace sph_setup
} // namespace sphfem::app
