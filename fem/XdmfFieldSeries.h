// A time series of deal.II DataOut fields as XDMF + HDF5 that ParaView opens (Xdmf3 reader):
// NAME_mesh.h5 (the patches' mesh, written with the first entry), NAME_NNNNNN.h5 per entry and
// the index NAME.xdmf, rewritten after each entry's data. Collective: every rank calls write()
// with its own DataOut (deal.II's parallel HDF5; 9.4 fails when a rank owns no cells).
// Header-only: its users already compile DataOut, and deal.II translation units are slow.
#pragma once

#include <deal.II/base/data_out_base.h>
#include <deal.II/base/mpi.h>
#include <deal.II/numerics/data_out.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

namespace fem
{
  class XdmfFieldSeries
  {
  public:
    // Entries are numbered from first_number on (the buckling modes count from 1).
    XdmfFieldSeries(const std::filesystem::path &directory, const std::string &name, MPI_Comm comm,
                    unsigned int first_number = 0)
      : directory_(directory), name_(name), comm_(comm), first_number_(first_number)
    {}

    // Writes the built patches of data_out as the next entry, at `time` (a mode number for modes).
    void write(const dealii::DataOut<3> &data_out, double time)
    {
      // Shared vertices merged (the filter); the mesh file is written with the first entry only.
      dealii::DataOutBase::DataOutFilter filter(dealii::DataOutBase::DataOutFilterFlags(false, true));
      data_out.write_filtered_data(filter);
      const std::string mesh_file = name_ + "_mesh.h5";
      char number[16];
      std::snprintf(number, sizeof number, "%06u", first_number_ + n_written());
      const std::string data_file = name_ + "_" + number + ".h5";
      data_out.write_hdf5_parallel(filter, entries_.empty(), (directory_ / mesh_file).string(),
                                   (directory_ / data_file).string(), comm_);
      entries_.push_back(data_out.create_xdmf_entry(filter, mesh_file, data_file, time, comm_));
      data_out.write_xdmf_file(entries_, (directory_ / index_file()).string(), comm_);
    }

    std::string index_file() const { return name_ + ".xdmf"; }
    unsigned int n_written() const { return static_cast<unsigned int>(entries_.size()); }

  private:
    std::filesystem::path directory_;
    std::string name_;
    MPI_Comm comm_;
    unsigned int first_number_;
    std::vector<dealii::XDMFEntry> entries_;
  };
} // namespace fem
