#include "dsem/model/Region.h"

#include "dsem/model/SceneText.h"

#include <stdexcept>

namespace dsem
{
  const char *Region::syntax()
  {
    return "x-, x+, y-, y+, z-, z+ (a bounding face), all, box(x0, y0, z0, x1, y1, z1) or point(x, y, z)";
  }

  Region Region::parse(const std::string &text)
  {
    Region r;
    r.text = SceneText::trim(text);
    const std::string &t = r.text;
    if (t == "all")
      return r;
    if (t.size() == 2 && (t[0] == 'x' || t[0] == 'y' || t[0] == 'z') && (t[1] == '-' || t[1] == '+'))
      {
        r.kind = Kind::face;
        r.axis = t[0] - 'x';
        r.side = t[1] == '+' ? 1 : 0;
        return r;
      }
    auto arguments = [&](const std::string &head, std::size_t n) {
      if (t.rfind(head + "(", 0) != 0 || t.back() != ')')
        return std::vector<double>{};
      const std::vector<std::string> parts = SceneText::split_top_level(t.substr(head.size() + 1, t.size() - head.size() - 2), ',');
      if (parts.size() != n)
        throw std::invalid_argument("'" + t + "' needs " + std::to_string(n) + " numbers");
      std::vector<double> values;
      for (const std::string &p : parts)
        values.push_back(SceneText::to_double(p));
      return values;
    };
    if (const std::vector<double> b = arguments("box", 6); !b.empty())
      {
        r.kind = Kind::box;
        for (int d = 0; d < 3; ++d)
          {
            r.lower[d] = b[d];
            r.upper[d] = b[d + 3];
            if (r.upper[d] < r.lower[d])
              throw std::invalid_argument("'" + t + "': upper corner below lower corner");
          }
        return r;
      }
    if (const std::vector<double> p = arguments("point", 3); !p.empty())
      {
        r.kind = Kind::point;
        r.lower = {p[0], p[1], p[2]};
        r.upper = r.lower;
        return r;
      }
    throw std::invalid_argument("'" + t + "' is not a region; use " + syntax());
  }

  bool Region::box_contains(const std::array<double, 3> &x, double tol) const
  {
    for (int d = 0; d < 3; ++d)
      if (x[d] < lower[d] - tol || x[d] > upper[d] + tol)
        return false;
    return true;
  }
} // namespace dsem
