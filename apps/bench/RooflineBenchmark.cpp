#include "apps/bench/RooflineBenchmark.h"

#include "apps/bench/KernelMeasurement.h"
#include "dsem/base/Stopwatch.h"
#include "dsem/bonds/RowBondLaw.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace dsemfem
{
  namespace
  {
    // Bytes per second of a[i] += s b[i] over arrays far larger than the caches (24 bytes per
    // element: the read-modify-write and read streams of the drift and kick passes).
    double stream_bandwidth(int threads, std::vector<double> &a, const std::vector<double> &b)
    {
      const std::size_t n = a.size();
      const int passes = 5;
      double *pa = a.data();
      const double *pb = b.data();
      const dsem::Stopwatch clock;
      for (int p = 0; p < passes; ++p)
        {
#pragma omp parallel for simd schedule(static) num_threads(threads)
          for (std::size_t i = 0; i < n; ++i)
            pa[i] += 1e-9 * pb[i];
        }
      return passes * 24.0 * static_cast<double>(n) / clock.seconds();
    }

    // Operations per second of `op` applied to 64 independent lanes per thread (8 AVX-512
    // vectors: enough in flight to reach throughput, not latency); `sink` keeps the results.
    template <class Operation>
    double operation_rate(int threads, long iterations, Operation op, double &sink)
    {
      double total = 0;
      const dsem::Stopwatch clock;
#pragma omp parallel num_threads(threads) reduction(+ : total)
      {
        double acc[64];
        for (int j = 0; j < 64; ++j)
          acc[j] = 1.0 + 1e-3 * j + 1e-2 * omp_get_thread_num();
        for (long it = 0; it < iterations; ++it)
          {
#pragma omp simd
            for (int j = 0; j < 64; ++j)
              acc[j] = op(acc[j]);
          }
        for (int j = 0; j < 64; ++j)
          total += acc[j];
      }
      const double seconds = clock.seconds();
      sink += total;
      return 64.0 * static_cast<double>(iterations) * threads / seconds;
    }

    // The row kernel's bond-pair loop alone: two objective bonds per lane (RowBondLaw, as
    // ElasticRowKernel calls it), the own sphere's force written once and both far spheres'
    // forces updated, over a row of 512 spheres whose 9 displacement and force streams (and
    // two of stiffness) stay in cache. Without the kernel's memory traffic, row set-up, cells
    // and integrator: the ceiling of its bond arithmetic on this core. Bond pairs per second.
    double bond_pair_rate(double &sink)
    {
      const int count = 512;
      const std::ptrdiff_t off_a = 601, off_b = 1203; // odd, as a row's neighbours are misaligned
      const std::size_t length = count + off_b + 8;
      std::vector<double> u[3], f[3], kn_a(length, 1e8), kn_b(length, 1e8);
      for (int c = 0; c < 3; ++c)
        {
          u[c].resize(length), f[c].assign(length, 0.0);
          for (std::size_t i = 0; i < length; ++i)
            u[c][i] = 1e-6 * std::sin(0.37 * static_cast<double>(i) + c);
        }
      const double L = 1e-3, X_a[3] = {0, L, 0}, X_b[3] = {0, 0, L}, n_a[3] = {0, 1, 0}, n_b[3] = {0, 0, 1};
      const double *ax = u[0].data(), *ay = u[1].data(), *az = u[2].data();
      const double *bxA = ax + off_a, *byA = ay + off_a, *bzA = az + off_a;
      const double *bxB = ax + off_b, *byB = ay + off_b, *bzB = az + off_b;
      double *sx = f[0].data(), *sy = f[1].data(), *sz = f[2].data();
      double *txA = sx + off_a, *tyA = sy + off_a, *tzA = sz + off_a;
      double *txB = sx + off_b, *tyB = sy + off_b, *tzB = sz + off_b;
      const double *knA = kn_a.data(), *knB = kn_b.data();
      const int passes = 40000;
      double energy = 0;
      const dsem::Stopwatch clock;
      for (int p = 0; p < passes; ++p)
        {
#pragma omp simd reduction(+ : energy)
          for (int i = 0; i < count; ++i)
            {
              double gxA, gyA, gzA, gxB, gyB, gzB, unused = 0;
              const double ax_i = ax[i], ay_i = ay[i], az_i = az[i];
              energy += dsem::RowBondLaw::evaluate<false>(bxA[i] - ax_i, byA[i] - ay_i, bzA[i] - az_i, X_a, L, n_a,
                                                          knA[i], 0.0, gxA, gyA, gzA, 0.0, unused) +
                        dsem::RowBondLaw::evaluate<false>(bxB[i] - ax_i, byB[i] - ay_i, bzB[i] - az_i, X_b, L, n_b,
                                                          knB[i], 0.0, gxB, gyB, gzB, 0.0, unused);
              sx[i] += gxA + gxB, sy[i] += gyA + gyB, sz[i] += gzA + gzB;
              txA[i] -= gxA, tyA[i] -= gyA, tzA[i] -= gzA;
              txB[i] -= gxB, tyB[i] -= gyB, tzB[i] -= gzB;
            }
        }
      const double seconds = clock.seconds();
      sink += energy + f[0][count / 2];
      return static_cast<double>(passes) * count / seconds;
    }
  } // namespace

  nlohmann::json RooflineBenchmark::run(unsigned int n_repeats)
  {
    std::vector<double> a(std::size_t(1) << 25), b(a.size()); // 2 x 256 MiB
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < a.size(); ++i)
      a[i] = 1.0, b[i] = 2.0;
    double sink = 0;
    const long iterations = 20000000;
    std::vector<double> bw1, bw2, fma1, fma2, sqrt1, div1, pairs1;
    for (unsigned int r = 0; r < n_repeats; ++r)
      {
        bw1.push_back(stream_bandwidth(1, a, b));
        bw2.push_back(stream_bandwidth(2, a, b));
        // x a + y: two flops per lane.
        fma1.push_back(2 * operation_rate(1, iterations, [](double x) { return x * 0.999999 + 1e-6; }, sink));
        fma2.push_back(2 * operation_rate(2, iterations, [](double x) { return x * 0.999999 + 1e-6; }, sink));
        sqrt1.push_back(operation_rate(1, iterations / 8, [](double x) { return std::sqrt(x) + 0.5; }, sink));
        div1.push_back(operation_rate(1, iterations / 8, [](double x) { return 1.5 / x + 0.25; }, sink));
        pairs1.push_back(bond_pair_rate(sink));
      }
    const double bandwidth_1 = median(bw1), bandwidth_2 = median(bw2);
    const double flops_1 = median(fma1), flops_2 = median(fma2), sqrt_rate = median(sqrt1), div_rate = median(div1);
    std::printf("  memory bandwidth (a += s b, 24 B/element): %.2f GB/s on 1 thread, %.2f GB/s on 2\n",
                bandwidth_1 / 1e9, bandwidth_2 / 1e9);
    std::printf("  fused multiply-add: %.2f GFlop/s on 1 thread, %.2f on 2; sqrt %.3g/s, division %.3g/s on 1 "
                "thread (sink %.3g)\n",
                flops_1 / 1e9, flops_2 / 1e9, sqrt_rate, div_rate, sink);

    const double pair_rate = median(pairs1), pair_flops = pair_rate * 2 * flops_per_bond;
    std::printf("  the kernel's bond-pair loop alone, in cache: %.1f M bond pairs/s = %.2f GFlop/s = %.2f of the "
                "fused multiply-add rate (%.1f M bond pairs/s at that rate)\n",
                pair_rate / 1e6, pair_flops / 1e9, pair_flops / flops_1,
                flops_1 / (2 * (flops_per_bond + sqrt_per_bond + div_per_bond)) / 1e6);

    // The kernel's counts on the 10^6-sphere cube of kernel-elastic, and its measured step.
    KernelMeasurement measurement(100);
    const double bonds = measurement.n_bonds() / measurement.n_spheres();
    const double cells = std::pow(99.0 / 100.0, 3);
    const double flops = bonds * flops_per_bond + cells * flops_per_cell + integrator_flops_per_sphere;
    const double n_sqrt = bonds * sqrt_per_bond, n_div = bonds * div_per_bond;
    std::vector<double> steps;
    for (unsigned int r = 0; r < n_repeats; ++r)
      steps.push_back(measurement.step_rate(1, 10));
    const double step = median(steps);
    const double memory_bound = bandwidth_1 / bytes_per_sphere_step;
    // Every operation at the fused multiply-add rate, and (finer) square roots and divisions at
    // their own measured rates.
    const double flop_bound = flops_1 / (flops + n_sqrt + n_div);
    const double flop_bound_with_divider = 1.0 / (flops / flops_1 + n_sqrt / sqrt_rate + n_div / div_rate);
    const double roofline = std::min(memory_bound, flop_bound);
    std::printf("  elastic step: %.1f bytes, %.0f flops + %.2f sqrt + %.2f divisions per sphere-step\n",
                bytes_per_sphere_step, flops, n_sqrt, n_div);
    std::printf("  bounds (1 thread): memory %.1f M sphere-steps/s, floating point %.1f M (%.1f M with the measured "
                "sqrt and division rates)\n",
                memory_bound / 1e6, flop_bound / 1e6, flop_bound_with_divider / 1e6);
    std::printf("roofline: measured explicit step %.2f M sphere-steps/s = %.2f of the roofline (%.1f M, %s-bound); "
                "%.2f of the finer floating-point bound\n",
                step / 1e6, step / roofline, roofline / 1e6, memory_bound < flop_bound ? "memory" : "compute",
                step / std::min(memory_bound, flop_bound_with_divider));
    return {{"repeats", n_repeats},
            {"bandwidth_bytes_per_second_1_thread", bw1},
            {"bandwidth_bytes_per_second_2_threads", bw2},
            {"bandwidth_1_thread_median", bandwidth_1},
            {"bandwidth_2_threads_median", bandwidth_2},
            {"fma_flops_per_second_1_thread", fma1},
            {"fma_flops_per_second_2_threads", fma2},
            {"fma_flops_1_thread_median", flops_1},
            {"fma_flops_2_threads_median", flops_2},
            {"sqrt_per_second_median", sqrt_rate},
            {"division_per_second_median", div_rate},
            {"bytes_per_sphere_step", bytes_per_sphere_step},
            {"flops_per_sphere_step", flops},
            {"sqrt_per_sphere_step", n_sqrt},
            {"divisions_per_sphere_step", n_div},
            {"memory_bound_sphere_steps_per_second", memory_bound},
            {"flop_bound_sphere_steps_per_second", flop_bound},
            {"flop_bound_with_divider_sphere_steps_per_second", flop_bound_with_divider},
            {"roofline_sphere_steps_per_second", roofline},
            {"explicit_step_sphere_steps_per_second", steps},
            {"explicit_step_median", step},
            {"fraction_of_roofline", step / roofline},
            {"bond_pair_loop_in_cache_pairs_per_second", pairs1},
            {"bond_pair_loop_in_cache_median", pair_rate},
            {"bond_pair_loop_fraction_of_fma_rate", pair_flops / flops_1}};
  }
} // namespace dsemfem
