#include <app/fem_checkpoint.h>
#include <base/scene.h>

#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace sphfem::app
{
  namespace H5 = dealii::HDF5;

  void LoopState::add(const std::string &name, double &x)
  {
    scalars.emplace_back(name, &x);
  }
  void LoopState::add(const std::string &name, unsigned int &x)
  {
    counters.emplace_back(name, &x);
  }
  void LoopState::add(const std::string &name, std::vector<double> &x)
  {
    series.emplace_back(name, &x);
  }
  void LoopState::add(const std::string &name, std::vector<std::string> &x)
  {
    names.emplace_back(name, &x);
  }

  void LoopState::write(H5::Group &group) const
  {
    for (const auto &[name, x] : scalars)
      group.set_attribute(name, *x);
    for (const auto &[name, x] : counters)
      group.set_attribute(name, *x);
    for (const auto &[name, x] : series)
      put(group, name, *x);
    for (const auto &[name, x] : names)
      {
        std::string joined;
        for (const auto &n : *x)
          joined += n + "\n";
        group.set_attribute(name, joined);
      }
  }

  void LoopState::read(H5::Group &group)
  {
    for (auto &[name, x] : scalars)
      *x = group.get_attribute<double>(name);
    for (auto &[name, x] : counters)
      *x = group.get_attribute<unsigned int>(name);
    for (auto &[name, x] : series)
      *x = get<double>(group, name);
    for (auto &[name, x] : names)
      {
        x->clear();
        std::istringstream in(group.get_attribute<std::string>(name));
        std::string        line;
        while (std::getline(in, line))
          x->push_back(line);
      }
  }

  void write_solver_checkpoint(const std::string &file, const SolverCheckpoint &c,
                               const unsigned int checkpoint_number)
  {
    const std::string tmp = file + ".tmp";
    {
      H5::File h5(tmp, H5::File::FileAccessMode::create);
      h5.set_attribute("format", c.format);
      h5.set_attribute("used_parameters", c.used_parameters);
      c.loop->write(h5);
      if (c.particles)
        write_particle_state<2>(h5, *c.particles, *c.integrator, checkpoint_number);
      else if (checkpoint_abort_requested(checkpoint_number))
        std::abort(); // half-way through the writing: the test's killed writer
      const auto &s = *c.fem;
      auto        g = h5.create_group("fem");
      g.set_attribute("n_ranks", s.n_ranks);
      g.set_attribute("n_steps", s.n_steps);
      put(g, "displacement", s.displacement);
      put(g, "velocity", s.velocity);
      put(g, "previous_velocity", s.previous_velocity);
      put(g, "point_force", s.point_force);
      put(g, "accounts", s.accounts);
      put(g, "snapshot_times", s.snapshot_times);
      std::string files;
      for (const auto &f : s.snapshot_files)
        files += f + "\n";
      g.set_attribute("snapshot_files", files);
    }
    std::filesystem::rename(tmp, file);
  }

  void read_solver_checkpoint(const std::string &file, SolverCheckpoint &c)
  {
    const std::string format = checkpoint_format(file);
    if (format != c.format)
      throw std::runtime_error(file + ": not a '" + c.format + "' file" +
                               (format.empty() ? " (or unreadable)" : " (it is a '" + format + "')"));
    try
      {
        H5::File h5(file, H5::File::FileAccessMode::open);
        c.used_parameters = h5.get_attribute<std::string>("used_parameters");
        c.loop->read(h5);
        if (c.particles)
          read_particle_state<2>(h5, file, *c.particles, *c.integrator);
        auto  g = h5.open_group("fem");
        auto &s = *c.fem;
        s.n_ranks           = g.get_attribute<unsigned int>("n_ranks");
        s.n_steps           = g.get_attribute<unsigned int>("n_steps");
        s.displacement      = get<double>(g, "displacement");
        s.velocity          = get<double>(g, "velocity");
        s.previous_velocity = get<double>(g, "previous_velocity");
        s.point_force       = get<double>(g, "point_force");
        s.accounts          = get<double>(g, "accounts");
        s.snapshot_times    = get<double>(g, "snapshot_times");
        s.snapshot_files.clear();
        std::istringstream in(g.get_attribute<std::string>("snapshot_files"));
        std::string        line;
        while (std::getline(in, line))
          s.snapshot_files.push_back(line);
      }
    catch (const std::runtime_error &)
      {
        throw;
      }
    catch (const std::exception &e)
      {
        throw std::runtime_error(file + ": unreadable checkpoint (" + e.what() + ")");
      }
  }

  void continue_from(const std::string &file, const std::string &used_parameters,
                     SolverCheckpoint &checkpoint, fem::ExplicitElastodynamics &fem)
  {
    try
      {
        read_solver_checkpoint(file, checkpoint);
      }
    catch (const std::runtime_error &e)
      {
        throw base::InputError(e.what()); // names the file
      }
    const std::string difference = scene_difference(checkpoint.used_parameters, used_parameters);
    if (!difference.empty())
      throw base::InputError(file + ": the checkpoint was written for another scene (first "
                             "difference: '" + difference + "')");
    try
      {
        fem.restore(*checkpoint.fem);
      }
    catch (const std::runtime_error &e)
      {
        throw base::InputError(file + ": " + e.what());
      }
  }

  void add_to_checksum(base::Checksum &hash, const fem::ExplicitElastodynamics::State &s)
  {
    hash.add(s.displacement);
    hash.add(s.velocity);
    hash.add(s.previous_velocity);
  }
} // namespace sphfem::app
