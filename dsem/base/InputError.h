// Bad scene input: names the parameter, the value given and what is allowed.
// Programs map this to exit code 2 (see ExitCode.h) before any result is written.
#pragma once

#include <stdexcept>
#include <string>

namespace dsem
{
  class InputError : public std::runtime_error
  {
  public:
    InputError(std::string parameter, std::string value, std::string allowed,
               std::string source = "");

    const std::string &parameter() const { return parameter_; }
    const std::string &value() const { return value_; }
    const std::string &allowed() const { return allowed_; }
    const std::string &source() const { return source_; }

    // The same error attributed to a scene file (or "--set" override).
    InputError with_source(const std::string &source) const;

  private:
    static std::string compose(const std::string &parameter, const std::string &value,
                               const std::string &allowed, const std::string &source);

    std::string parameter_;
    std::string value_;
    std::string allowed_;
    std::string source_;
  };
} // namespace dsem
