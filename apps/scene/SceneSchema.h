// Every scene parameter declared once, with its default, allowed values and documentation.
// Wraps deal.II's ParameterHandler declarations and remembers what ParameterHandler's patterns
// cannot say (open intervals such as E > 0), so that after parsing every value is checked
// against its exact range and errors name the full parameter path. Also prints the annotated
// parameter listing behind `dsemfem run --print-parameters`.
#pragma once

#include "dsem/base/ParameterRange.h"

#include <deal.II/base/parameter_handler.h>

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace dsemfem
{
  class SceneSchema
  {
  public:
    struct Entry
    {
      std::vector<std::string> path; // subsections
      std::string name;
      std::string default_value;
      std::string allowed; // human description of the allowed values
      std::string documentation;
      std::optional<dsem::ParameterRange> range; // reals only
      std::string full_name() const;             // "Material/Young modulus"
    };

    explicit SceneSchema(dealii::ParameterHandler &prm);

    void enter_subsection(const std::string &name);
    void leave_subsection();

    void declare_real(const std::string &name, double default_value, const dsem::ParameterRange &range,
                      const std::string &documentation);
    void declare_integer(const std::string &name, long default_value, long min, long max,
                         const std::string &documentation);
    void declare_selection(const std::string &name, const std::string &default_value,
                           const std::string &options, const std::string &documentation);
    void declare_multiple_selection(const std::string &name, const std::string &default_value,
                                    const std::string &options, const std::string &documentation);
    void declare_bool(const std::string &name, bool default_value, const std::string &documentation);
    // Real vector of fixed length, comma separated ("0, 0, -9.81").
    void declare_real_list(const std::string &name, const std::string &default_value, unsigned int length,
                           const std::string &documentation);
    // Free text checked later by the section that reads it; `allowed` says what it accepts.
    void declare_text(const std::string &name, const std::string &default_value, const std::string &allowed,
                      const std::string &documentation);

    const std::vector<Entry> &entries() const { return entries_; }
    const Entry *find(const std::string &full_name) const;
    // Declared entries directly inside a subsection path (for "did you mean" messages).
    std::vector<std::string> entry_names_in(const std::vector<std::string> &path) const;
    std::vector<std::string> subsections_in(const std::vector<std::string> &path) const;

    // Checks every real value against its exact range. Throws dsem::InputError naming the path.
    void check_ranges(const dealii::ParameterHandler &prm) const;

    // Annotated listing that is itself a valid scene file (current values of prm).
    void print_prm(std::ostream &out, const dealii::ParameterHandler &prm) const;
    // The same as Markdown tables for docs/parameters.md.
    void print_markdown(std::ostream &out) const;

    static std::vector<std::string> split_path(const std::string &full_name);

  private:
    void record(const std::string &name, const std::string &default_value, const std::string &allowed,
                const std::string &documentation, std::optional<dsem::ParameterRange> range = std::nullopt);

    dealii::ParameterHandler &prm_;
    std::vector<std::string> current_path_;
    std::vector<Entry> entries_;
  };
} // namespace dsemfem
