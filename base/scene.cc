#include <base/scene.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace sphfem::base
{
  namespace
  {
    std::string trim(const std::string &s)
    {
      const auto a = s.find_first_not_of(" \t\r\n");
      if (a == std::string::npos)
        return "";
      const auto b = s.find_last_not_of(" \t\r\n");
      return s.substr(a, b - a + 1);
    }

    std::string join(const std::string &path, const std::string &name)
    {
      return path.empty() ? name : path + "/" + name;
    }

    std::string parent_of(const std::string &path)
    {
      const auto k = path.rfind('/');
      return k == std::string::npos ? "" : path.substr(0, k);
    }
  } // namespace

  // ---------------------------------------------------------------- ParameterRegistry

  void ParameterRegistry::enter_subsection(const std::string &name)
  {
    prm.enter_subsection(name);
    path.push_back(name);
  }

  void ParameterRegistry::leave_subsection()
  {
    prm.leave_subsection();
    path.pop_back();
  }

  std::string ParameterRegistry::full_path(const std::string &name) const
  {
    std::string p;
    for (const auto &s : path)
      p = join(p, s);
    return join(p, name);
  }

  bool ParameterRegistry::has_subsection(const std::string &sub) const
  {
    if (sub.empty())
      return true;
    const std::string prefix = sub + "/";
    const auto        it     = entries.lower_bound(prefix);
    return it != entries.end() && it->first.compare(0, prefix.size(), prefix) == 0;
  }

  // ---------------------------------------------------------------- SceneFile

  SceneFile::SceneFile(const std::string &file_name)
    : name(file_name)
  {
    std::ifstream in(file_name);
    if (!in)
      throw InputError(file_name + ":0: scene: cannot open the file");

    std::vector<std::string> stack;
    std::string              raw;
    unsigned int             line_no = 0;
    while (std::getline(in, raw))
      {
        ++line_no;
        const unsigned int first_line = line_no;
        // Continuation lines: a trailing backslash joins the next line.
        while (!trim(raw).empty() && trim(raw).back() == '\\')
          {
            std::string next;
            if (!std::getline(in, next))
              break;
            ++line_no;
            raw = trim(raw);
            raw.pop_back();
            raw += " " + next;
          }
        const auto hash = raw.find('#');
        if (hash != std::string::npos)
          raw.erase(hash);
        const std::string text = trim(raw);
        if (text.empty())
          continue;

        std::string path;
        for (const auto &s : stack)
          path = join(path, s);
        const std::string where = file_name + ":" + std::to_string(first_line) + ": ";

        std::istringstream words(text);
        std::string        keyword;
        words >> keyword;
        if (keyword == "subsection")
          {
            const std::string sub = trim(text.substr(keyword.size()));
            if (sub.empty())
              throw InputError(where + "subsection: the subsection has no name");
            stack.push_back(sub);
            const std::string full = join(path, sub);
            statements.push_back({Statement::subsection, first_line, full, ""});
            subsection_line.emplace(full, first_line);
          }
        else if (keyword == "end")
          {
            if (stack.empty())
              throw InputError(where + "end: 'end' without a matching 'subsection'");
            statements.push_back({Statement::end, first_line, path, ""});
            stack.pop_back();
          }
        else if (keyword == "set")
          {
            const std::string rest = text.substr(keyword.size());
            const auto        eq   = rest.find('=');
            if (eq == std::string::npos)
              throw InputError(where + (trim(rest).empty() ? std::string("set") : trim(rest)) +
                               ": expected 'set ENTRY = VALUE'");
            const std::string entry = trim(rest.substr(0, eq));
            const std::string value = trim(rest.substr(eq + 1));
            if (entry.empty())
              throw InputError(where + "set: the entry has no name");
            const std::string full = join(path, entry);
            if (entry_line.count(full))
              throw InputError(where + full + ": set twice (first on line " +
                               std::to_string(entry_line[full]) + ")");
            statements.push_back({Statement::set, first_line, full, value});
            entry_line[full] = first_line;
          }
        else
          throw InputError(where + keyword + ": expected 'subsection', 'end' or 'set'");
      }
    if (!stack.empty())
      {
        std::string path;
        for (const auto &s : stack)
          path = join(path, s);
        throw InputError(file_name + ":" + std::to_string(line_no) + ": " + path +
                         ": subsection is not closed by 'end'");
      }
  }

  std::string SceneFile::scene_name() const
  {
    // cases/plane_wave/fem.prm is "plane_wave_fem": a file named after a mode takes its
    // folder's name in front.
    const std::filesystem::path path(name);
    const std::string           stem   = path.stem().string();
    const std::string           folder = path.parent_path().filename().string();
    if ((stem == "sph" || stem == "fem" || stem == "hybrid" || stem == "adaptive") && !folder.empty() && folder != ".")
      return folder + "_" + stem;
    return stem;
  }

  std::vector<std::string> SceneFile::subsections_of(const std::string &path) const
  {
    std::vector<std::string> names;
    for (const auto &s : statements)
      if (s.kind == Statement::subsection && parent_of(s.path) == path)
        {
          const std::string leaf = path.empty() ? s.path : s.path.substr(path.size() + 1);
          if (std::find(names.begin(), names.end(), leaf) == names.end())
            names.push_back(leaf);
        }
    return names;
  }

  std::string SceneFile::location(const std::string &entry_path) const
  {
    const auto o = override_origin.find(entry_path);
    if (o != override_origin.end())
      return o->second;
    const auto it = entry_line.find(entry_path);
    if (it != entry_line.end())
      return name + ":" + std::to_string(it->second);
    for (std::string p = parent_of(entry_path); !p.empty(); p = parent_of(p))
      {
        const auto s = subsection_line.find(p);
        if (s != subsection_line.end())
          return name + ":" + std::to_string(s->second);
      }
    return name + ":1";
  }

  void SceneFile::fail(const std::string &entry_path, const std::string &reason) const
  {
    throw InputError(location(entry_path) + ": " + entry_path + ": " + reason);
  }

  void SceneFile::require_positive(const std::string &entry_path, const double value) const
  {
    if (!(value > 0.0))
      fail(entry_path, "must be > 0 (got " + std::to_string(value) + ")");
  }

  bool SceneFile::is_set(const std::string &entry_path) const
  {
    return entry_line.count(entry_path) > 0 || override_origin.count(entry_path) > 0;
  }

  void SceneFile::set_entry(ParameterRegistry &registry,
                            const std::string &entry_path,
                            const std::string &value,
                            const std::string &where)
  {
    const auto &declared = registry.declared();
    const auto  info     = declared.find(entry_path);
    if (info == declared.end())
      {
        // Name the deepest subsection that does not exist, or the entry.
        std::string missing;
        for (std::string p = parent_of(entry_path); !p.empty(); p = parent_of(p))
          if (!registry.has_subsection(p))
            missing = p;
        if (!missing.empty())
          throw InputError(where + ": " + missing + ": unknown subsection");
        throw InputError(where + ": " + entry_path + ": unknown entry");
      }

    dealii::ParameterHandler &prm = registry.handler();
    std::vector<std::string>  parts;
    {
      std::string       part;
      std::stringstream ss(entry_path);
      while (std::getline(ss, part, '/'))
        parts.push_back(part);
    }
    for (unsigned int k = 0; k + 1 < parts.size(); ++k)
      prm.enter_subsection(parts[k]);
    try
      {
        prm.set(parts.back(), value);
      }
    catch (const std::exception &)
      {
        for (unsigned int k = 0; k + 1 < parts.size(); ++k)
          prm.leave_subsection();
        throw InputError(where + ": " + entry_path + ": '" + value + "' is not " +
                         info->second.pattern);
      }
    for (unsigned int k = 0; k + 1 < parts.size(); ++k)
      prm.leave_subsection();
  }

  void SceneFile::apply(ParameterRegistry &registry, const std::vector<std::string> &overrides)
  {
    for (const auto &s : statements)
      {
        const std::string where = name + ":" + std::to_string(s.line);
        if (s.kind == Statement::subsection && !registry.has_subsection(s.path))
          throw InputError(where + ": " + s.path + ": unknown subsection");
        if (s.kind == Statement::set)
          set_entry(registry, s.path, s.value, where);
      }
    for (unsigned int k = 0; k < overrides.size(); ++k)
      {
        const std::string where = "--set " + std::to_string(k + 1);
        const auto        eq    = overrides[k].find('=');
        if (eq == std::string::npos)
          throw InputError(where + ": " + overrides[k] + ": expected \"Subsection/entry=value\"");
        const std::string entry = trim(overrides[k].substr(0, eq));
        set_entry(registry, entry, trim(overrides[k].substr(eq + 1)), where);
        override_origin[entry] = where;
      }
    for (const auto &[path, info] : registry.declared())
      if (info.mandatory && !is_set(path))
        fail(path, "mandatory entry is not set");
  }
} // namespace sphfem::base
