#pragma once
// CaseSpec: a case file as plain, validated data (SI units). Produced by the case parser
// (src/case), consumed by the scene builder and the solver. Holds no TOML types, so the
// numerical core never sees the parser. Every field has the default the docs state
// (docs/case-files.md); the parser fills what the file gives and checks ranges.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mlsph {

/// The tank's sides, one table for the reader, the scene builder and the runner's warnings: entry
/// 2 k + hi is the side facing -axis k (hi = 0) or +axis k (hi = 1), by its word and by its axis.
inline constexpr std::array<std::string_view, 6> tank_side_words{"left",   "right", "bottom",
                                                                 "top",    "back",  "front"};
inline constexpr std::array<std::string_view, 6> tank_side_axes{"-x", "+x", "-y", "+y", "-z", "+z"};

enum class KernelType { CubicSpline, WendlandC2, QuinticSpline };
enum class MlsWeighting { Classical /* W, eq. (6) */, VolumeWeighted /* W_V, eq. (5) */ };
/// Full and Diffuse: the MLS derivative variants. Kernel: the plain-kernel baseline, not MLS:
/// N_j = V_j W_j, grad N_j = V_j grad W_j (docs/formulation.md, "The plain-kernel baseline").
enum class MlsDerivative { Full, Diffuse, Kernel };
enum class WallCondition { FreeSlip, NoSlip };
enum class StabilisationMode { Stabilised, Paper };
/// The viscous force: the paper's nested MLS gradients (stress (11) in momentum (9)), the
/// pairwise Laplacian of Morris, Fox & Zhu (1997), eq. (8), or that Laplacian divided by the
/// discrete second moment of the kernel gradient (docs/formulation.md, Sec. 4).
enum class ViscousOperator { Mls, Morris, MorrisNormalised };
/// time.integrator: the paper's explicit midpoint predictor-corrector (two rate evaluations a
/// step) or the predict-evaluate-correct scheme whose predictor reuses the last step's midpoint
/// rates (one evaluation a step; docs/formulation.md, "Time integration").
enum class TimeIntegrator { Midpoint, Pec };

/// A source location in a case file, kept so that late checks (geometry) can still name it.
struct SourceRef {
    std::string file;
    int line = 0;
    std::string key; ///< dotted path, e.g. "fluid[1].region[0].box.max"
};

/// A closed region: either an axis-aligned box or a simple polygon (2D only).
struct RegionSpec {
    enum class Shape { Box, Polygon } shape = Shape::Box;
    std::array<double, 3> box_min{0, 0, 0};
    std::array<double, 3> box_max{0, 0, 0};
    std::vector<std::array<double, 2>> polygon; ///< vertices, counter-clockwise or not
    SourceRef where;
    /// Fluid regions only: initial velocity, one expression of x, y[, z] per component (empty:
    /// the fluid's initial_velocity), and initial pressure above the fluid's background
    /// pressure (empty: none). Checked by the reader, evaluated by the scene builder.
    std::vector<std::string> velocity;
    std::string pressure;
    /// Fluid regions only: the region keeps only the lattice points where this expression of
    /// x, y[, z] is non-zero (e.g. "x^2 + y^2 < 1" cuts a disc from a box); empty: all.
    std::string inside;
    SourceRef velocity_where, pressure_where, inside_where;
};

struct EosSpec {
    double gamma = 7.0;
    /// Exactly one of sound_speed / bulk_modulus is given in the file; the parser fills the
    /// other: B = rho0 c0^2 / gamma (gauge Tait form, eq. (12) minus the atmosphere).
    double sound_speed = 0.0;  ///< c0 [m/s]
    double bulk_modulus = 0.0; ///< B [Pa]
    double background_pressure =
        0.0; ///< added to the gauge pressure (0 = free surface traction-free)
};

struct FluidSpec {
    std::string name;
    double density = 1000.0; ///< rest density rho0 [kg/m3]
    double viscosity = 0.0;  ///< dynamic viscosity mu [Pa s]
    EosSpec eos;
    std::vector<RegionSpec> regions;
    std::array<double, 3> initial_velocity{0, 0, 0};
    /// Initial pressure: hydrostatic from the fluid's top (true) or zero (false).
    bool hydrostatic_init = true;
    SourceRef where;
};

struct WallSpec {
    /// A tank: the box [min, max] whose walls are the sides listed (left/right/bottom/top in 2D;
    /// plus front/back in 3D). Walls are built outside the box.
    std::optional<RegionSpec> tank;
    std::vector<std::string> tank_sides{"left", "right", "bottom"};
    /// Solid obstacles (boxes or polygons) filled with wall particles.
    std::vector<RegionSpec> obstacles;
    int layers = 0; ///< 0 = enough layers to fill the kernel support
    WallCondition condition = WallCondition::FreeSlip;
    /// Adami-style extrapolated wall pressure is clipped below at this value (Pa).
    double pressure_floor = 0.0;
};

struct DomainSpec {
    /// Optional periodic box; a periodic direction wraps positions and neighbours.
    std::optional<RegionSpec> box;
    std::array<bool, 3> periodic{false, false, false};
};

struct StabilisationSpec {
    StabilisationMode mode = StabilisationMode::Stabilised;
    double bulk_viscosity = 0.05; ///< alpha in q = -alpha rho c0 h div v (added to p)
    /// alpha of Monaghan's (1992) pairwise artificial viscosity; 0 = off. Unlike the MLS bulk
    /// viscosity it sees the pairwise modes that consistent MLS gradients miss.
    double artificial_viscosity = 0.05;
    /// alpha of the same pairwise viscosity on the velocities reconstructed to the pair's
    /// midpoint with limited MLS gradients (Frontiere, Raskin & Owen 2017): a linear velocity
    /// field feels none of it, the odd-even modes the MLS gradient misses all of it; 0 = off.
    double reconstructed_viscosity = 0.0;
    /// The fluid stress uses max(p, 0) and the density is kept at or above that of zero gauge
    /// pressure: a free-surface liquid cannot take tension.
    bool tension_clip = true;
    double density_diffusion = 0.1;  ///< delta of delta-SPH (Antuono et al. 2010); 0 = off
    /// Density diffusion also across fluid interfaces, on the pressure (continuous there)
    /// instead of the density (which jumps): docs/formulation.md, "Density diffusion".
    bool density_diffusion_interfaces = false;
    int density_reinit_interval = 0; ///< MLS density re-initialisation every N steps; 0 = off
    double shifting = 1.0;           ///< particle shifting coefficient A; 0 = off
};

struct TimeSpec {
    double end_time = 1.0;
    double cfl = 0.25;          ///< acoustic: dt <= cfl h / (c0 + |v|max)
    double viscous_cfl = 0.125; ///< dt <= viscous_cfl rho h^2 / mu
    double force_cfl = 0.25;    ///< dt <= force_cfl sqrt(h / |a|max)
    double max_dt = 1.0;        ///< upper bound [s]
    double min_dt =
        0.0; ///< a step below this stops the run with a diagnosis (0 = 1e-6 of the first dt)
    TimeIntegrator integrator = TimeIntegrator::Midpoint;
};

struct OutputSpec {
    std::string directory = "out";
    double interval = 0.05; ///< simulated time between frames [s]; 0 = no frames
    std::vector<std::string> formats{"vtk", "hdf5"};
    std::vector<std::string> fields{"velocity", "density", "pressure", "mass", "fluid"};
    double csv_interval = 0.0; ///< time between CSV rows; 0 = every output frame's interval / 10
    bool write_walls = true;
};

/// Checkpoints for restarts (docs/restart.md); either schedule may be off (0).
struct CheckpointSpec {
    int every_steps = 0;          ///< a checkpoint every N steps; 0 = off
    double every_seconds = 600.0; ///< a checkpoint after this much wall time; 0 = off
    bool at_end = true;           ///< also at the end of a run that reached its end time
};

struct PointProbeSpec {
    std::string name;
    std::array<double, 3> position{0, 0, 0};
};

struct LineProbeSpec {
    /// Free-surface height along the segment start->end: the largest distance along it at which
    /// fluid is found (within one h of the segment).
    std::string name;
    std::array<double, 3> start{0, 0, 0};
    std::array<double, 3> end{0, 0, 0};
};

/// How a segment probe turns the state into a sensor pressure.
enum class SegmentMethod {
    /// The mean of the point-probe value (a Shepard average of the fluid particles) at points
    /// spaced at most dx/2 apart along the face, ends included.
    Shepard,
    /// The normal force the fluid exerts, through the stress term of (9), on the wall particles
    /// behind the face, per unit face length (2D): the load a transducer measures, consistent
    /// with the fluid's momentum balance.
    WallForce,
};

struct SegmentProbeSpec {
    /// Pressure over the segment start->end (a pressure sensor's face on a wall).
    std::string name;
    std::array<double, 3> start{0, 0, 0};
    std::array<double, 3> end{0, 0, 0};
    SegmentMethod method = SegmentMethod::Shepard;
};

struct CaseSpec {
    std::string source_file; ///< path of the case file as given
    std::string name;
    std::string description;
    int dimension = 2;

    // [particles]
    double spacing = 0.0; ///< dx [m]
    KernelType kernel = KernelType::WendlandC2;
    double h_over_dx = 1.3;
    MlsWeighting mls_weighting = MlsWeighting::Classical;
    MlsDerivative mls_derivative = MlsDerivative::Full;
    /// MLS fallback to order 0 when the 1-norm condition number of the scaled moment matrix
    /// exceeds this.
    double mls_max_condition = 1e2;
    /// Initial disorder: every fluid particle is moved off its lattice point by a random
    /// displacement of length at most jitter * dx (uniform in the ball), reproducibly from
    /// jitter_seed. jitter < 0.5 keeps particles apart and off the walls.
    double jitter = 0.0;
    int jitter_seed = 0;

    std::array<double, 3> gravity{0, -9.81, 0};
    ViscousOperator viscous_operator = ViscousOperator::Mls;
    std::vector<FluidSpec> fluids;
    WallSpec walls;
    DomainSpec domain;
    StabilisationSpec stabilisation;
    TimeSpec time;
    OutputSpec output;
    CheckpointSpec checkpoint;
    std::vector<PointProbeSpec> point_probes;
    std::vector<LineProbeSpec> line_probes;
    std::vector<SegmentProbeSpec> segment_probes;
    double max_memory_gib = 16.0; ///< a case needing more (estimated) is refused
};

} // namespace mlsph
