#include "run/probes.hpp"

namespace mlsph::run_detail {

std::vector<std::string> probe_columns(const CaseSpec& spec, int dimension) {
    const char* axis[] = {"x", "y", "z"};
    std::vector<std::string> cols;
    for (const auto& p : spec.point_probes) {
        cols.push_back("p_" + p.name);
        for (int k = 0; k < dimension; ++k)
            cols.push_back(std::string("v") + axis[k] + "_" + p.name);
    }
    for (const auto& l : spec.line_probes)
        cols.push_back("height_" + l.name);
    for (const auto& sp : spec.segment_probes)
        cols.push_back("p_" + sp.name);
    return cols;
}

} // namespace mlsph::run_detail
