#include <app/sph_checkpoint.h>
#include <base/checksum.h>

#include <deal.II/base/hdf5.h>

#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace sphfem::app
{
  namespace
  {
    namespace H5 = dealii::HDF5;

    template <int dim>
    std::vector<double> flatten(const std::vector<sph::Vector<dim>> &v)
    {
      std::vector<double> out;
      out.reserve(v.size() * dim);
      for (const auto &x : v)
        for (unsigned int d = 0; d < dim; ++d)
          out.push_back(x[d]);
      return out;
    }
    template <int dim>
    std::vector<double> flatten(const std::vector<sph::Matrix<dim>> &v)
    {
      std::vector<double> out;
      out.reserve(v.size() * dim * dim);
      for (const auto &m : v)
        for (unsigned int a = 0; a < dim; ++a)
          for (unsigned int b = 0; b < dim; ++b)
            out.push_back(m[a][b]);
      return out;
    }
    std::vector<double> flatten(const std::vector<materials::Deviator> &v)
    {
      std::vector<double> out;
      out.reserve(4 * v.size());
      for (const auto &s : v)
        out.insert(out.end(), {s.xx, s.yy, s.zz, s.xy});
      return out;
    }
    template <int dim>
    void unflatten(const std::vector<double> &in, std::vector<sph::Vector<dim>> &v)
    {
      v.resize(in.size() / dim);
      for (std::size_t i = 0; i < v.size(); ++i)
        for (unsigned int d = 0; d < dim; ++d)
          v[i][d] = in[dim * i + d];
    }
    template <int dim>
    void unflatten(const std::vector<double> &in, std::vector<sph::Matrix<dim>> &v)
    {
      v.resize(in.size() / (dim * dim));
      for (std::size_t i = 0; i < v.size(); ++i)
        for (unsigned int a = 0; a < dim; ++a)
          for (unsigned int b = 0; b < dim; ++b)
            v[i][a][b] = in[dim * dim * i + dim * a + b];
    }
    void unflatten(const std::vector<double> &in, std::vector<materials::Deviator> &v)
    {
      v.resize(in.size() / 4);
      for (std::size_t i = 0; i < v.size(); ++i)
        v[i] = {in[4 * i], in[4 * i + 1], in[4 * i + 2], in[4 * i + 3]};
    }
    template <int dim>
    std::vector<double> to_vector(const sph::Vector<dim> &x)
    {
      return std::vector<double>(x.begin_raw(), x.end_raw());
    }
    template <int dim>
    sph::Vector<dim> from_vector(const std::vector<double> &v)
    {
      sph::Vector<dim> x;
      for (unsigned int d = 0; d < dim && d < v.size(); ++d)
        x[d] = v[d];
      return x;
    }

  } // namespace

  bool checkpoint_abort_requested(const unsigned int checkpoint_number)
  {
    const char *value = std::getenv("SPHFEM_TEST_ABORT_IN_CHECKPOINT");
    return value && std::atoi(value) == static_cast<int>(checkpoint_number);
  }

  template <int dim>
  void write_particle_state(H5::Group &                                     h5,
                            const sph::ParticleData<dim> &                  p,
                            const typename sph::KickDriftKick<dim>::State & integrator,
                            const unsigned int                              checkpoint_number)
  {
    h5.set_attribute("integrator_steps", integrator.n_steps);
    h5.write_dataset("wall_impulse", to_vector<dim>(integrator.wall_impulse));
    h5.write_dataset("axis_impulse", to_vector<dim>(integrator.axis_impulse));
    auto g = h5.create_group("particles");
    g.set_attribute("n_real", p.n_real);
    g.write_dataset("position", flatten<dim>(p.position));
    g.write_dataset("velocity", flatten<dim>(p.velocity));
    g.write_dataset("density", p.density);
    g.write_dataset("internal_energy", p.internal_energy);
    g.write_dataset("deviator", flatten(p.deviator));
    g.write_dataset("plastic_strain", p.plastic_strain);
    g.write_dataset("temperature", p.temperature);
    g.write_dataset("damage", p.damage);
    g.write_dataset("failed", std::vector<unsigned int>(p.failed.begin(), p.failed.end()));
    g.write_dataset("mass", p.mass);
    g.write_dataset("material", p.material);
    g.write_dataset("body", p.body);
    g.write_dataset("id", p.id);
    g.write_dataset("smoothing_length", p.smoothing_length);
    g.write_dataset("pressure", p.pressure);
    g.write_dataset("sound_speed", p.sound_speed);
    g.write_dataset("volume", p.volume);
    if (checkpoint_abort_requested(checkpoint_number))
      std::abort(); // half-way through the writing: the test's killed writer

    const auto &r  = integrator.rates;
    auto        rg = h5.create_group("rates");
    rg.write_dataset("force", flatten<dim>(r.force));
    rg.write_dataset("work", r.work);
    rg.write_dataset("density_rate", r.density_rate);
    rg.write_dataset("energy_rate", r.energy_rate);
    put(rg, "velocity_gradient", flatten<dim>(r.velocity_gradient));
    put(rg, "hoop_strain_rate", r.hoop_strain_rate);
    rg.write_dataset("wall_force", to_vector<dim>(r.wall_force));
    rg.write_dataset("axis_force", to_vector<dim>(r.axis_force));
  }

  template <int dim>
  void read_particle_state(H5::Group &                               h5,
                           const std::string &                       file,
                           sph::ParticleData<dim> &                  p,
                           typename sph::KickDriftKick<dim>::State & integrator)
  {
    integrator.n_steps = h5.get_attribute<unsigned int>("integrator_steps");
    integrator.wall_impulse =
      from_vector<dim>(h5.open_dataset("wall_impulse").read<std::vector<double>>());
    integrator.axis_impulse =
      from_vector<dim>(h5.open_dataset("axis_impulse").read<std::vector<double>>());
    const auto g = h5.open_group("particles");
    unflatten<dim>(g.open_dataset("position").read<std::vector<double>>(), p.position);
    unflatten<dim>(g.open_dataset("velocity").read<std::vector<double>>(), p.velocity);
    p.density         = g.open_dataset("density").read<std::vector<double>>();
    p.internal_energy = g.open_dataset("internal_energy").read<std::vector<double>>();
    unflatten(g.open_dataset("deviator").read<std::vector<double>>(), p.deviator);
    p.plastic_strain   = g.open_dataset("plastic_strain").read<std::vector<double>>();
    p.temperature      = g.open_dataset("temperature").read<std::vector<double>>();
    p.damage           = g.open_dataset("damage").read<std::vector<double>>();
    const auto failed  = g.open_dataset("failed").read<std::vector<unsigned int>>();
    p.failed.assign(failed.begin(), failed.end());
    p.mass             = g.open_dataset("mass").read<std::vector<double>>();
    p.material         = g.open_dataset("material").read<std::vector<unsigned int>>();
    p.body             = g.open_dataset("body").read<std::vector<unsigned int>>();
    p.id               = g.open_dataset("id").read<std::vector<unsigned int>>();
    p.smoothing_length = g.open_dataset("smoothing_length").read<std::vector<double>>();
    p.pressure         = g.open_dataset("pressure").read<std::vector<double>>();
    p.sound_speed      = g.open_dataset("sound_speed").read<std::vector<double>>();
    p.volume           = g.open_dataset("volume").read<std::vector<double>>();
    p.n_real           = g.get_attribute<unsigned int>("n_real");

    auto &r  = integrator.rates;
    auto  rg = h5.open_group("rates");
    unflatten<dim>(rg.open_dataset("force").read<std::vector<double>>(), r.force);
    r.work         = rg.open_dataset("work").read<std::vector<double>>();
    r.density_rate = rg.open_dataset("density_rate").read<std::vector<double>>();
    r.energy_rate  = rg.open_dataset("energy_rate").read<std::vector<double>>();
    unflatten<dim>(get<double>(rg, "velocity_gradient"), r.velocity_gradient);
    r.hoop_strain_rate = get<double>(rg, "hoop_strain_rate");
    r.wall_force = from_vector<dim>(rg.open_dataset("wall_force").read<std::vector<double>>());
    r.axis_force = from_vector<dim>(rg.open_dataset("axis_force").read<std::vector<double>>());
    if (p.position.size() != p.n_real || p.density.size() != p.n_real || r.force.size() != p.n_real)
      throw std::runtime_error(file + ": inconsistent array sizes");
  }

  std::string checkpoint_format(const std::string &file)
  {
    // The C interface first: deal.II's wrapper does not stop at a file that is not HDF5.
    if (!std::filesystem::exists(file) || H5Fis_hdf5(file.c_str()) <= 0)
      return "";
    const hid_t id = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (id < 0)
      return "";
    const bool has_format = H5Aexists(id, "format") > 0;
    H5Fclose(id);
    if (!has_format)
      return "";
    H5::File h5(file, H5::File::FileAccessMode::open);
    return h5.get_attribute<std::string>("format");
  }

  template <int dim>
  void write_checkpoint(const std::string &file, const Checkpoint<dim> &c)
  {
    const std::string tmp = file + ".tmp";
    {
      H5::File  h5(tmp, H5::File::FileAccessMode::create);
      const auto &run = c.run;
      h5.set_attribute("format", std::string("sphfem SPH checkpoint 1"));
      h5.set_attribute("dimension", static_cast<unsigned int>(dim));
      h5.set_attribute("time", run.time);
      h5.set_attribute("n_steps", run.n_steps);
      h5.set_attribute("next_snapshot", run.next_snapshot);
      h5.set_attribute("n_pictures_done", run.n_pictures_done);
      h5.set_attribute("n_checkpoints", run.n_checkpoints);
      h5.set_attribute("next_checkpoint", run.next_checkpoint);
      h5.set_attribute("initial_mass", run.initial_mass);
      h5.set_attribute("initial_energy", run.initial_energy);
      h5.set_attribute("initial_momentum_scale", run.initial_momentum_scale);
      h5.set_attribute("used_parameters", c.used_parameters);
      h5.write_dataset("initial_momentum", to_vector<dim>(run.initial_momentum));
      put(h5, "snapshot_times", run.snapshot_times);
      write_particle_state<dim>(h5, c.particles, c.integrator, run.n_checkpoints - 1);
    }
    std::filesystem::rename(tmp, file);
  }

  unsigned int checkpoint_dimension(const std::string &file)
  {
    if (checkpoint_format(file).rfind("sphfem SPH checkpoint", 0) != 0)
      return 0;
    H5::File h5(file, H5::File::FileAccessMode::open);
    return h5.get_attribute<unsigned int>("dimension");
  }

  template <int dim>
  Checkpoint<dim> read_checkpoint(const std::string &file)
  {
    if (checkpoint_dimension(file) != dim)
      throw std::runtime_error(file + ": not a " + std::to_string(dim) +
                               "D sphfem SPH checkpoint (or unreadable)");
    Checkpoint<dim> c;
    H5::File        h5(file, H5::File::FileAccessMode::open);
    auto &          run = c.run;
    run.time            = h5.get_attribute<double>("time");
    run.n_steps         = h5.get_attribute<unsigned int>("n_steps");
    run.next_snapshot   = h5.get_attribute<double>("next_snapshot");
    run.n_pictures_done = h5.get_attribute<unsigned int>("n_pictures_done");
    run.n_checkpoints   = h5.get_attribute<unsigned int>("n_checkpoints");
    run.next_checkpoint = h5.get_attribute<double>("next_checkpoint");
    run.initial_mass    = h5.get_attribute<double>("initial_mass");
    run.initial_energy  = h5.get_attribute<double>("initial_energy");
    run.initial_momentum_scale = h5.get_attribute<double>("initial_momentum_scale");
    run.initial_momentum = from_vector<dim>(h5.open_dataset("initial_momentum").read<std::vector<double>>());
    run.snapshot_times   = get<double>(h5, "snapshot_times");
    c.used_parameters    = h5.get_attribute<std::string>("used_parameters");
    read_particle_state<dim>(h5, file, c.particles, c.integrator);
    return c;
  }

  template <int dim>
  void add_to_checksum(base::Checksum &hash, const sph::ParticleData<dim> &p)
  {
    std::vector<unsigned int> order(p.n_real);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](unsigned int a, unsigned int b) { return p.id[a] < p.id[b]; });
    for (const unsigned int i : order)
      {
        for (unsigned int d = 0; d < dim; ++d)
          {
            hash.add(p.position[i][d]);
            hash.add(p.velocity[i][d]);
          }
        for (const double x : {p.density[i], p.internal_energy[i], p.deviator[i].xx, p.deviator[i].yy,
                               p.deviator[i].zz, p.deviator[i].xy, p.plastic_strain[i],
                               p.temperature[i], p.damage[i], double(p.failed[i])})
          hash.add(x);
      }
  }

  template <int dim>
  std::string state_checksum(const sph::ParticleData<dim> &p)
  {
    base::Checksum hash;
    add_to_checksum(hash, p);
    return hash.hex();
  }

  std::string scene_difference(const std::string &a, const std::string &b)
  {
    // The lines that matter: outside 'subsection Output', not End time or Max steps.
    auto relevant = [](const std::string &text) {
      std::vector<std::string> out;
      std::istringstream       in(text);
      std::string              line;
      unsigned int             depth = 0, output_depth = 0;
      while (std::getline(in, line))
        {
          const auto first = line.find_first_not_of(" \t");
          if (first == std::string::npos || line[first] == '#')
            continue;
          const std::string t = line.substr(first);
          if (t.rfind("subsection ", 0) == 0)
            {
              ++depth;
              if (output_depth == 0 && depth == 1 && t.find("Output") != std::string::npos)
                output_depth = depth;
              continue;
            }
          if (t == "end")
            {
              if (output_depth == depth)
                output_depth = 0;
              --depth;
              continue;
            }
          if (output_depth > 0 || t.find("End time") != std::string::npos ||
              t.find("Max steps") != std::string::npos)
            continue;
          out.push_back(t);
        }
      return out;
    };
    const auto ra = relevant(a), rb = relevant(b);
    for (std::size_t k = 0; k < std::max(ra.size(), rb.size()); ++k)
      if (k >= ra.size() || k >= rb.size() || ra[k] != rb[k])
        return k < rb.size() ? rb[k] : ra[k];
    return "";
  }

  template void write_checkpoint<1>(const std::string &, const Checkpoint<1> &);
  template void write_checkpoint<2>(const std::string &, const Checkpoint<2> &);
  template void write_checkpoint<3>(const std::string &, const Checkpoint<3> &);
  template Checkpoint<1> read_checkpoint<1>(const std::string &);
  template Checkpoint<2> read_checkpoint<2>(const std::string &);
  template Checkpoint<3> read_checkpoint<3>(const std::string &);
  template void write_particle_state<2>(H5::Group &, const sph::ParticleData<2> &,
                                        const sph::KickDriftKick<2>::State &, unsigned int);
  template void read_particle_state<2>(H5::Group &, const std::string &, sph::ParticleData<2> &,
                                       sph::KickDriftKick<2>::State &);
  template void add_to_checksum<2>(base::Checksum &, const sph::ParticleData<2> &);
  template std::string state_checksum<1>(const sph::ParticleData<1> &);
  template std::string state_checksum<2>(const sph::ParticleData<2> &);
  template std::string state_checksum<3>(const sph::ParticleData<3> &);
} // namespace sphfem::app
