#pragma once
// One output frame: the particle positions (always 3D; a 2D run is padded with z = 0) and a list
// of named per-particle fields. The writers (VtkSeriesWriter, Hdf5SeriesWriter) take a frame and
// never see a ParticleSet, so the solver can add its own diagnostics with add_scalar / add_vector
// / add_int before writing. Every writer calls check_finite() before it creates any file.
#include "mlsph/core/particle_set.hpp"
#include "mlsph/core/types.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mlsph {

enum class FieldType { Float64, Int32 };

/// A named per-particle array. Values are stored tuple by tuple (x0 y0 z0 x1 y1 z1 ...) in
/// `f64` (type Float64) or `i32` (type Int32); the other vector is empty.
struct OutputField {
    std::string name;
    int components = 1; ///< 1 (scalar) or 3 (vector; 2D vectors are padded with 0)
    FieldType type = FieldType::Float64;
    std::vector<double> f64;
    std::vector<std::int32_t> i32;

    /// Number of tuples (particles) held.
    std::size_t tuples() const {
        const std::size_t n = type == FieldType::Float64 ? f64.size() : i32.size();
        return n / static_cast<std::size_t>(components);
    }
};

class OutputFrame {
public:
    double time = 0.0;
    std::int64_t step = 0;
    std::vector<std::array<double, 3>> points;
    std::vector<OutputField> fields;

    std::size_t size() const { return points.size(); }

    /// Adds a field; `values.size()` must equal the number of points, the name must be new,
    /// non-empty, made of [A-Za-z0-9_.-] and not "points" or "connectivity" (std::invalid_argument
    /// otherwise). Set `points` first.
    void add_scalar(std::string name, std::span<const double> values);
    void add_vector(std::string name, std::span<const std::array<double, 3>> values);
    void add_int(std::string name, std::span<const std::int32_t> values);

    /// Adds a vector field from Eigen vectors of dimension 2 or 3 (2D is padded with z = 0).
    template <int D>
    void add_vector(std::string name, const std::vector<Vec<D>>& values) {
        static_assert(D == 2 || D == 3, "OutputFrame::add_vector: dimension must be 2 or 3");
        std::vector<std::array<double, 3>> v(values.size());
        for (std::size_t i = 0; i < values.size(); ++i)
            v[i] = {values[i][0], values[i][1], D == 3 ? values[i][D - 1] : 0.0};
        add_vector(std::move(name), std::span<const std::array<double, 3>>(v));
    }

    /// The field called `name`, or nullptr.
    const OutputField* find(std::string_view name) const;

    /// Throws std::runtime_error naming the field (or "points"), the particle index and the
    /// time if any coordinate or Float64 value is NaN or infinite, or if the time is not finite.
    /// Also throws std::invalid_argument if a field's size does not match the point count.
    void check_finite() const;
};

/// Builds a frame from a particle set. Known field names: velocity (vector), density, pressure,
/// mass, volume (Float64 scalars), fluid, kind (Int32; kind 0 = fluid, 1 = wall), id (Int32: the
/// stable particle id; std::out_of_range if an id does not fit in 32 bits). "position" is
/// accepted and ignored (positions are always written as the points). Any other name:
/// std::invalid_argument naming it. With include_walls == false only fluid particles are kept.
template <int Dim>
OutputFrame make_frame(const ParticleSet<Dim>& ps, double time, std::int64_t step,
                       const std::vector<std::string>& fields, bool include_walls) {
    static_assert(Dim == 2 || Dim == 3, "make_frame: dimension must be 2 or 3");
    // Validate names first so that a typo is reported before any work.
    static constexpr std::string_view known[] = {
        "position", "velocity", "density", "pressure", "mass", "volume", "fluid", "kind", "id"};
    for (const auto& f : fields) {
        bool ok = false;
        for (auto k : known)
            ok = ok || f == k;
        if (!ok)
            throw std::invalid_argument("make_frame: unknown output field '" + f +
                                        "' (known: position, velocity, density, pressure, mass, "
                                        "volume, fluid, kind, id)");
    }
    std::vector<std::size_t> sel;
    sel.reserve(static_cast<std::size_t>(ps.size()));
    for (std::size_t i = 0; i < static_cast<std::size_t>(ps.size()); ++i)
        if (include_walls || ps.kind[i] == ParticleKind::Fluid)
            sel.push_back(i);

    OutputFrame fr;
    fr.time = time;
    fr.step = step;
    fr.points.resize(sel.size());
    for (std::size_t k = 0; k < sel.size(); ++k) {
        const auto& x = ps.position[sel[k]];
        fr.points[k] = {x[0], x[1], Dim == 3 ? x[Dim - 1] : 0.0};
    }
    auto scalar = [&](const std::string& name, const std::vector<Real>& src) {
        std::vector<double> v(sel.size());
        for (std::size_t k = 0; k < sel.size(); ++k)
            v[k] = src[sel[k]];
        fr.add_scalar(name, v);
    };
    for (const auto& f : fields) {
        if (f == "position" || fr.find(f) != nullptr)
            continue;
        if (f == "velocity") {
            std::vector<std::array<double, 3>> v(sel.size());
            for (std::size_t k = 0; k < sel.size(); ++k) {
                const auto& u = ps.velocity[sel[k]];
                v[k] = {u[0], u[1], Dim == 3 ? u[Dim - 1] : 0.0};
            }
            fr.add_vector(f, v);
        } else if (f == "density") {
            scalar(f, ps.density);
        } else if (f == "pressure") {
            scalar(f, ps.pressure);
        } else if (f == "mass") {
            scalar(f, ps.mass);
        } else if (f == "volume") {
            scalar(f, ps.volume);
        } else {
            std::vector<std::int32_t> v(sel.size());
            for (std::size_t k = 0; k < sel.size(); ++k) {
                const std::size_t i = sel[k];
                if (f == "fluid") {
                    v[k] = ps.fluid[i];
                } else if (f == "kind") {
                    v[k] = static_cast<std::int32_t>(ps.kind[i]);
                } else { // id
                    const std::int64_t id = ps.id[i];
                    if (id < std::numeric_limits<std::int32_t>::min() ||
                        id > std::numeric_limits<std::int32_t>::max())
                        throw std::out_of_range("make_frame: particle id " + std::to_string(id) +
                                                " does not fit the Int32 'id' output field");
                    v[k] = static_cast<std::int32_t>(id);
                }
            }
            fr.add_int(f, v);
        }
    }
    return fr;
}

} // namespace mlsph
