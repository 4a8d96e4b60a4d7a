#pragma once
// VTK XML output: one PolyData file per frame (dir/basename_NNNNNN.vtp, points plus one vertex
// cell per point, data arrays appended raw with UInt64 headers) and a ParaView collection
// dir/basename.pvd listing every frame written so far with its time. Every file is written to a
// temporary name in the same directory and renamed into place, so a run killed mid-write leaves
// the previous files intact.
#include "mlsph/io/output_frame.hpp"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace mlsph {

/// (time, file name relative to the output directory) of one frame of a series.
using SeriesEntry = std::pair<double, std::string>;

class VtkSeriesWriter {
public:
    /// Creates `dir` if needed (std::runtime_error naming the path if it cannot be created or
    /// written). `existing` continues a series (restart): those frames stay in the .pvd and the
    /// next frame gets number existing.size(). read_pvd() returns the list of a written .pvd.
    VtkSeriesWriter(std::filesystem::path dir, std::string basename,
                    std::vector<SeriesEntry> existing = {});

    /// Checks the frame (OutputFrame::check_finite), writes basename_NNNNNN.vtp, then rewrites
    /// basename.pvd. Returns the path of the .vtp written.
    std::filesystem::path write(const OutputFrame& frame);

    const std::vector<SeriesEntry>& frames() const { return frames_; }
    const std::filesystem::path& directory() const { return dir_; }
    std::filesystem::path collection_path() const { return dir_ / (basename_ + ".pvd"); }

    /// Frames listed in a .pvd written by this class (std::runtime_error if it cannot be read).
    static std::vector<SeriesEntry> read_pvd(const std::filesystem::path& pvd);

private:
    std::filesystem::path dir_;
    std::string basename_;
    std::vector<SeriesEntry> frames_;
};

} // namespace mlsph
