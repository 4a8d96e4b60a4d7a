// OutputFrame: field registration and the finiteness check run before every write.
#include "mlsph/io/output_frame.hpp"

#include "mlsph/io/names.hpp"

#include <cmath>
#include <sstream>

namespace mlsph {

namespace {

// The name rule of mlsph/io/names.hpp, less the names the VTK files use themselves.
bool valid_field_name(const std::string& name) {
    return valid_name(name) && name != "points" && name != "connectivity";
}

void check_new_field(const OutputFrame& fr, const std::string& name, std::size_t n) {
    if (name == "points" || name == "connectivity")
        throw std::invalid_argument("OutputFrame: field name '" + name + "' is reserved");
    if (!valid_field_name(name))
        throw std::invalid_argument("OutputFrame: invalid field name '" + name +
                                    "' (use letters, digits, '_', '-', '.')");
    if (fr.find(name) != nullptr)
        throw std::invalid_argument("OutputFrame: field '" + name + "' added twice");
    if (n != fr.points.size())
        throw std::invalid_argument("OutputFrame: field '" + name + "' has " + std::to_string(n) +
                                    " values for " + std::to_string(fr.points.size()) +
                                    " points (set the points first)");
}

[[noreturn]] void throw_non_finite(const std::string& what, std::size_t particle, int comp,
                                   int ncomp, double value, double time) {
    std::ostringstream os;
    os.precision(17);
    os << "output: non-finite value " << value << " in " << what << " at particle " << particle;
    if (ncomp > 1)
        os << " (component " << comp << ")";
    os << " at time " << time;
    throw std::runtime_error(os.str());
}

} // namespace

void OutputFrame::add_scalar(std::string name, std::span<const double> values) {
    check_new_field(*this, name, values.size());
    OutputField f;
    f.name = std::move(name);
    f.components = 1;
    f.type = FieldType::Float64;
    f.f64.assign(values.begin(), values.end());
    fields.push_back(std::move(f));
}

void OutputFrame::add_vector(std::string name, std::span<const std::array<double, 3>> values) {
    check_new_field(*this, name, values.size());
    OutputField f;
    f.name = std::move(name);
    f.components = 3;
    f.type = FieldType::Float64;
    f.f64.reserve(3 * values.size());
    for (const auto& v : values)
        f.f64.insert(f.f64.end(), v.begin(), v.end());
    fields.push_back(std::move(f));
}

void OutputFrame::add_int(std::string name, std::span<const std::int32_t> values) {
    check_new_field(*this, name, values.size());
    OutputField f;
    f.name = std::move(name);
    f.components = 1;
    f.type = FieldType::Int32;
    f.i32.assign(values.begin(), values.end());
    fields.push_back(std::move(f));
}

const OutputField* OutputFrame::find(std::string_view name) const {
    for (const auto& f : fields)
        if (f.name == name)
            return &f;
    return nullptr;
}

void OutputFrame::check_finite() const {
    if (!std::isfinite(time))
        throw std::runtime_error("output: non-finite frame time at step " + std::to_string(step));
    for (std::size_t i = 0; i < points.size(); ++i)
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(points[i][static_cast<std::size_t>(c)]))
                throw_non_finite("points (position)", i, c, 3,
                                 points[i][static_cast<std::size_t>(c)], time);
    for (const auto& f : fields) {
        if (!valid_field_name(f.name))
            throw std::invalid_argument("OutputFrame: invalid or reserved field name '" + f.name +
                                        "'");
        if (f.components != 1 && f.components != 3)
            throw std::invalid_argument("OutputFrame: field '" + f.name + "' has " +
                                        std::to_string(f.components) + " components (1 or 3)");
        const std::size_t nc = static_cast<std::size_t>(f.components);
        const std::size_t nvals = f.type == FieldType::Float64 ? f.f64.size() : f.i32.size();
        if (nvals != nc * points.size() ||
            (f.type == FieldType::Float64 ? !f.i32.empty() : !f.f64.empty()))
            throw std::invalid_argument("OutputFrame: field '" + f.name + "' has " +
                                        std::to_string(nvals) + " values for " +
                                        std::to_string(points.size()) + " points x " +
                                        std::to_string(nc) + " components");
        if (f.type != FieldType::Float64)
            continue;
        for (std::size_t k = 0; k < f.f64.size(); ++k)
            if (!std::isfinite(f.f64[k]))
                throw_non_finite("field '" + f.name + "'", k / nc, static_cast<int>(k % nc),
                                 f.components, f.f64[k], time);
    }
    for (std::size_t a = 0; a < fields.size(); ++a)
        for (std::size_t b = a + 1; b < fields.size(); ++b)
            if (fields[a].name == fields[b].name)
                throw std::invalid_argument("OutputFrame: field '" + fields[a].name +
                                            "' appears twice");
}

} // namespace mlsph
