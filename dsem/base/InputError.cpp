#include "dsem/base/InputError.h"

namespace dsem
{
  InputError::InputError(std::string parameter, std::string value, std::string allowed,
                         std::string source)
    : std::runtime_error(compose(parameter, value, allowed, source))
    , parameter_(std::move(parameter))
    , value_(std::move(value))
    , allowed_(std::move(allowed))
    , source_(std::move(source))
  {}

  InputError InputError::with_source(const std::string &source) const
  {
    return InputError(parameter_, value_, allowed_, source);
  }

  std::string InputError::compose(const std::string &parameter, const std::string &value,
                                  const std::string &allowed, const std::string &source)
  {
    std::string message;
    if (!source.empty())
      message += source + ": ";
    message += "parameter '" + parameter + "' = '" + value + "' is not allowed; allowed: " + allowed;
    return message;
  }
} // namespace dsem
