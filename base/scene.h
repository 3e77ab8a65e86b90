#pragma once
/**
 * @file base/scene.h
 * Scene files: deal.II ParameterHandler `.prm` syntax, read statement by statement so that every
 * error names the file, the line and the entry: `FILE:LINE: Subsection/entry: reason`.
 *
 * Two kinds of subsection exist. Fixed ones are declared up front. "Collections" (`Materials`,
 * `Bodies`) hold subsections whose names the scene chooses; SceneFile::subsections_of() lists
 * them so that the program can declare one set of entries per name before the values are set.
 *
 * ParameterRegistry wraps ParameterHandler::add_parameter(): it binds each entry to a variable and
 * remembers its pattern and whether it is mandatory, for the checks and the messages.
 */
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/patterns.h>

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphfem::base
{
  /// A user error in the input. what() is the complete one-line message.
  class InputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  class ParameterRegistry
  {
  public:
    explicit ParameterRegistry(dealii::ParameterHandler &prm)
      : prm(prm)
    {}

    void enter_subsection(const std::string &name);
    void leave_subsection();

    /// Declares `name` in the current subsection, bound to `variable` (whose value is the default).
    template <typename T>
    void add(const std::string &          name,
             T &                          variable,
             const std::string &          documentation,
             const dealii::Patterns::PatternBase &pattern =
               *dealii::Patterns::Tools::Convert<T>::to_pattern(),
             const bool mandatory = false)
    {
      prm.add_parameter(name, variable, documentation, pattern, mandatory);
      entries[full_path(name)] = {pattern.description(dealii::Patterns::PatternBase::Text),
                                  mandatory};
    }

    struct EntryInfo
    {
      std::string pattern;
      bool        mandatory;
    };
    /// Full path "A/B/entry" -> info, for every declared entry.
    const std::map<std::string, EntryInfo> &declared() const
    {
      return entries;
    }
    bool has_subsection(const std::string &path) const;

    dealii::ParameterHandler &handler()
    {
      return prm;
    }

  private:
    std::string full_path(const std::string &name) const;

    dealii::ParameterHandler &       prm;
    std::vector<std::string>         path;
    std::map<std::string, EntryInfo> entries;
  };

  class SceneFile
  {
  public:
    /// Reads and tokenises the file; syntax errors (unbalanced subsections, a line that is not
    /// `subsection`, `end` or `set`) throw InputError.
    explicit SceneFile(const std::string &file_name);

    const std::string &file_name() const
    {
      return name;
    }
    /// The scene's name: the file name without directory and extension, with the folder's name
    /// in front for a file named after a mode (cases/plane_wave/fem.prm: plane_wave_fem).
    std::string scene_name() const;

    /// Names of the subsections directly inside `path` ("" is the top level), in file order.
    std::vector<std::string> subsections_of(const std::string &path) const;

    /**
     * Sets every entry of the file, then the command-line overrides ("A/B/entry=value"), into
     * the registry's ParameterHandler (whose actions fill the bound variables). Unknown
     * subsections or entries, values that do not match their pattern and mandatory entries left
     * unset throw InputError.
     */
    void apply(ParameterRegistry &registry, const std::vector<std::string> &overrides);

    /// "FILE:LINE" of an entry (or of its nearest enclosing subsection if it was not set there).
    std::string location(const std::string &entry_path) const;
    /// Throws InputError("FILE:LINE: entry_path: reason").
    [[noreturn]] void fail(const std::string &entry_path, const std::string &reason) const;
    /// fail() with "must be > 0 (got VALUE)" unless value > 0.
    void require_positive(const std::string &entry_path, double value) const;
    /// Whether the file (or an override) set this entry.
    bool is_set(const std::string &entry_path) const;

  private:
    struct Statement
    {
      enum Kind
      {
        subsection,
        end,
        set
      } kind;
      unsigned int line;
      std::string  path; ///< full path of the subsection or entry
      std::string  value;
    };
    void set_entry(ParameterRegistry &registry,
                   const std::string &entry_path,
                   const std::string &value,
                   const std::string &where);

    std::string                         name;
    std::vector<Statement>              statements;
    std::map<std::string, unsigned int> entry_line;      ///< entry path -> line
    std::map<std::string, unsigned int> subsection_line; ///< subsection path -> first line
    std::map<std::string, std::string>  override_origin; ///< entry path -> "--set N"
  };
} // namespace sphfem::base
