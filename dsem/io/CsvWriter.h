// A CSV history file: a header of column names, then rows of numbers at full precision
// (round-trips doubles), flushed every row so an interrupted run keeps what it computed.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace dsem
{
  class CsvWriter
  {
  public:
    CsvWriter(const std::filesystem::path &path, std::vector<std::string> columns);

    const std::vector<std::string> &columns() const { return columns_; }
    // Throws std::invalid_argument if the row length differs from the header.
    void add_row(const std::vector<double> &values);
    std::size_t n_rows() const { return n_rows_; }

  private:
    std::ofstream stream_;
    std::vector<std::string> columns_;
    std::size_t n_rows_ = 0;
  };
} // namespace dsem
