// CSV text built in memory and written at once (atomically, by the caller): a header, then rows
// whose numbers are printed at full precision and strings as they are (no commas in them). The
// reports' tables (plate-bending report, crack-refinement study); dsem::CsvWriter is the
// streaming, flushed-per-row history file of a run.
#pragma once

#include <sstream>
#include <string>
#include <vector>

namespace dsemfem
{
  class CsvText
  {
  public:
    explicit CsvText(const std::vector<std::string> &columns)
    {
      out_.precision(17);
      for (std::size_t i = 0; i < columns.size(); ++i)
        out_ << (i ? "," : "") << columns[i];
      out_ << "\n";
    }
    template <class... T>
    void add(const T &...values)
    {
      bool first = true;
      ((out_ << (first ? "" : ",") << values, first = false), ...);
      out_ << "\n";
    }
    std::string str() const { return out_.str(); }

  private:
    std::ostringstream out_;
  };
} // namespace dsemfem
