// A planar crack: a rectangle given by its centre, unit normal, unit in-plane direction t and
// half-extents along t and along n x t. Bonds whose segment crosses the rectangle are never
// created. A through-thickness slit of a plate is a rectangle normal to the plate whose
// half-width along n x t spans the body.
#pragma once

#include <array>
#include <string>

namespace dsem
{
  struct Crack
  {
    std::array<double, 3> centre{{0, 0, 0}};
    std::array<double, 3> normal{{0, 1, 0}};
    std::array<double, 3> tangent{{1, 0, 0}};
    double half_length = 0; // along tangent
    double half_width = 0;  // along normal x tangent
    std::string text;       // as written in the scene

    // "slit(x0, y0, x1, y1)": through-thickness segment in the xy plane (all z);
    // "rectangle(cx, cy, cz, nx, ny, nz, tx, ty, tz, half_length, half_width)".
    // Throws std::invalid_argument explaining the syntax.
    static Crack parse(const std::string &text);
    static const char *syntax();

    // Does the segment p -> q cross the crack? A point exactly on the plane counts as being on
    // the positive side of the normal, so a crack through a layer of sphere centres separates
    // that layer from the layer below it.
    bool cuts(const std::array<double, 3> &p, const std::array<double, 3> &q) const;
  };
} // namespace dsem
