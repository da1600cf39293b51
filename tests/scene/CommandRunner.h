// Runs the dsemfem binary from tests: exit code and combined output; reads what it wrote.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>
#include <sys/wait.h>

namespace dsemfem_test
{
  struct CommandResult
  {
    int exit_code;
    std::string output;
  };

  inline CommandResult run_dsemfem(const std::string &arguments)
  {
    const std::string command = std::string(DSEMFEM_BINARY) + " " + arguments + " 2>&1";
    FILE *pipe = popen(command.c_str(), "r");
    std::string output;
    std::array<char, 4096> buffer;
    while (pipe && fgets(buffer.data(), buffer.size(), pipe))
      output += buffer.data();
    const int status = pipe ? pclose(pipe) : -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
  }

  // A file or folder in the temporary directory, named per source tree: test runs of several
  // checkouts on one machine do not overwrite each other's run folders.
  inline std::filesystem::path temporary_path(const std::string &name)
  {
    const std::size_t tree = std::hash<std::string>{}(DSEMFEM_SOURCE_DIR) % 1000000;
    return std::filesystem::temp_directory_path() / ("tree" + std::to_string(tree) + "_" + name);
  }

  inline nlohmann::json read_json(const std::filesystem::path &file)
  {
    std::ifstream in(file);
    return nlohmann::json::parse(in);
  }

  inline std::string read_text(const std::filesystem::path &file)
  {
    std::ifstream in(file);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }

  inline std::string scene_path(const std::string &name)
  {
    return std::string(DSEMFEM_SOURCE_DIR) + "/data/scenes/" + name;
  }

  // Column `name` of a CSV file with a header row (a run's history.csv), one value per row;
  // empty when the file has no such column (rather than another column's values).
  inline std::vector<double> csv_column(const std::filesystem::path &file, const std::string &name)
  {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    std::stringstream header(line);
    std::size_t index = 0;
    bool found = false;
    for (std::string cell; std::getline(header, cell, ','); ++index)
      if (cell == name)
        {
          found = true;
          break;
        }
    std::vector<double> values;
    if (!found)
      return values;
    while (std::getline(in, line))
      {
        std::stringstream row(line);
        std::string cell;
        for (std::size_t k = 0; k <= index; ++k)
          std::getline(row, cell, ',');
        values.push_back(std::stod(cell));
      }
    return values;
  }
} // namespace dsemfem_test
