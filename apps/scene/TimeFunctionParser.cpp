#include "apps/scene/TimeFunctionParser.h"

#include "dsem/base/InputError.h"
#include "dsem/model/SceneText.h"

#include <deal.II/base/function_parser.h>
#include <deal.II/base/point.h>

#include <cmath>
#include <map>
#include <memory>

namespace dsemfem
{
  dsem::TimeFunction TimeFunctionParser::parse(const std::string &expression, const std::string &parameter)
  {
    const std::string text = dsem::SceneText::trim(expression);
    const std::string allowed = "an expression in t (muparser syntax, e.g. 6e6*min(t/0.5, 1))";
    if (text.empty())
      throw dsem::InputError(parameter, expression, allowed);
    auto parser = std::make_shared<dealii::FunctionParser<1>>(1);
    try
      {
        const std::map<std::string, double> constants{{"pi", M_PI}};
        parser->initialize("t", text, constants, false);
        const double at_zero = parser->value(dealii::Point<1>(0.0));
        if (!std::isfinite(at_zero))
          throw dsem::InputError(parameter, expression, allowed + " that is finite at t = 0");
      }
    catch (const dsem::InputError &)
      {
        throw;
      }
    catch (...)
      {
        throw dsem::InputError(parameter, expression, allowed);
      }
    return {text, [parser](double t) { return parser->value(dealii::Point<1>(t)); }};
  }
} // namespace dsemfem
