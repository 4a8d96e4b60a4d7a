#include "run/run_checkpoints.hpp"

#include <fstream>
#include <sstream>

namespace mlsph::run_detail {

void restart_error(const std::filesystem::path& checkpoint, const std::string& what) {
    throw CheckpointError(fmt::format("checkpoint '{}': {}", checkpoint.string(), what));
}

CheckpointWriter::CheckpointWriter(const CaseSpec& spec, const RunOptions& options,
                                   std::filesystem::path directory)
    : spec_(spec), options_(options), directory_(std::move(directory)),
      case_text_(options.case_text), last_(Clock::now()) {
    if (case_text_.empty()) {
        std::ifstream in(spec_.source_file, std::ios::binary);
        std::ostringstream ss;
        ss << in.rdbuf();
        case_text_ = ss.str();
    }
}

std::filesystem::path CheckpointWriter::checkpoint() const {
    return checkpoint_path(directory_, spec_.name);
}

std::filesystem::path CheckpointWriter::last_good() const {
    return last_good_path(directory_, spec_.name);
}

bool CheckpointWriter::periodic_due(std::int64_t steps) const {
    const CheckpointSpec& c = spec_.checkpoint;
    return (c.every_steps > 0 && steps % c.every_steps == 0) ||
           (c.every_seconds > 0.0 &&
            std::chrono::duration<double>(Clock::now() - last_).count() >= c.every_seconds);
}

bool CheckpointWriter::wanted_at_end() const {
    const CheckpointSpec& c = spec_.checkpoint;
    return (c.every_steps > 0 || c.every_seconds > 0.0) && c.at_end;
}

CheckpointCase CheckpointWriter::header(std::string reason) const {
    CheckpointCase h;
    h.case_text = case_text_;
    h.case_source = spec_.source_file;
    h.overrides = options_.case_overrides;
    h.reason = std::move(reason);
    return h;
}

} // namespace mlsph::run_detail
