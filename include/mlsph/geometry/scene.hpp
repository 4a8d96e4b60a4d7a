#pragma once
// Scene: a CaseSpec turned into particles (fluid and wall) on one lattice, plus the solid wall
// geometry used for the no-penetration push-out. See docs/geometry.md.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/core/domain.hpp"
#include "mlsph/core/particle_set.hpp"
#include "mlsph/core/types.hpp"
#include "mlsph/geometry/wall_geometry.hpp"

#include <vector>

namespace mlsph {

template <int Dim>
struct Scene {
    /// Fluid particles first, grouped by fluid in the order of spec.fluids (within a fluid:
    /// region by region, lattice order), then the wall particles (tank walls, then obstacles).
    /// id[i] == i at construction.
    ParticleSet<Dim> particles;
    /// Tank wall slabs (one box per walled side, layers * dx thick) and every obstacle.
    WallGeometry<Dim> walls;
    std::vector<Index> fluid_counts; ///< fluid particles per entry of spec.fluids
    Index wall_count = 0;            ///< wall particles (fluid id -1, kind Wall)
    Box<Dim> bounds;                 ///< bounding box of all particle positions
    double estimated_bytes = 0.0;    ///< memory estimate of the run for the built particle count
    Domain<Dim> domain;              ///< periodic box and flags (all false: open space)

    Real spacing = 0.0;                         ///< dx
    int wall_layers = 0;                        ///< layers of the tank walls actually built
    Vec<Dim> lattice_origin = Vec<Dim>::Zero(); ///< lattice points at origin + (i + 1/2) dx

    Index fluid_count() const { return particles.size() - wall_count; }
};

/// The memory estimate used by the check before allocation (also for a dry run).
struct SceneEstimate {
    double particles = 0.0;          ///< fluid region volumes / dx^Dim plus the wall layers
    double neighbours = 0.0;         ///< volume of the support ball / dx^Dim
    double bytes_per_particle = 0.0; ///< 400 + 40 * neighbours
    double bytes = 0.0;              ///< particles * bytes_per_particle
};

/// Estimates the particle count and memory of spec without building anything. Throws the same
/// errors as build_scene for an invalid spacing, dimension or tank.
template <int Dim>
SceneEstimate estimate_scene(const CaseSpec& spec);

/// Builds the particles and the wall geometry of spec (spec.dimension must equal Dim). Throws
/// mlsph::CaseError (mlsph/case/case_error.hpp) naming the file, line and key of the offending
/// region when the case is too large for spec.max_memory_gib (key particles.spacing), two fluids
/// overlap, a fluid overlaps a wall or obstacle, a fluid lies outside the tank or the periodic
/// box ("fluid outside every wall"), or a region holds no lattice point.
template <int Dim>
Scene<Dim> build_scene(const CaseSpec& spec);

extern template SceneEstimate estimate_scene<2>(const CaseSpec&);
extern template SceneEstimate estimate_scene<3>(const CaseSpec&);
extern template Scene<2> build_scene<2>(const CaseSpec&);
extern template Scene<3> build_scene<3>(const CaseSpec&);

} // namespace mlsph
