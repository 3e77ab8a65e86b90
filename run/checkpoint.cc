#include <base/output.h>
#include <base/scene.h>
#include <run/checkpoint.h>

#include <hdf5.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace sphfem::run
{
  bool checkpoint_abort_requested(const unsigned int number)
  {
    const char *value = std::getenv("SPHFEM_TEST_ABORT_IN_CHECKPOINT");
    return value && std::atoi(value) == static_cast<int>(number);
  }

  void write_checkpoint(const std::string &file, const std::string &format,
                        const std::string &used_parameters, const base::StateRegistry &registry,
                        const unsigned int number)
  {
    const std::string tmp = file + ".tmp";
    std::error_code   error;
    try
      {
        {
          base::Hdf5File h5(tmp, base::Hdf5File::Mode::create);
          base::store(h5, "format", format);
          base::store(h5, "used_parameters", used_parameters);
          registry.write(h5);
          if (checkpoint_abort_requested(number))
            std::abort(); // before the file is closed: the test's killed writer
          h5.close();
        }
        std::filesystem::rename(tmp, file);
      }
    catch (const std::exception &e)
      {
        // A full disk, a folder gone: the half-written file goes, the previous checkpoint stays.
        std::filesystem::remove(tmp, error);
        throw base::OutputError("cannot write checkpoint " + file + " (" + e.what() + ")");
      }
  }

  void read_checkpoint(const std::string &file, const std::string &format,
                       const std::string &used_parameters, const base::StateRegistry &registry)
  {
    const std::string found = checkpoint_format(file);
    if (found != format)
      throw base::InputError(file + ": not a '" + format + "' file" +
                             (found.empty() ? " (or unreadable)" : " (it is a '" + found + "')"));
    std::string difference;
    try
      {
        const base::Hdf5File h5(file, base::Hdf5File::Mode::read);
        std::string          written;
        base::load(h5, "used_parameters", written);
        difference = scene_difference(written, used_parameters);
        if (difference.empty())
          registry.read(h5);
      }
    catch (const std::exception &e)
      {
        throw base::InputError(file + ": unreadable checkpoint (" + e.what() + ")");
      }
    if (!difference.empty())
      throw base::InputError(file + ": the checkpoint was written for another scene (first "
                             "difference: '" + difference + "')");
    try
      {
        registry.finish_reading();
      }
    catch (const std::runtime_error &e)
      {
        throw base::InputError(file + ": " + e.what());
      }
  }

  std::string checkpoint_format(const std::string &file)
  {
    if (!std::filesystem::exists(file) || H5Fis_hdf5(file.c_str()) <= 0)
      return "";
    try
      {
        const base::Hdf5File h5(file, base::Hdf5File::Mode::read);
        std::string          format;
        if (h5.has("format"))
          base::load(h5, "format", format);
        return format;
      }
    catch (const std::runtime_error &)
      {
        return "";
      }
  }

  std::string scene_difference(const std::string &a, const std::string &b)
  {
    // The lines that matter: outside 'subsection Output', not End time, Max steps or Minimum step ratio.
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
              t.find("Max steps") != std::string::npos || t.find("Minimum step ratio") != std::string::npos)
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

} // namespace sphfem::run
