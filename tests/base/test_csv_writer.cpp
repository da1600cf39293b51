#include "dsem/io/CsvWriter.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

TEST(CsvWriter, HeaderAndRowsRoundTripDoubles)
{
  const auto path = std::filesystem::temp_directory_path() / "dsemfem_csv_test.csv";
  {
    dsem::CsvWriter csv(path, {"t", "u"});
    csv.add_row({0.1, 1.0 / 3.0});
    csv.add_row({0.2, -2e-300});
    EXPECT_EQ(csv.n_rows(), 2u);
  }
  std::ifstream in(path);
  std::string header, row1, row2;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  EXPECT_EQ(header, "t,u");
  std::istringstream r(row1);
  std::string a, b;
  std::getline(r, a, ',');
  std::getline(r, b, ',');
  EXPECT_EQ(std::stod(a), 0.1);
  EXPECT_EQ(std::stod(b), 1.0 / 3.0); // exact: written with max_digits10
  EXPECT_EQ(std::stod(row2.substr(row2.find(',') + 1)), -2e-300);
  std::filesystem::remove(path);
}

TEST(CsvWriter, RejectsRowOfWrongLength)
{
  const auto path = std::filesystem::temp_directory_path() / "dsemfem_csv_test2.csv";
  dsem::CsvWriter csv(path, {"a", "b", "c"});
  EXPECT_THROW(csv.add_row({1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(dsem::CsvWriter(path, {"bad,name"}), std::invalid_argument);
  std::filesystem::remove(path);
}
