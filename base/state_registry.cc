#include <base/state_registry.h>

#include <map>
#include <sstream>
#include <stdexcept>

namespace sphfem::base
{
  namespace
  {
    /// An HDF5 identifier, closed with its own close function when it goes out of scope.
    class Id
    {
    public:
      Id(const hid_t id, herr_t (*close)(hid_t))
        : id(id)
        , close(close)
      {}
      ~Id()
      {
        if (id >= 0)
          close(id);
      }
      Id(const Id &) = delete;
      Id &operator=(const Id &) = delete;
      operator hid_t() const
      {
        return id;
      }
      bool valid() const
      {
        return id >= 0;
      }

    private:
      hid_t id;
      herr_t (*close)(hid_t);
    };

    [[noreturn]] void fail(const std::string &path, const std::string &what)
    {
      throw std::runtime_error("entry '" + path + "': " + what);
    }

    /// The group that holds `path`'s last component (created if `create`), and that component.
    /// An invalid Id if a group on the way does not exist (and is not to be created).
    std::pair<hid_t, std::string> parent_of(const Hdf5File &file, const std::string &path,
                                            const bool create)
    {
      hid_t       group = H5Gopen2(file.id(), "/", H5P_DEFAULT);
      std::size_t begin = 0;
      for (std::size_t slash; (slash = path.find('/', begin)) != std::string::npos; begin = slash + 1)
        {
          const std::string name = path.substr(begin, slash - begin);
          hid_t             next = -1;
          if (H5Lexists(group, name.c_str(), H5P_DEFAULT) > 0)
            next = H5Gopen2(group, name.c_str(), H5P_DEFAULT);
          else if (create)
            next = H5Gcreate2(group, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
          H5Gclose(group);
          if (next < 0)
            return {-1, ""};
          group = next;
        }
      return {group, path.substr(begin)};
    }

    template <typename T>
    void write_attribute(const Hdf5File &file, const std::string &path, const hid_t type, const T &value)
    {
      const auto [g, leaf] = parent_of(file, path, true);
      const Id   group(g, H5Gclose);
      const Id   space(H5Screate(H5S_SCALAR), H5Sclose);
      const Id   attribute(group.valid() ? H5Acreate2(group, leaf.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT) : -1,
                           H5Aclose);
      if (!attribute.valid() || H5Awrite(attribute, type, &value) < 0)
        fail(path, "cannot be written");
    }

    template <typename T>
    void read_attribute(const Hdf5File &file, const std::string &path, const hid_t type, T &value)
    {
      const auto [g, leaf] = parent_of(file, path, false);
      const Id   group(g, H5Gclose);
      if (group.valid() && H5Aexists(group, leaf.c_str()) <= 0 &&
          H5Lexists(group, leaf.c_str(), H5P_DEFAULT) > 0)
        fail(path, "not a number");
      if (!group.valid() || H5Aexists(group, leaf.c_str()) <= 0)
        fail(path, "missing");
      const Id attribute(H5Aopen(group, leaf.c_str(), H5P_DEFAULT), H5Aclose);
      const Id space(attribute.valid() ? H5Aget_space(attribute) : -1, H5Sclose);
      if (!space.valid() || H5Sget_simple_extent_npoints(space) != 1 || H5Aread(attribute, type, &value) < 0)
        fail(path, "not a number");
    }

    template <typename T>
    void write_array(const Hdf5File &file, const std::string &path, const hid_t type, const std::vector<T> &data)
    {
      const auto    [g, leaf] = parent_of(file, path, true);
      const Id      group(g, H5Gclose);
      const hsize_t n = data.size();
      const Id      space(H5Screate_simple(1, &n, nullptr), H5Sclose);
      const Id dataset(group.valid() ? H5Dcreate2(group, leaf.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT) :
                                       -1,
                       H5Dclose);
      if (!dataset.valid() || (n > 0 && H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0))
        fail(path, "cannot be written");
    }

    template <typename T>
    void read_array(const Hdf5File &file, const std::string &path, const hid_t type, std::vector<T> &data)
    {
      const auto [g, leaf] = parent_of(file, path, false);
      const Id   group(g, H5Gclose);
      if (group.valid() && H5Lexists(group, leaf.c_str(), H5P_DEFAULT) <= 0 &&
          H5Aexists(group, leaf.c_str()) > 0)
        fail(path, "not an array");
      if (!group.valid() || H5Lexists(group, leaf.c_str(), H5P_DEFAULT) <= 0)
        fail(path, "missing");
      const Id dataset(H5Dopen2(group, leaf.c_str(), H5P_DEFAULT), H5Dclose);
      const Id space(dataset.valid() ? H5Dget_space(dataset) : -1, H5Sclose);
      if (!space.valid() || H5Sget_simple_extent_ndims(space) != 1)
        fail(path, "not an array");
      data.resize(H5Sget_simple_extent_npoints(space));
      if (!data.empty() && H5Dread(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
        fail(path, "unreadable");
    }
  } // namespace

  Hdf5File::Hdf5File(const std::string &name, const Mode mode)
  {
    // The checks are ours: no error stacks printed by HDF5 itself.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    file = mode == Mode::create ? H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT) :
                                  H5Fopen(name.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0)
      throw std::runtime_error(name + ": cannot " + (mode == Mode::create ? "create" : "open") +
                               " the HDF5 file");
  }

  Hdf5File::~Hdf5File()
  {
    if (file >= 0)
      H5Fclose(file);
  }

  void Hdf5File::close()
  {
    // HDF5 writes its metadata and the last of the data here: a full disk shows now.
    const herr_t flushed = H5Fflush(file, H5F_SCOPE_LOCAL);
    const herr_t closed  = H5Fclose(file);
    file                 = -1;
    if (flushed < 0 || closed < 0)
      throw std::runtime_error("the HDF5 file could not be flushed and closed (disk full?)");
  }

  bool Hdf5File::has(const std::string &path) const
  {
    const auto [g, leaf] = parent_of(*this, path, false);
    const Id   group(g, H5Gclose);
    return group.valid() &&
           (H5Aexists(group, leaf.c_str()) > 0 || H5Lexists(group, leaf.c_str(), H5P_DEFAULT) > 0);
  }

  void store(const Hdf5File &f, const std::string &path, const double v)
  {
    write_attribute(f, path, H5T_NATIVE_DOUBLE, v);
  }
  void store(const Hdf5File &f, const std::string &path, const unsigned int v)
  {
    write_attribute(f, path, H5T_NATIVE_UINT, v);
  }
  void store(const Hdf5File &f, const std::string &path, const std::string &v)
  {
    write_array(f, path, H5T_NATIVE_CHAR, std::vector<char>(v.begin(), v.end()));
  }
  void store(const Hdf5File &f, const std::string &path, const std::vector<double> &v)
  {
    write_array(f, path, H5T_NATIVE_DOUBLE, v);
  }
  void store(const Hdf5File &f, const std::string &path, const std::vector<unsigned int> &v)
  {
    write_array(f, path, H5T_NATIVE_UINT, v);
  }
  void store(const Hdf5File &f, const std::string &path, const std::vector<std::string> &v)
  {
    std::string joined;
    for (const auto &s : v)
      joined += s + "\n";
    store(f, path, joined);
  }

  void load(const Hdf5File &f, const std::string &path, double &v)
  {
    read_attribute(f, path, H5T_NATIVE_DOUBLE, v);
  }
  void load(const Hdf5File &f, const std::string &path, unsigned int &v)
  {
    read_attribute(f, path, H5T_NATIVE_UINT, v);
  }
  void load(const Hdf5File &f, const std::string &path, std::string &v)
  {
    std::vector<char> chars;
    read_array(f, path, H5T_NATIVE_CHAR, chars);
    v.assign(chars.begin(), chars.end());
  }
  void load(const Hdf5File &f, const std::string &path, std::vector<double> &v)
  {
    read_array(f, path, H5T_NATIVE_DOUBLE, v);
  }
  void load(const Hdf5File &f, const std::string &path, std::vector<unsigned int> &v)
  {
    read_array(f, path, H5T_NATIVE_UINT, v);
  }
  void load(const Hdf5File &f, const std::string &path, std::vector<std::string> &v)
  {
    std::string joined;
    load(f, path, joined);
    v.clear();
    std::istringstream in(joined);
    for (std::string line; std::getline(in, line);)
      v.push_back(line);
  }

  void StateRegistry::before_writing(std::function<void()> hook)
  {
    write_hooks.push_back(std::move(hook));
  }

  void StateRegistry::after_reading(std::function<void()> hook)
  {
    read_hooks.push_back(std::move(hook));
  }

  void StateRegistry::prepare_writing() const
  {
    for (const auto &hook : write_hooks)
      hook();
  }

  void add_to_checksum(Checksum &checksum, const double value)
  {
    checksum.add(value);
  }

  void add_to_checksum(Checksum &checksum, const unsigned int value)
  {
    checksum.add_bytes(&value, sizeof(value));
  }

  void add_to_checksum(Checksum &checksum, const std::string &value)
  {
    const std::uint64_t n = value.size();
    checksum.add_bytes(&n, sizeof(n));
    checksum.add_bytes(value.data(), value.size());
  }

  void add_to_checksum(Checksum &checksum, const std::vector<double> &value)
  {
    const std::uint64_t n = value.size();
    checksum.add_bytes(&n, sizeof(n));
    checksum.add_bytes(value.data(), value.size() * sizeof(double));
  }

  void add_to_checksum(Checksum &checksum, const std::vector<unsigned int> &value)
  {
    const std::uint64_t n = value.size();
    checksum.add_bytes(&n, sizeof(n));
    checksum.add_bytes(value.data(), value.size() * sizeof(unsigned int));
  }

  void add_to_checksum(Checksum &checksum, const std::vector<std::string> &value)
  {
    const std::uint64_t n = value.size();
    checksum.add_bytes(&n, sizeof(n));
    for (const auto &s : value)
      add_to_checksum(checksum, s);
  }

  void StateRegistry::write(const Hdf5File &file) const
  {
    std::vector<std::string> checksums;
    for (const auto &e : entries)
      {
        Checksum checksum;
        e.write(file, checksum);
        checksums.push_back(e.name + " " + checksum.hex());
      }
    store(file, "checksums", checksums);
  }

  void StateRegistry::read(const Hdf5File &file) const
  {
    if (!file.has("checksums"))
      throw std::runtime_error("it has no checksums (written by another version of sphfem?)");
    std::vector<std::string> lines;
    load(file, "checksums", lines);
    std::map<std::string, std::string> written;
    for (const auto &line : lines)
      {
        const auto space = line.rfind(' ');
        if (space != std::string::npos)
          written[line.substr(0, space)] = line.substr(space + 1);
      }
    std::vector<std::function<void()>> hand_over;
    for (const auto &e : entries)
      {
        Checksum checksum;
        hand_over.push_back(e.read(file, checksum));
        const auto w = written.find(e.name);
        if (w == written.end())
          fail(e.name, "no checksum was written for it");
        if (w->second != checksum.hex())
          fail(e.name, "the data do not match their checksum (" + checksum.hex() + ", written " +
                         w->second + "): the file is damaged");
      }
    for (const auto &h : hand_over)
      h();
  }

  void StateRegistry::finish_reading() const
  {
    for (const auto &hook : read_hooks)
      hook();
  }
} // namespace sphfem::base
