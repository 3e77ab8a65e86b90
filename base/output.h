#pragma once
/**
 * @file base/output.h
 * What every run writes: `summary.json` (a flat JSON object of figures), ParaView particle
 * snapshots (`.vtu` files indexed by a `.pvd`), and helpers that write a file under a temporary
 * name and rename it, so that a crash never leaves a half-written result under the real name.
 */
#include <base/state_registry.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace sphfem::base
{
  /// A file of the run could not be written (a folder that is not writable, a full disk): the
  /// command line's exit status 4, one line; what was written before stays (a checkpoint is
  /// renamed into place only once complete).
  class OutputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Writes `text` to `path` atomically (write `path.tmp`, then rename); throws OutputError
  /// naming the file and the system's reason, and leaves no `path.tmp` behind.
  void write_file_atomically(const std::string &path, const std::string &text);

  /// An ordered flat JSON object of numbers and strings.
  class Summary
  {
  public:
    void set(const std::string &key, double value);
    void set(const std::string &key, const std::string &value);
    /// A measured figure against its reference: sets `key`, `key_exact` and `key_error`
    /// = |value - exact| / |exact|.
    void set_compared(const std::string &key, double value, double exact);
    std::string to_json() const;
    bool        has(const std::string &key) const;
    double      number(const std::string &key) const;

  private:
    std::vector<std::pair<std::string, std::string>> items; ///< key, JSON-encoded value
  };

  /// Point data for a VTU snapshot: named scalar or vector (3-component) fields.
  struct PointField
  {
    std::string         name;
    unsigned int        n_components; ///< 1 or 3
    std::vector<double> values;       ///< n_points * n_components
  };

  /// Writes a VTK unstructured grid of vertices (ASCII, ParaView-readable).
  std::string vtu_points(const std::vector<double> &xyz, const std::vector<PointField> &fields);

  /// One data set of a ParaView collection: a file, its time and its part (several parts of one
  /// time form one data set, e.g. the hybrid's particles and elements).
  struct CollectionEntry
  {
    double       time;
    unsigned int part;
    std::string  file;
  };
  /// Writes the collection (.pvd) of `entries` to `path`, atomically.
  void write_collection(const std::string &path, const std::vector<CollectionEntry> &entries);

  /// A time series of snapshots: each write_* appends a file and rewrites the `.pvd` index.
  class SnapshotSeries
  {
  public:
    SnapshotSeries(const std::string &directory, const std::string &base_name);
    /// Writes `base_name_NNNNN.vtu` for time t and updates `base_name.pvd`. Returns the file name.
    std::string write(double t, const std::string &vtu_text);
    unsigned int n_written() const
    {
      return static_cast<unsigned int>(entries.size());
    }
    /// The times written so far (a checkpoint keeps them to continue the series).
    std::vector<double> times() const;
    /// Continues a series whose files for `times` exist already (after a restart).
    void resume(const std::vector<double> &times);
    /// Adds the series to a checkpoint as `name`: its times, resumed when read back.
    void register_state(StateRegistry &registry, const std::string &name);

  private:
    std::string                                 directory, base_name;
    std::vector<std::pair<double, std::string>> entries;
  };

  /// The git revision of the source tree (with "-dirty" if it has uncommitted changes), or
  /// "unknown".
  std::string git_revision();
} // namespace sphfem::base
