// A 3-vector per sphere stored as three contiguous arrays (structure of arrays): the layout the
// lattice kernels stream through.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

namespace dsem
{
  struct VectorField
  {
    std::vector<double> x, y, z;

    VectorField() = default;
    explicit VectorField(std::size_t n) : x(n, 0.0), y(n, 0.0), z(n, 0.0) {}

    std::size_t size() const { return x.size(); }
    void resize(std::size_t n) { x.assign(n, 0.0), y.assign(n, 0.0), z.assign(n, 0.0); }
    void fill(double v) { std::fill(x.begin(), x.end(), v), std::fill(y.begin(), y.end(), v), std::fill(z.begin(), z.end(), v); }
    std::vector<double> &component(int d) { return d == 0 ? x : d == 1 ? y : z; }
    const std::vector<double> &component(int d) const { return d == 0 ? x : d == 1 ? y : z; }
    std::array<double, 3> at(std::size_t i) const { return {{x[i], y[i], z[i]}}; }
    void set(std::size_t i, const std::array<double, 3> &v) { x[i] = v[0], y[i] = v[1], z[i] = v[2]; }
    // Interleaved copy (x0 y0 z0 x1 ...) for output.
    std::vector<double> interleaved() const
    {
      std::vector<double> out(3 * size());
      for (std::size_t i = 0; i < size(); ++i)
        out[3 * i] = x[i], out[3 * i + 1] = y[i], out[3 * i + 2] = z[i];
      return out;
    }
  };
} // namespace dsem
