// A part of the body named in a scene: one of its six bounding faces ("x-", "z+"), an axis-aligned
// box "box(x0, y0, z0, x1, y1, z1)" (closed, with a small tolerance), a point "point(x, y, z)"
// (the nearest node), or "all".
#pragma once

#include <array>
#include <string>

namespace dsem
{
  struct Region
  {
    enum class Kind
    {
      face,
      box,
      point,
      all
    };

    Kind kind = Kind::all;
    int axis = 0;  // face: 0, 1, 2 for x, y, z
    int side = 0;  // face: 0 for "-", 1 for "+"
    std::array<double, 3> lower{{0, 0, 0}}; // box corners, or the point in lower
    std::array<double, 3> upper{{0, 0, 0}};
    std::string text; // as written in the scene

    // Throws std::invalid_argument explaining the syntax.
    static Region parse(const std::string &text);
    static const char *syntax();

    // Box membership with absolute tolerance tol (faces and points are resolved by the caller,
    // who knows the body and its nodes).
    bool box_contains(const std::array<double, 3> &x, double tol) const;
  };
} // namespace dsem
