#include <base/output.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace sphfem::base
{
  void write_file_atomically(const std::string &path, const std::string &text)
  {
    const std::string tmp = path + ".tmp";
    errno                 = 0;
    bool written          = false;
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out << text;
      out.close();
      written = static_cast<bool>(out);
    }
    std::error_code error;
    if (written)
      std::filesystem::rename(tmp, path, error);
    if (!written || error)
      {
        const std::string reason = !written ? (errno != 0 ? std::strerror(errno) : "write failed") :
                                              error.message();
        std::filesystem::remove(tmp, error);
        throw OutputError("cannot write " + path + " (" + reason + ")");
      }
  }

  namespace
  {
    std::string json_string(const std::string &s)
    {
      std::string out = "\"";
      for (const char ch : s)
        {
          if (ch == '"' || ch == '\\')
            out += '\\';
          if (ch == '\n')
            {
              out += "\\n";
              continue;
            }
          out += ch;
        }
      return out + "\"";
    }
  } // namespace

  void Summary::set_compared(const std::string &key, const double value, const double exact)
  {
    set(key, value);
    set(key + "_exact", exact);
    set(key + "_error", std::abs(value - exact) / std::abs(exact));
  }

  void Summary::set(const std::string &key, const double value)
  {
    std::ostringstream s;
    if (std::isfinite(value))
      s << std::setprecision(std::numeric_limits<double>::max_digits10) << value;
    else
      s << "null";
    for (auto &item : items)
      if (item.first == key)
        {
          item.second = s.str();
          return;
        }
    items.emplace_back(key, s.str());
  }

  void Summary::set(const std::string &key, const std::string &value)
  {
    for (auto &item : items)
      if (item.first == key)
        {
          item.second = json_string(value);
          return;
        }
    items.emplace_back(key, json_string(value));
  }

  bool Summary::has(const std::string &key) const
  {
    for (const auto &item : items)
      if (item.first == key)
        return true;
    return false;
  }

  double Summary::number(const std::string &key) const
  {
    for (const auto &item : items)
      if (item.first == key)
        return item.second == "null" ? std::nan("") : std::stod(item.second);
    throw std::out_of_range("summary has no entry " + key);
  }

  std::string Summary::to_json() const
  {
    std::string out = "{\n";
    for (unsigned int k = 0; k < items.size(); ++k)
      out += "  " + json_string(items[k].first) + ": " + items[k].second +
             (k + 1 < items.size() ? ",\n" : "\n");
    return out + "}\n";
  }

  std::string vtu_points(const std::vector<double> &xyz, const std::vector<PointField> &fields)
  {
    const std::size_t  n = xyz.size() / 3;
    std::ostringstream s;
    s << std::setprecision(10);
    s << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n
      << "\">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << xyz[3 * i] << ' ' << xyz[3 * i + 1] << ' ' << xyz[3 * i + 2] << '\n';
    s << "</DataArray>\n</Points>\n<Cells>\n"
      << "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << i << '\n';
    s << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << i + 1 << '\n';
    s << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
      s << "1\n";
    s << "</DataArray>\n</Cells>\n<PointData>\n";
    for (const auto &f : fields)
      {
        s << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\""
          << f.n_components << "\" format=\"ascii\">\n";
        for (std::size_t k = 0; k < f.values.size(); ++k)
          s << f.values[k] << ((k + 1) % f.n_components == 0 ? '\n' : ' ');
        s << "</DataArray>\n";
      }
    s << "</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    return s.str();
  }

  SnapshotSeries::SnapshotSeries(const std::string &directory, const std::string &base_name)
    : directory(directory)
    , base_name(base_name)
  {}

  std::vector<double> SnapshotSeries::times() const
  {
    std::vector<double> t;
    for (const auto &e : entries)
      t.push_back(e.first);
    return t;
  }

  void SnapshotSeries::resume(const std::vector<double> &times)
  {
    entries.clear();
    for (unsigned int k = 0; k < times.size(); ++k)
      {
        std::ostringstream file;
        file << base_name << "_" << std::setw(5) << std::setfill('0') << k << ".vtu";
        entries.emplace_back(times[k], file.str());
      }
  }

  void SnapshotSeries::register_state(StateRegistry &registry, const std::string &name)
  {
    registry.add<std::vector<double>>(
      name, [this]() { return times(); }, [this](const std::vector<double> &t) { resume(t); });
  }

  std::string SnapshotSeries::write(const double t, const std::string &vtu_text)
  {
    std::ostringstream file;
    file << base_name << "_" << std::setw(5) << std::setfill('0') << entries.size() << ".vtu";
    write_file_atomically(directory + "/" + file.str(), vtu_text);
    entries.emplace_back(t, file.str());

    std::vector<CollectionEntry> collection;
    for (const auto &[time, name] : entries)
      collection.push_back({time, 0, name});
    write_collection(directory + "/" + base_name + ".pvd", collection);
    return file.str();
  }

  void write_collection(const std::string &path, const std::vector<CollectionEntry> &entries)
  {
    std::ostringstream pvd;
    pvd << std::setprecision(12) << "<?xml version=\"1.0\"?>\n"
        << "<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
    for (const auto &e : entries)
      pvd << "  <DataSet timestep=\"" << e.time << "\" part=\"" << e.part << "\" file=\"" << e.file
          << "\"/>\n";
    pvd << "</Collection>\n</VTKFile>\n";
    write_file_atomically(path, pvd.str());
  }

  std::string git_revision()
  {
#ifdef SPHFEM_SOURCE_DIR
    const std::string command = "git -C \"" SPHFEM_SOURCE_DIR "\" rev-parse HEAD 2>/dev/null";
    std::string       revision;
    if (FILE *pipe = popen(command.c_str(), "r"))
      {
        char buffer[128];
        while (fgets(buffer, sizeof(buffer), pipe))
          revision += buffer;
        pclose(pipe);
      }
    while (!revision.empty() && (revision.back() == '\n' || revision.back() == ' '))
      revision.pop_back();
    if (revision.empty())
      return "unknown";
    const std::string status = "git -C \"" SPHFEM_SOURCE_DIR
                               "\" status --porcelain --untracked-files=no 2>/dev/null";
    if (FILE *pipe = popen(status.c_str(), "r"))
      {
        char buffer[16];
        const bool dirty = fgets(buffer, sizeof(buffer), pipe) != nullptr;
        pclose(pipe);
        if (dirty)
          revision += "-dirty";
      }
    return revision;
#else
    return "unknown";
#endif
  }
} // namespace sphfem::base
