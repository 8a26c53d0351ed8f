#pragma once
// XDMF (version 3) descriptions of the HDF5 files, so that ParaView's default XDMF reader
// (XDMF3 in ParaView 5.11) opens them with the cells where they are: a uniform mesh whose nodes
// are the cell edges, [0, width] x [0, height] in x and y, one cell thick in z (the XDMF3 reader
// turns a 2D mesh into the y-z plane, and a 3D mesh one node thick has no cells), and the
// fields as cell-centred attributes read from the HDF5 datasets, row k of a time series through
// the HDF5 controller's own selection "file.h5:/path|start:stride:count:dims" (the XDMF3 reader
// has no HyperSlab item). A depth profile (1D run, steady, DEM) is a column of n_y cells.
//
// Every DataItem carries NumberType="Float" Precision="8" Format="HDF" (or XML): the XDMF3
// reader rejects an item without them ("unrecognized array type").

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>

namespace segmix::io {

/// The cells of an XDMF mesh: n_y x n_x cells on [0, width] x [0, height]; n_x = 1 for a
/// depth profile (its width is only drawn, not a length of the model).
struct XdmfMesh {
  std::size_t n_y = 0;
  double height = 0.0;  // m
  std::size_t n_x = 1;
  double width = 0.0;  // m
};

/// Text of an XDMF file for `h5_name` (relative to the .xmf): a temporal collection with one
/// grid per entry of `times` holding the cell attributes `timed` (HDF5 datasets of shape
/// [timed_rows, n_y] or [timed_rows, n_y, n_x], row k at times[k]) and `steady` (datasets of
/// shape [n_y] or [n_y, n_x]) on every grid. Without times: one grid with row 0 of `timed`.
std::string xdmf_text(const std::string& h5_name, const XdmfMesh& mesh,
                      std::span<const double> times, std::span<const std::string> timed,
                      std::span<const std::string> steady, std::size_t timed_rows);

/// "<h5 path without extension>.xmf".
std::filesystem::path xdmf_path(const std::filesystem::path& h5_path);

/// Write xdmf_text(...) beside `h5_path` atomically (temporary file, then rename).
void write_xdmf(const std::filesystem::path& h5_path, const XdmfMesh& mesh,
                std::span<const double> times, std::span<const std::string> timed,
                std::span<const std::string> steady, std::size_t timed_rows);

}  // namespace segmix::io
