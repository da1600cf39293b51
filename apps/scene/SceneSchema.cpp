#include "apps/scene/SceneSchema.h"

#include "dsem/base/InputError.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <ostream>
#include <sstream>

namespace dsemfem
{
  using dealii::ParameterHandler;
  namespace Patterns = dealii::Patterns;

  namespace
  {
    // Shortest text that reads back as the same double ("2e+11", "0.3", "7850").
    std::string to_text(double v)
    {
      for (int digits = 1; digits <= 17; ++digits)
        {
          char text[40];
          std::snprintf(text, sizeof text, "%.*g", digits, v);
          if (std::strtod(text, nullptr) == v)
            return text;
        }
      return std::to_string(v);
    }

    std::string join(const std::vector<std::string> &items, const std::string &separator)
    {
      std::string out;
      for (std::size_t i = 0; i < items.size(); ++i)
        out += (i ? separator : "") + items[i];
      return out;
    }

    std::string options_text(const std::string &options)
    {
      std::string out = options;
      std::replace(out.begin(), out.end(), '|', ',');
      std::string spaced;
      for (char c : out)
        spaced += (c == ',') ? std::string(", ") : std::string(1, c);
      return spaced;
    }
  } // namespace

  std::string SceneSchema::Entry::full_name() const
  {
    return path.empty() ? name : join(path, "/") + "/" + name;
  }

  SceneSchema::SceneSchema(ParameterHandler &prm) : prm_(prm) {}

  void SceneSchema::enter_subsection(const std::string &name)
  {
    prm_.enter_subsection(name);
    current_path_.push_back(name);
  }

  void SceneSchema::leave_subsection()
  {
    prm_.leave_subsection();
    current_path_.pop_back();
  }

  void SceneSchema::record(const std::string &name, const std::string &default_value, const std::string &allowed,
                           const std::string &documentation, std::optional<dsem::ParameterRange> range)
  {
    entries_.push_back({current_path_, name, default_value, allowed, documentation, range});
  }

  void SceneSchema::declare_real(const std::string &name, double default_value, const dsem::ParameterRange &range,
                                 const std::string &documentation)
  {
    prm_.declare_entry(name, to_text(default_value), Patterns::Double(), documentation);
    record(name, to_text(default_value), "a real number in " + range.describe(), documentation, range);
  }

  void SceneSchema::declare_integer(const std::string &name, long default_value, long min, long max,
                                    const std::string &documentation)
  {
    const int lo = static_cast<int>(std::max<long>(min, std::numeric_limits<int>::min()));
    const int hi = static_cast<int>(std::min<long>(max, std::numeric_limits<int>::max()));
    prm_.declare_entry(name, std::to_string(default_value), Patterns::Integer(lo, hi), documentation);
    const std::string upper = hi == std::numeric_limits<int>::max() ? "inf)" : std::to_string(hi) + "]";
    record(name, std::to_string(default_value), "an integer in [" + std::to_string(lo) + ", " + upper,
           documentation);
  }

  void SceneSchema::declare_selection(const std::string &name, const std::string &default_value,
                                      const std::string &options, const std::string &documentation)
  {
    prm_.declare_entry(name, default_value, Patterns::Selection(options), documentation);
    record(name, default_value, "one of " + options_text(options), documentation);
  }

  void SceneSchema::declare_multiple_selection(const std::string &name, const std::string &default_value,
                                               const std::string &options, const std::string &documentation)
  {
    prm_.declare_entry(name, default_value, Patterns::MultipleSelection(options), documentation);
    record(name, default_value, "a comma-separated list of " + options_text(options), documentation);
  }

  void SceneSchema::declare_bool(const std::string &name, bool default_value, const std::string &documentation)
  {
    const std::string value = default_value ? "true" : "false";
    prm_.declare_entry(name, value, Patterns::Bool(), documentation);
    record(name, value, "true or false", documentation);
  }

  void SceneSchema::declare_real_list(const std::string &name, const std::string &default_value,
                                      unsigned int length, const std::string &documentation)
  {
    prm_.declare_entry(name, default_value, Patterns::List(Patterns::Double(), length, length, ","),
                       documentation);
    record(name, default_value, std::to_string(length) + " comma-separated real numbers", documentation);
  }

  void SceneSchema::declare_text(const std::string &name, const std::string &default_value,
                                 const std::string &allowed, const std::string &documentation)
  {
    prm_.declare_entry(name, default_value, Patterns::Anything(), documentation);
    record(name, default_value, allowed, documentation);
  }

  const SceneSchema::Entry *SceneSchema::find(const std::string &full_name) const
  {
    for (const Entry &e : entries_)
      if (e.full_name() == full_name)
        return &e;
    return nullptr;
  }

  std::vector<std::string> SceneSchema::entry_names_in(const std::vector<std::string> &path) const
  {
    std::vector<std::string> names;
    for (const Entry &e : entries_)
      if (e.path == path)
        names.push_back(e.name);
    return names;
  }

  std::vector<std::string> SceneSchema::subsections_in(const std::vector<std::string> &path) const
  {
    std::vector<std::string> names;
    for (const Entry &e : entries_)
      if (e.path.size() > path.size() && std::equal(path.begin(), path.end(), e.path.begin()))
        {
          const std::string &sub = e.path[path.size()];
          if (std::find(names.begin(), names.end(), sub) == names.end())
            names.push_back(sub);
        }
    return names;
  }

  std::vector<std::string> SceneSchema::split_path(const std::string &full_name)
  {
    std::vector<std::string> parts;
    std::string part;
    std::istringstream in(full_name);
    while (std::getline(in, part, '/'))
      parts.push_back(part);
    return parts;
  }

  void SceneSchema::check_ranges(const ParameterHandler &prm) const
  {
    for (const Entry &e : entries_)
      if (e.range)
        {
          const std::string text = prm.get(e.path, e.name);
          const double value = prm.get_double(e.path, e.name);
          if (!e.range->contains(value))
            throw dsem::InputError(e.full_name(), text, e.allowed);
        }
  }

  void SceneSchema::print_prm(std::ostream &out, const ParameterHandler &prm) const
  {
    out << "# dsemfem scene parameters: every parameter with its default, allowed values and meaning.\n"
        << "# This listing is a valid scene file; copy it and change what you need.\n";
    std::vector<std::string> open;
    for (const Entry &e : entries_)
      {
        // Close and open subsections to move from the open path to the entry's path.
        std::size_t common = 0;
        while (common < open.size() && common < e.path.size() && open[common] == e.path[common])
          ++common;
        while (open.size() > common)
          {
            open.pop_back();
            out << std::string(2 * open.size(), ' ') << "end\n";
          }
        while (open.size() < e.path.size())
          {
            out << "\n" << std::string(2 * open.size(), ' ') << "subsection " << e.path[open.size()] << "\n";
            open.push_back(e.path[open.size()]);
          }
        const std::string indent(2 * open.size(), ' ');
        out << "\n";
        std::istringstream doc(e.documentation);
        std::string line;
        while (std::getline(doc, line))
          out << indent << "# " << line << "\n";
        std::string allowed = e.allowed;
        for (std::size_t p = allowed.find('\n'); p != std::string::npos; p = allowed.find('\n', p + 1))
          allowed.replace(p, 1, "\n" + indent + "#   ");
        out << indent << "# default: " << (e.default_value.empty() ? "(empty)" : e.default_value)
            << "; allowed: " << allowed << "\n";
        out << indent << "set " << e.name << " = " << prm.get(e.path, e.name) << "\n";
      }
    while (!open.empty())
      {
        open.pop_back();
        out << std::string(2 * open.size(), ' ') << "end\n";
      }
  }

  void SceneSchema::print_markdown(std::ostream &out) const
  {
    std::vector<std::string> current;
    bool first = true;
    for (const Entry &e : entries_)
      {
        if (first || e.path != current)
          {
            current = e.path;
            out << "\n### " << (current.empty() ? std::string("(top level)") : join(current, " / ")) << "\n\n"
                << "| parameter | default | allowed | meaning |\n|---|---|---|---|\n";
            first = false;
          }
        std::string doc = e.documentation;
        std::replace(doc.begin(), doc.end(), '\n', ' ');
        std::string allowed = e.allowed;
        std::replace(allowed.begin(), allowed.end(), '|', '/');
        out << "| `" << e.name << "` | `" << e.default_value << "` | " << allowed << " | " << doc << " |\n";
      }
  }
} // namespace dsemfem
