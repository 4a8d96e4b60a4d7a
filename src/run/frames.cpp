#include "run/frames.hpp"

#include "io/io_detail.hpp"
#include "run/run_checkpoints.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace mlsph::run_detail {

void FrameSeries::open(const std::filesystem::path& dir, const OutputState* resume,
                       const std::filesystem::path& checkpoint) {
    const auto& f = spec_.output.formats;
    auto existing = [&](const char* ext) {
        std::vector<SeriesEntry> e;
        if (!resume)
            return e;
        for (std::size_t k = 0; k < resume->frame_times.size(); ++k) {
            const std::string file = io_detail::frame_stem(spec_.name, k) + ext;
            if (!std::filesystem::exists(dir / file))
                restart_error(checkpoint,
                              fmt::format("its frame {} is missing from the output directory "
                                          "'{}' (restart in the run's directory or give it "
                                          "with -o)",
                                          file, dir.string()));
            e.emplace_back(resume->frame_times[k], file);
        }
        return e;
    };
    if (std::find(f.begin(), f.end(), "vtk") != f.end())
        vtk_ = std::make_unique<VtkSeriesWriter>(dir, spec_.name, existing(".vtp"));
    if (std::find(f.begin(), f.end(), "hdf5") != f.end()) {
        auto e = existing(".h5");
        try {
            h5_ = std::make_unique<Hdf5SeriesWriter>(dir, spec_.name, std::move(e));
        } catch (const std::runtime_error& x) {
            if (!resume)
                throw;
            restart_error(checkpoint, std::string("a frame it lists cannot be read: ") + x.what());
        }
    }
    if (resume) {
        times_ = resume->frame_times;
        last_time_ = resume->last_frame_time;
    }
}

void FrameSeries::write(const OutputFrame& frame) {
    if (vtk_)
        vtk_->write(frame);
    if (h5_)
        h5_->write(frame);
    times_.push_back(frame.time);
    last_time_ = frame.time;
}

} // namespace mlsph::run_detail
