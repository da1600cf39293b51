#include "dsem/io/CsvWriter.h"

#include <limits>
#include <stdexcept>

namespace dsem
{
  CsvWriter::CsvWriter(const std::filesystem::path &path, std::vector<std::string> columns)
    : stream_(path, std::ios::out | std::ios::trunc)
    , columns_(std::move(columns))
  {
    if (!stream_)
      throw std::runtime_error("cannot open '" + path.string() + "' for writing");
    stream_.precision(std::numeric_limits<double>::max_digits10);
    for (std::size_t c = 0; c < columns_.size(); ++c)
      {
        if (columns_[c].find_first_of(",\"\n") != std::string::npos)
          throw std::invalid_argument("CSV column name '" + columns_[c] + "' contains , \" or a newline");
        stream_ << (c ? "," : "") << columns_[c];
      }
    stream_ << '\n';
    stream_.flush();
  }

  void CsvWriter::add_row(const std::vector<double> &values)
  {
    if (values.size() != columns_.size())
      throw std::invalid_argument("CSV row has " + std::to_string(values.size()) + " values, header has " +
                                  std::to_string(columns_.size()) + " columns");
    for (std::size_t c = 0; c < values.size(); ++c)
      stream_ << (c ? "," : "") << values[c];
    stream_ << '\n';
    stream_.flush();
    ++n_rows_;
  }
} // namespace dsem
