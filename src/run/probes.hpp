#pragma once
// The case's probes ([[probe.point]], [[probe.line]], [[probe.segment]]; docs/case-files.md):
// their CSV columns, their values at a step, and the start check of the wall-force faces.
#include "mlsph/case/case_error.hpp"
#include "mlsph/case/case_spec.hpp"
#include "mlsph/solver/shepard_probe.hpp"
#include "mlsph/solver/simulation.hpp"
#include "mlsph/solver/wall_load.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace mlsph::run_detail {

/// The probes' columns of the globals CSV, in the order probe_values gives them: per point
/// probe p and the velocity components, per line probe the height, per segment probe p.
std::vector<std::string> probe_columns(const CaseSpec& spec, int dimension);

template <int Dim>
Vec<Dim> probe_point(const std::array<double, 3>& x) {
    Vec<Dim> v;
    for (int k = 0; k < Dim; ++k)
        v[k] = x[static_cast<std::size_t>(k)];
    return v;
}

/// Appends the probes' values now to row, column by column as probe_columns names them.
template <int Dim, class Kernel>
void probe_values(const Simulation<Dim, Kernel>& sim, const CaseSpec& spec,
                  std::vector<double>& row) {
    const auto& ps = sim.particles();
    auto sample = [&](const Vec<Dim>& x, Real& p, Vec<Dim>& v) {
        const ProbeSample<Dim> s =
            shepard_probe(ps, sim.kernel(), sim.domain(), x, sim.settings().dx);
        p = s.pressure;
        v = s.velocity;
    };
    for (const auto& pr : spec.point_probes) {
        Real p;
        Vec<Dim> v;
        sample(probe_point<Dim>(pr.position), p, v);
        row.push_back(p);
        for (int k = 0; k < Dim; ++k)
            row.push_back(v[k]);
    }
    // A line probe's height: the furthest fluid particle along the line within h of it, plus
    // dx/2 (its own half spacing), at most the line's length.
    for (const auto& lp : spec.line_probes) {
        const Vec<Dim> a = probe_point<Dim>(lp.start), b = probe_point<Dim>(lp.end);
        const Vec<Dim> u = b - a;
        const Real L = u.norm();
        const Vec<Dim> e = u / L;
        Real height = 0.0;
        for (Index i = 0; i < ps.size(); ++i) {
            if (ps.kind[i] != ParticleKind::Fluid)
                continue;
            const Vec<Dim> d = ps.position[i] - a;
            const Real s = d.dot(e);
            if (s < 0.0 || s > L)
                continue;
            if ((d - s * e).norm() <= sim.settings().h)
                height = std::max(height, s + 0.5 * spec.spacing);
        }
        row.push_back(std::min(height, L));
    }
    for (const auto& sp : spec.segment_probes) {
        const Vec<Dim> a = probe_point<Dim>(sp.start), b = probe_point<Dim>(sp.end);
        if constexpr (Dim == 2)
            if (sp.method == SegmentMethod::WallForce) { // the reader allows it in 2D only
                row.push_back(wall_face_pressure(sim, a, b));
                continue;
            }
        // A sensor face: the mean of the point value at points at most dx/2 apart along the
        // segment, ends included (a dry point counts as 0, as a dry sensor reads 0).
        const int n = 1 + static_cast<int>(std::ceil((b - a).norm() / (0.5 * spec.spacing)));
        Real sum = 0.0;
        for (int m = 0; m <= n; ++m) {
            Real p;
            Vec<Dim> v;
            sample(a + (b - a) * (static_cast<Real>(m) / n), p, v);
            sum += p;
        }
        row.push_back(sum / (n + 1));
    }
}

/// A wall-force face must lie along a wall surface (docs/case-files.md, [[probe.segment]]):
/// CaseError naming each one that does not.
template <int Dim, class Kernel>
void check_segment_probes(const Simulation<Dim, Kernel>& sim, const CaseSpec& spec) {
    std::vector<Diagnostic> bad;
    for (std::size_t k = 0; k < spec.segment_probes.size(); ++k) {
        const auto& sp = spec.segment_probes[k];
        if constexpr (Dim == 2) {
            if (sp.method != SegmentMethod::WallForce)
                continue;
            if (!wall_face_along_wall(sim, probe_point<2>(sp.start), probe_point<2>(sp.end)))
                bad.push_back({spec.source_file, 0, fmt::format("probe.segment[{}].method", k),
                               "\"wall_force\"",
                               fmt::format("the face '{}' must lie along a wall surface, "
                                           "within dx/2 of it",
                                           sp.name)});
        }
    }
    if (!bad.empty())
        throw CaseError(bad);
}

} // namespace mlsph::run_detail
