// The scene builder's checks of the probes against the scene (docs/case-files.md, [[probe.*]]).
#include "geometry/scene_setup.hpp"

#include "mlsph/geometry/wall_geometry.hpp"

namespace mlsph::scene_detail {

namespace {

template <int Dim>
void check_probe_point(const CaseSpec& spec, const Setup<Dim>& s,
                       const WallGeometry<Dim>& obstacles, const std::string& key,
                       const std::array<double, 3>& p) {
    Vec<Dim> x;
    for (int k = 0; k < Dim; ++k)
        x[k] = p[static_cast<std::size_t>(k)];
    const Real R = s.support_radius;
    auto where = [&](const std::string& what) {
        fail_key(spec, key, point_str<Dim>(x),
                 fmt::format("the probe lies {}: no fluid can come within its kernel support "
                             "(radius {} m), so it would read 0 for the whole run",
                             what, num(R)));
    };
    for (int k = 0; k < Dim; ++k) {
        const auto ku = static_cast<std::size_t>(k);
        if (s.domain.periodic[ku] && (x[k] < s.domain.box.lo[k] || x[k] > s.domain.box.hi[k]))
            fail_key(spec, key, point_str<Dim>(x),
                     fmt::format("the probe lies outside the periodic domain box in {} [{}, {}]; "
                                 "give its position inside the box",
                                 axis_name(k), num(s.domain.box.lo[k]), num(s.domain.box.hi[k])));
        if (s.tank.present && ((s.tank.wall_lo[ku] && x[k] < s.tank.box.lo[k] - R) ||
                               (s.tank.wall_hi[ku] && x[k] > s.tank.box.hi[k] + R)))
            where(fmt::format("outside the tank ({}) in {} [{}, {}], beyond its wall", s.tank.key,
                              axis_name(k), num(s.tank.box.lo[k]), num(s.tank.box.hi[k])));
    }
    if (!obstacles.empty() && obstacles.signed_distance(x) < -R)
        where(fmt::format("inside an obstacle, {} m from its surface",
                          num(-obstacles.signed_distance(x))));
}

} // namespace

template <int Dim>
void check_probes(const CaseSpec& spec, const Setup<Dim>& s) {
    WallGeometry<Dim> obstacles;
    for (const auto& r : s.obstacles) {
        if (r.polygon) {
            if constexpr (Dim == 2)
                obstacles.add_polygon(r.vertices);
        } else {
            obstacles.add_box(r.bbox);
        }
    }
    auto path = [](const char* kind, std::size_t i, const char* key) {
        return fmt::format("probe.{}[{}].{}", kind, i, key);
    };
    for (std::size_t i = 0; i < spec.point_probes.size(); ++i)
        check_probe_point(spec, s, obstacles, path("point", i, "position"),
                          spec.point_probes[i].position);
    for (std::size_t i = 0; i < spec.line_probes.size(); ++i) {
        check_probe_point(spec, s, obstacles, path("line", i, "start"), spec.line_probes[i].start);
        check_probe_point(spec, s, obstacles, path("line", i, "end"), spec.line_probes[i].end);
    }
    for (std::size_t i = 0; i < spec.segment_probes.size(); ++i) {
        check_probe_point(spec, s, obstacles, path("segment", i, "start"),
                          spec.segment_probes[i].start);
        check_probe_point(spec, s, obstacles, path("segment", i, "end"),
                          spec.segment_probes[i].end);
    }
}

template void check_probes<2>(const CaseSpec&, const Setup<2>&);
template void check_probes<3>(const CaseSpec&, const Setup<3>&);

} // namespace mlsph::scene_detail
