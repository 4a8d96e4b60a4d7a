#pragma once
// HDF5 + XDMF output: one HDF5 file per frame (dir/basename_NNNNNN.h5) holding
//   /points        float64, n x 3
//   /connectivity  int64,   n      (0 .. n-1: one poly-vertex cell per point)
//   /fields/<name> float64 or int32, n (scalar) or n x 3 (vector)
//   attributes on the root group: time (float64), step (int64)
// and dir/basename.xdmf, an XDMF 3 temporal collection of every frame written so far. Each file
// is written under a temporary name in the same directory, closed, and renamed into place.
#include "mlsph/io/output_frame.hpp"
#include "mlsph/io/vtk_writer.hpp" // SeriesEntry

#include <filesystem>
#include <string>
#include <vector>

namespace mlsph {

class Hdf5SeriesWriter {
public:
    /// Creates `dir` if needed (std::runtime_error naming the path if it cannot be created or
    /// written). `existing` continues a series (restart): those frames (time, .h5 file name
    /// relative to dir) stay in the .xdmf (their .h5 files are re-read to describe them) and the
    /// next frame gets number existing.size(). read_xdmf() returns the list of a written .xdmf.
    Hdf5SeriesWriter(std::filesystem::path dir, std::string basename,
                     std::vector<SeriesEntry> existing = {});

    /// Checks the frame (OutputFrame::check_finite), writes basename_NNNNNN.h5, then rewrites
    /// basename.xdmf. Returns the path of the .h5 written. Any HDF5 failure throws
    /// std::runtime_error naming the file.
    std::filesystem::path write(const OutputFrame& frame);

    const std::vector<SeriesEntry>& frames() const { return frames_; }
    const std::filesystem::path& directory() const { return dir_; }
    std::filesystem::path collection_path() const { return dir_ / (basename_ + ".xdmf"); }

    /// Frames listed in an .xdmf written by this class (std::runtime_error if it cannot be read).
    static std::vector<SeriesEntry> read_xdmf(const std::filesystem::path& xdmf);

private:
    std::filesystem::path dir_;
    std::string basename_;
    std::vector<SeriesEntry> frames_;
    std::vector<std::string> grids_; ///< the XDMF <Grid> element of each frame
};

} // namespace mlsph
