#pragma once
/**
 * @file base/state_registry.h
 * What a checkpoint holds, registered once by name: the run loop and every solver add their
 * state to one StateRegistry (run/solver.h), and the same list writes and reads it. A name with
 * slashes ("particles/position") goes into HDF5 groups of those names; numbers are attributes,
 * arrays and strings datasets (empty ones too).
 *
 * An entry is either a variable held by reference (written as it is, read back into it) or a
 * pair of functions (a value computed when written, handed over when read: a flattened array of
 * vectors, a series to resume). Hooks run around the entries: before writing, to gather state
 * into registered places (collective under MPI: every rank calls prepare_writing(), rank 0
 * writes), and after reading, to restore a solver from them or to refuse a state that does not
 * fit this run (std::runtime_error with the reason).
 *
 * The files go through HDF5's C interface with every return value checked: a missing entry,
 * one of another type or a damaged file throws std::runtime_error naming the entry (deal.II's
 * HDF5 wrapper checks only in debug builds and aborts when an exception passes an open file).
 * Every entry's checksum (64-bit FNV-1a over its name and bytes) is written after the entries
 * (the dataset `checksums`, "name hex" per entry) and checked when they are read back, before
 * any is handed over: a bit flipped in the data that HDF5 itself reads without complaint is
 * refused too, naming the entry.
 */
#include <base/checksum.h>

#include <hdf5.h>

#include <functional>
#include <string>
#include <vector>

namespace sphfem::base
{
  /// An HDF5 file, created (truncated) or opened read-only; closed when it goes out of scope.
  class Hdf5File
  {
  public:
    enum class Mode
    {
      create,
      read
    };
    /// Throws std::runtime_error if the file cannot be created or opened.
    Hdf5File(const std::string &name, Mode mode);
    ~Hdf5File();
    Hdf5File(const Hdf5File &) = delete;
    Hdf5File &operator=(const Hdf5File &) = delete;

    hid_t id() const
    {
      return file;
    }
    /// Flushes and closes the file now (else the destructor closes it without a check);
    /// throws std::runtime_error if the data could not be written.
    void close();
    /// Whether `path` ("group/name") is an entry of the file.
    bool has(const std::string &path) const;

  private:
    hid_t file;
  };

  class StateRegistry
  {
  public:
    /// A value computed when written (`get`) and handed over when read (`set`). T is double,
    /// unsigned int, std::string or a std::vector of double, unsigned int or std::string.
    template <typename T>
    void add(const std::string &name, std::function<T()> get, std::function<void(const T &)> set);

    /// A variable held by reference: written as it is, read back into it.
    template <typename T>
    void add(const std::string &name, T &variable)
    {
      add<T>(
        name, [&variable]() { return variable; }, [&variable](const T &v) { variable = v; });
    }

    /// Runs before the entries are written (on every rank: it may be collective).
    void before_writing(std::function<void()> hook);
    /// Runs after all entries were read (on every rank); may throw std::runtime_error.
    void after_reading(std::function<void()> hook);

    /// The before-writing hooks. Collective.
    void prepare_writing() const;
    /// Writes every entry into the file and their checksums as the dataset `checksums` (one
    /// rank).
    void write(const Hdf5File &file) const;
    /// Reads every entry from the file (every rank), checks their checksum and then hands them
    /// over; throws std::runtime_error naming the first entry that is missing or cannot be read,
    /// or saying that the data do not match their checksum.
    void read(const Hdf5File &file) const;
    /// The after-reading hooks, in the order they were added. Collective.
    void finish_reading() const;

    unsigned int size() const
    {
      return static_cast<unsigned int>(entries.size());
    }

  private:
    struct Entry
    {
      std::string name;
      /// Stores the entry and adds it to `checksum`.
      std::function<void(const Hdf5File &, Checksum &)> write;
      /// Loads the entry, adds it to `checksum` and returns what hands it over.
      std::function<std::function<void()>(const Hdf5File &, Checksum &)> read;
    };
    std::vector<Entry>                 entries;
    std::vector<std::function<void()>> write_hooks, read_hooks;
  };

  /// How each type is stored at `path` of a file: numbers as attributes, the rest as datasets.
  void store(const Hdf5File &file, const std::string &path, double value);
  void store(const Hdf5File &file, const std::string &path, unsigned int value);
  void store(const Hdf5File &file, const std::string &path, const std::string &value);
  void store(const Hdf5File &file, const std::string &path, const std::vector<double> &value);
  void store(const Hdf5File &file, const std::string &path, const std::vector<unsigned int> &value);
  void store(const Hdf5File &file, const std::string &path, const std::vector<std::string> &value);
  void load(const Hdf5File &file, const std::string &path, double &value);
  void load(const Hdf5File &file, const std::string &path, unsigned int &value);
  void load(const Hdf5File &file, const std::string &path, std::string &value);
  void load(const Hdf5File &file, const std::string &path, std::vector<double> &value);
  void load(const Hdf5File &file, const std::string &path, std::vector<unsigned int> &value);
  void load(const Hdf5File &file, const std::string &path, std::vector<std::string> &value);

  /// What each type adds to a checkpoint's checksum: its bytes (a vector's length first).
  void add_to_checksum(Checksum &checksum, double value);
  void add_to_checksum(Checksum &checksum, unsigned int value);
  void add_to_checksum(Checksum &checksum, const std::string &value);
  void add_to_checksum(Checksum &checksum, const std::vector<double> &value);
  void add_to_checksum(Checksum &checksum, const std::vector<unsigned int> &value);
  void add_to_checksum(Checksum &checksum, const std::vector<std::string> &value);

  template <typename T>
  void StateRegistry::add(const std::string &name, std::function<T()> get,
                          std::function<void(const T &)> set)
  {
    entries.push_back({name,
                       [name, get](const Hdf5File &f, Checksum &checksum) {
                         const T value = get();
                         store(f, name, value);
                         add_to_checksum(checksum, name);
                         add_to_checksum(checksum, value);
                       },
                       [name, set](const Hdf5File &f, Checksum &checksum) {
                         T value;
                         load(f, name, value);
                         add_to_checksum(checksum, name);
                         add_to_checksum(checksum, value);
                         return std::function<void()>(
                           [set, value = std::move(value)]() { set(value); });
                       }});
  }
} // namespace sphfem::base
