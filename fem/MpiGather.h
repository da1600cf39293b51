// Gathers a small fixed-size array of doubles from every rank (plain MPI_Allgather, no
// serialisation), e.g. to agree on a nearest node or a worst quadrature point.
#pragma once

#include <mpi.h>

#include <array>
#include <vector>

namespace fem
{
  template <std::size_t N>
  std::vector<std::array<double, N>> all_gather_array(MPI_Comm comm, const std::array<double, N> &local)
  {
    int n_ranks = 1;
    MPI_Comm_size(comm, &n_ranks);
    std::vector<double> flat(N * n_ranks);
    MPI_Allgather(local.data(), static_cast<int>(N), MPI_DOUBLE, flat.data(), static_cast<int>(N), MPI_DOUBLE, comm);
    std::vector<std::array<double, N>> all(n_ranks);
    for (int r = 0; r < n_ranks; ++r)
      for (std::size_t i = 0; i < N; ++i)
        all[r][i] = flat[r * N + i];
    return all;
  }
} // namespace fem
