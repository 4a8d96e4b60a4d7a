#pragma once
// WallGeometry: the solid regions of a scene as a list of primitives (axis-aligned boxes in 2D
// and 3D, simple polygons in 2D), with the exact signed distance of their union, the outward
// normal and the push-out used as the no-penetration guarantee. Header-only and free of CGAL:
// it is evaluated for every fluid particle after every position update.
//
// Sign convention: negative inside a solid, positive in the fluid. The signed distance of the
// union is the minimum over the primitives (exact outside the solids and exact inside a single
// primitive; inside an overlap of two primitives it is the deeper of the two penetrations).
#include "mlsph/core/types.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <vector>

namespace mlsph {

template <int Dim>
class WallGeometry {
    static_assert(Dim == 2 || Dim == 3, "WallGeometry is defined for 2D and 3D");

public:
    using VecD = Vec<Dim>;

    /// An axis-aligned solid box [lo, hi].
    struct BoxPrimitive {
        VecD lo;
        VecD hi;
    };

    /// A simple polygon (2D only); edges[k] = vertices[k+1] - vertices[k] (cyclic).
    struct PolygonPrimitive {
        std::vector<Vec2d> vertices;
        std::vector<Vec2d> edges;
        std::vector<Real> inv_edge_len2; ///< 1 / |edge|^2 (0 for a degenerate edge)
        Real orientation = 1.0;          ///< +1 counter-clockwise, -1 clockwise
        Vec2d lo = Vec2d::Zero();        ///< bounding box
        Vec2d hi = Vec2d::Zero();
    };

    static constexpr Real infinity = std::numeric_limits<Real>::infinity();

    /// Adds a solid box; lo <= hi in every direction.
    void add_box(const VecD& lo, const VecD& hi) {
        if (!((lo.array() <= hi.array()).all()))
            throw std::invalid_argument("WallGeometry::add_box: lo must not exceed hi");
        boxes_.push_back(BoxPrimitive{lo, hi});
    }
    void add_box(const Box<Dim>& b) { add_box(b.lo, b.hi); }

    /// Adds a solid simple polygon (at least 3 vertices, either orientation; 2D only). The
    /// polygon is not checked for simplicity here (the scene builder does that with CGAL).
    void add_polygon(const std::vector<Vec2d>& vertices) requires(Dim == 2) {
        if (vertices.size() < 3)
            throw std::invalid_argument("WallGeometry::add_polygon: fewer than 3 vertices");
        PolygonPrimitive p;
        p.vertices = vertices;
        const std::size_t n = vertices.size();
        p.edges.resize(n);
        p.inv_edge_len2.resize(n);
        p.lo = p.hi = vertices[0];
        Real area2 = 0.0;
        for (std::size_t k = 0; k < n; ++k) {
            const Vec2d& a = vertices[k];
            const Vec2d& b = vertices[(k + 1) % n];
            p.edges[k] = b - a;
            const Real l2 = p.edges[k].squaredNorm();
            p.inv_edge_len2[k] = l2 > 0.0 ? 1.0 / l2 : 0.0;
            area2 += a.x() * b.y() - b.x() * a.y();
            p.lo = p.lo.cwiseMin(a);
            p.hi = p.hi.cwiseMax(a);
        }
        if (area2 == 0.0)
            throw std::invalid_argument("WallGeometry::add_polygon: polygon has zero area");
        p.orientation = area2 > 0.0 ? 1.0 : -1.0;
        polygons_.push_back(std::move(p));
    }

    bool empty() const { return boxes_.empty() && polygons_.empty(); }
    std::size_t size() const { return boxes_.size() + polygons_.size(); }
    const std::vector<BoxPrimitive>& boxes() const { return boxes_; }
    const std::vector<PolygonPrimitive>& polygons() const { return polygons_; }
    void clear() {
        boxes_.clear();
        polygons_.clear();
    }

    /// Bounding box of all primitives (lo = +inf, hi = -inf when empty).
    Box<Dim> bounding_box() const {
        Box<Dim> b;
        b.lo.setConstant(infinity);
        b.hi.setConstant(-infinity);
        for (const auto& q : boxes_) {
            b.lo = b.lo.cwiseMin(q.lo);
            b.hi = b.hi.cwiseMax(q.hi);
        }
        if constexpr (Dim == 2) {
            for (const auto& q : polygons_) {
                b.lo = b.lo.cwiseMin(q.lo);
                b.hi = b.hi.cwiseMax(q.hi);
            }
        }
        return b;
    }

    /// Signed distance to the union of the solids: < 0 inside, > 0 in the fluid, +inf if empty.
    Real signed_distance(const VecD& x) const { return nearest(x, infinity).distance; }

    /// Unit normal pointing out of the nearest solid (into the fluid); zero if empty.
    VecD outward_normal(const VecD& x) const {
        VecD n;
        distance_and_normal(x, n);
        return n;
    }

    /// Signed distance and outward normal of the nearest solid in one pass.
    Real distance_and_normal(const VecD& x, VecD& normal) const {
        const Hit h = nearest(x, infinity);
        if (h.primitive < 0) {
            normal.setZero();
            return h.distance;
        }
        VecD p;
        project(h, x, p, normal);
        return h.distance;
    }

    /// If signed_distance(x) < margin, moves x to the nearest point with signed distance >= margin
    /// and returns true. Where primitives meet (corners) the projection is repeated, at most
    /// max_push_iterations times. A point already within a relative 1e-10 of the margin is left
    /// alone (round-off of an earlier push).
    bool push_out(VecD& x, Real margin) const {
        const Real tol = 1e-10 * std::abs(margin);
        bool moved = false;
        for (int it = 0; it < max_push_iterations; ++it) {
            const Hit h = nearest(x, margin - tol);
            if (h.primitive < 0 || h.distance >= margin - tol)
                return moved;
            VecD p, n;
            project(h, x, p, n);
            x = p + margin * n;
            moved = true;
        }
        return moved;
    }

    static constexpr int max_push_iterations = 4 * Dim;

private:
    /// Nearest primitive: index into boxes_ (>= 0 and < boxes_.size()) or polygons_ (offset by
    /// boxes_.size()); -1 if none is closer than the cap. For a polygon, also the nearest edge.
    struct Hit {
        Real distance = infinity;
        int primitive = -1;
        int edge = -1;
        Real t = 0.0; ///< parameter of the nearest point on the edge
        bool inside = false;
    };

    /// Squared distance from x to the polygon's bounding box (0 inside it).
    static Real bbox_distance2(const PolygonPrimitive& p, const Vec2d& x) {
        Real d2 = 0.0;
        for (int k = 0; k < 2; ++k) {
            const Real q = std::max(p.lo[k] - x[k], x[k] - p.hi[k]);
            if (q > 0.0)
                d2 += q * q;
        }
        return d2;
    }

    /// Exact signed distance to a polygon: nearest edge point, inside by the crossing number.
    static void polygon_signed_distance(const PolygonPrimitive& p, const Vec2d& x, Hit& h) {
        const std::size_t n = p.vertices.size();
        Real best2 = infinity;
        int best_edge = 0;
        Real best_t = 0.0;
        bool inside = false;
        for (std::size_t k = 0; k < n; ++k) {
            const Vec2d& a = p.vertices[k];
            const Vec2d& e = p.edges[k];
            const Vec2d w = x - a;
            const Real t = std::clamp(w.dot(e) * p.inv_edge_len2[k], Real(0), Real(1));
            const Real d2 = (w - t * e).squaredNorm();
            if (d2 < best2) {
                best2 = d2;
                best_edge = static_cast<int>(k);
                best_t = t;
            }
            // Crossing number: the edge straddles the horizontal line through x (half-open in y)
            // and crosses it to the right of x.
            const Real by = a.y() + e.y();
            if ((a.y() > x.y()) != (by > x.y())) {
                const Real xc = a.x() + e.x() * (x.y() - a.y()) / e.y();
                if (x.x() < xc)
                    inside = !inside;
            }
        }
        const Real d = std::sqrt(best2);
        h.distance = inside ? -d : d;
        h.edge = best_edge;
        h.t = best_t;
        h.inside = inside;
    }

    Hit nearest(const VecD& x, Real cap) const {
        Hit best;
        best.distance = cap;
        for (std::size_t i = 0; i < boxes_.size(); ++i) {
            const BoxPrimitive& b = boxes_[i];
            // Early out without a square root: the distance is at least the largest per-axis
            // excess over the box.
            Real q[Dim];
            Real qmax = std::max(b.lo[0] - x[0], x[0] - b.hi[0]);
            q[0] = qmax;
            for (int k = 1; k < Dim; ++k) {
                q[k] = std::max(b.lo[k] - x[k], x[k] - b.hi[k]);
                qmax = std::max(qmax, q[k]);
            }
            if (qmax >= best.distance)
                continue;
            Real d = qmax;
            if (qmax > 0.0) {
                Real out2 = 0.0;
                for (int k = 0; k < Dim; ++k) {
                    const Real qp = std::max(q[k], Real(0));
                    out2 += qp * qp;
                }
                d = std::sqrt(out2);
            }
            if (d < best.distance) {
                best.distance = d;
                best.primitive = static_cast<int>(i);
            }
        }
        if constexpr (Dim == 2) {
            const int offset = static_cast<int>(boxes_.size());
            for (std::size_t i = 0; i < polygons_.size(); ++i) {
                const PolygonPrimitive& p = polygons_[i];
                // Outside its bounding box a polygon is at least that far away.
                if (best.distance > 0.0 && best.distance < infinity &&
                    bbox_distance2(p, x) >= best.distance * best.distance)
                    continue;
                Hit h;
                polygon_signed_distance(p, x, h);
                if (h.distance < best.distance) {
                    best = h;
                    best.primitive = offset + static_cast<int>(i);
                }
            }
        }
        return best;
    }

    /// Nearest surface point p of primitive h.primitive and the outward unit normal there.
    void project(const Hit& h, const VecD& x, VecD& p, VecD& n) const {
        if (h.primitive < static_cast<int>(boxes_.size())) {
            const BoxPrimitive& b = boxes_[static_cast<std::size_t>(h.primitive)];
            if (h.distance > 0.0) {
                p = x.cwiseMax(b.lo).cwiseMin(b.hi);
                n = (x - p) / h.distance;
                return;
            }
            // Inside (or on) the box: leave through the nearest face.
            int kbest = 0;
            Real qbest = -infinity;
            bool upper = true;
            for (int k = 0; k < Dim; ++k) {
                const Real ql = b.lo[k] - x[k];
                const Real qh = x[k] - b.hi[k];
                if (qh > qbest) {
                    qbest = qh;
                    kbest = k;
                    upper = true;
                }
                if (ql > qbest) {
                    qbest = ql;
                    kbest = k;
                    upper = false;
                }
            }
            p = x;
            p[kbest] = upper ? b.hi[kbest] : b.lo[kbest];
            n.setZero();
            n[kbest] = upper ? 1.0 : -1.0;
            return;
        }
        if constexpr (Dim != 2) {
            p = x; // unreachable: polygons exist only in 2D
            n.setZero();
        } else {
            const PolygonPrimitive& q =
                polygons_[static_cast<std::size_t>(h.primitive) - boxes_.size()];
            const auto k = static_cast<std::size_t>(h.edge);
            const Vec2d& e = q.edges[k];
            p = q.vertices[k] + h.t * e;
            const Vec2d r = x - p;
            const Real d = r.norm();
            if (d > 1e-14 * (e.norm() + std::abs(x.x()) + std::abs(x.y()))) {
                n = h.inside ? Vec2d(-r / d) : Vec2d(r / d);
            } else {
                // On the edge: its outward normal (right of the edge for a counter-clockwise
                // polygon).
                n = q.orientation * Vec2d(e.y(), -e.x()).normalized();
            }
        }
    }

    std::vector<BoxPrimitive> boxes_;
    std::vector<PolygonPrimitive> polygons_;
};

} // namespace mlsph
