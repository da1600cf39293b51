#include "dsem/model/SceneText.h"

#include <cmath>
#include <stdexcept>

namespace dsem
{
  std::string SceneText::trim(const std::string &s)
  {
    const auto begin = s.find_first_not_of(" \t\r\n");
    if (begin == std::string::npos)
      return "";
    const auto end = s.find_last_not_of(" \t\r\n");
    return s.substr(begin, end - begin + 1);
  }

  std::vector<std::string> SceneText::split_top_level(const std::string &s, char separator, bool drop_empty)
  {
    std::vector<std::string> parts;
    std::string current;
    int depth = 0;
    for (char c : s)
      {
        if (c == '(')
          ++depth;
        else if (c == ')')
          {
            if (--depth < 0)
              throw std::invalid_argument("unbalanced ')' in '" + s + "'");
          }
        if (c == separator && depth == 0)
          {
            parts.push_back(trim(current));
            current.clear();
          }
        else
          current += c;
      }
    if (depth != 0)
      throw std::invalid_argument("unbalanced '(' in '" + s + "'");
    parts.push_back(trim(current));
    if (drop_empty)
      {
        std::vector<std::string> kept;
        for (auto &p : parts)
          if (!p.empty())
            kept.push_back(p);
        return kept;
      }
    return parts;
  }

  std::pair<std::string, std::string> SceneText::split_label(const std::string &s)
  {
    int depth = 0;
    for (std::size_t i = 0; i < s.size(); ++i)
      {
        if (s[i] == '(')
          ++depth;
        else if (s[i] == ')')
          --depth;
        else if (s[i] == ':' && depth == 0)
          return {trim(s.substr(0, i)), trim(s.substr(i + 1))};
      }
    throw std::invalid_argument("'" + s + "' needs the form 'region : ...'");
  }

  double SceneText::to_double(const std::string &s)
  {
    const std::string t = trim(s);
    std::size_t used = 0;
    double value = 0;
    try
      {
        value = std::stod(t, &used);
      }
    catch (const std::exception &)
      {
        throw std::invalid_argument("'" + t + "' is not a number");
      }
    if (used != t.size() || !std::isfinite(value))
      throw std::invalid_argument("'" + t + "' is not a finite number");
    return value;
  }
} // namespace dsem
