#include "dsem/model/Crack.h"

#include "dsem/model/SceneText.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace dsem
{
  namespace
  {
    double dot(const std::array<double, 3> &a, const std::array<double, 3> &b)
    {
      return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    }

    std::array<double, 3> cross(const std::array<double, 3> &a, const std::array<double, 3> &b)
    {
      return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
    }

    std::array<double, 3> unit(std::array<double, 3> v, const std::string &what)
    {
      const double n = std::sqrt(dot(v, v));
      if (!(n > 0))
        throw std::invalid_argument(what + " must not be zero");
      for (double &x : v)
        x /= n;
      return v;
    }
  } // namespace

  const char *Crack::syntax()
  {
    return "slit(x0, y0, x1, y1) (through the thickness, in the xy plane) or "
           "rectangle(cx, cy, cz, nx, ny, nz, tx, ty, tz, half_length, half_width)";
  }

  Crack Crack::parse(const std::string &text)
  {
    Crack c;
    c.text = SceneText::trim(text);
    const std::string &t = c.text;
    auto arguments = [&](const std::string &head) {
      std::vector<double> values;
      if (t.rfind(head + "(", 0) != 0 || t.back() != ')')
        return values;
      for (const std::string &p : SceneText::split_top_level(t.substr(head.size() + 1, t.size() - head.size() - 2), ','))
        values.push_back(SceneText::to_double(p));
      return values;
    };
    if (const std::vector<double> s = arguments("slit"); !s.empty())
      {
        if (s.size() != 4)
          throw std::invalid_argument("'" + t + "' needs 4 numbers: slit(x0, y0, x1, y1)");
        const std::array<double, 3> d{{s[2] - s[0], s[3] - s[1], 0}};
        const double length = std::sqrt(dot(d, d));
        if (!(length > 0))
          throw std::invalid_argument("'" + t + "' has zero length");
        c.tangent = unit(d, "the slit direction");
        c.normal = {{-c.tangent[1], c.tangent[0], 0}};
        c.centre = {{0.5 * (s[0] + s[2]), 0.5 * (s[1] + s[3]), 0}};
        c.half_length = 0.5 * length;
        c.half_width = std::numeric_limits<double>::infinity(); // all z
        return c;
      }
    if (const std::vector<double> r = arguments("rectangle"); !r.empty())
      {
        if (r.size() != 11)
          throw std::invalid_argument("'" + t + "' needs 11 numbers: " + syntax());
        c.centre = {{r[0], r[1], r[2]}};
        c.normal = unit({{r[3], r[4], r[5]}}, "the crack normal");
        std::array<double, 3> tangent{{r[6], r[7], r[8]}};
        // Keep only the part of t normal to n.
        const double along = dot(tangent, c.normal);
        for (int d = 0; d < 3; ++d)
          tangent[d] -= along * c.normal[d];
        c.tangent = unit(tangent, "the crack direction (t not parallel to n)");
        c.half_length = r[9];
        c.half_width = r[10];
        if (!(c.half_length > 0) || !(c.half_width > 0))
          throw std::invalid_argument("'" + t + "': half-length and half-width must be positive");
        return c;
      }
    throw std::invalid_argument("'" + t + "' is not a crack; use " + syntax());
  }

  bool Crack::cuts(const std::array<double, 3> &p, const std::array<double, 3> &q) const
  {
    std::array<double, 3> dp, dq;
    for (int d = 0; d < 3; ++d)
      dp[d] = p[d] - centre[d], dq[d] = q[d] - centre[d];
    const double sp = dot(dp, normal), sq = dot(dq, normal);
    const double scale = std::sqrt(dot(dp, dp) + dot(dq, dq)) + 1.0;
    const double tol = 1e-12 * scale;
    const bool p_positive = sp > -tol, q_positive = sq > -tol;
    if (p_positive == q_positive)
      return false;
    // Crossing point, tested against the rectangle's extents.
    const double f = sp / (sp - sq);
    std::array<double, 3> x;
    for (int d = 0; d < 3; ++d)
      x[d] = dp[d] + f * (dq[d] - dp[d]);
    const std::array<double, 3> w = cross(normal, tangent);
    const double slack = 1e-9 * scale;
    return std::abs(dot(x, tangent)) <= half_length + slack && std::abs(dot(x, w)) <= half_width + slack;
  }
} // namespace dsem
