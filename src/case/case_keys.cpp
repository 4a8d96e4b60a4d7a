// Every case-file key, declared once. The reader checks and reads a key from its row here
// (src/case/reader_*.cpp), for the file and --set alike; the banner's spellings, the summary's
// settings and `mlsph-run --list-keys` (the key tables of docs/case-files.md, checked by the test
// case_keys_doc) come from the same rows (case_key_text.cpp). A key's default is the initialiser
// of the member it sets (case_spec.hpp). To add a key: its member (and, for a choice, its enum,
// enumerators in the order of the spellings) in case_spec.hpp, one row in its table below, then
// scripts/case-keys-doc build/release/bin/mlsph-run docs/case-files.md --write.
#include "mlsph/case/case_keys.hpp"

#include <limits>

namespace mlsph {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr KeyRange positive{0.0, inf, true, false};
constexpr KeyRange non_negative{0.0, inf, false, false};
constexpr KeyRange finite{};

// The step coefficients stop at the stability limits of the explicit midpoint step
// (docs/robustness.md, stress matrix). Acoustic 0.4, the usual limit: the dam break still ran at
// 0.7 but its step collapsed after the impact at 1. Viscous 0.25, measured: stable at 0.25 for
// h/dx 1.2 to 2, the energy grows from 0.3 on. Body force 0.25, the usual limit: at dx = H/20
// the dam break's step collapses after the impact with 0.5 and with 1.
constexpr KeyRange acoustic_cfl_range{
    0.0, 0.4, true, false,
    "a larger step is beyond the acoustic stability limit of the explicit midpoint step"};
constexpr KeyRange force_cfl_range{
    0.0, 0.25, true, false,
    "a larger step lets a particle move too far under its acceleration; the step collapses"};
constexpr KeyRange viscous_cfl_range{
    0.0, 0.25, true, false,
    "a larger step is beyond the viscous stability limit of the explicit midpoint step"};

using K = KeyType;
template <auto... Members>
constexpr auto at = &field_at<Members...>;
using S = CaseSpec;
using F = FluidSpec;

// The rows, table by table in the order the reader reads them.
const CaseKey keys[] = {
    // ---- the top level
    {.table = "",
     .name = "case",
     .type = K::Table,
     .required = true,
     .meaning = "the case's name and dimension"},
    {.table = "",
     .name = "particles",
     .type = K::Table,
     .required = true,
     .meaning = "the particles: spacing, kernel, MLS variant, initial disorder"},
    {.table = "",
     .name = "physics",
     .type = K::Table,
     .meaning = "body force and viscous operator"},
    {.table = "",
     .name = "fluid",
     .type = K::Tables,
     .required = true,
     .meaning = "one table per fluid (at least one)"},
    {.table = "",
     .name = "walls",
     .type = K::Table,
     .meaning = "the tank, its walls and solid obstacles"},
    {.table = "", .name = "domain", .type = K::Table, .meaning = "a periodic box"},
    {.table = "", .name = "stabilisation", .type = K::Table, .meaning = "the stabilisation terms"},
    {.table = "",
     .name = "time",
     .type = K::Table,
     .required = true,
     .meaning = "end time and the step bounds"},
    {.table = "", .name = "output", .type = K::Table, .meaning = "frames and the CSV time series"},
    {.table = "",
     .name = "checkpoint",
     .type = K::Table,
     .meaning = "checkpoints for restarts (docs/restart.md)"},
    {.table = "",
     .name = "probe",
     .type = K::Table,
     .meaning =
         "point, line and segment probes ([[probe.point]], [[probe.line]], [[probe.segment]])"},
    {.table = "", .name = "limits", .type = K::Table, .meaning = "resource limits"},

    // ---- [case]
    {.table = "case",
     .name = "name",
     .type = K::Name,
     .required = true,
     .meaning = "name of the case: the output files' base name",
     .target = at<&S::name>},
    {.table = "case",
     .name = "description",
     .type = K::String,
     .meaning = "free text",
     .target = at<&S::description>},
    {.table = "case",
     .name = "dimension",
     .type = K::Integer,
     .required = true,
     .range = {2, 3},
     .meaning = "spatial dimension Dim",
     .target = at<&S::dimension>},

    // ---- [particles]
    {.table = "particles",
     .name = "spacing",
     .type = K::Float,
     .required = true,
     .range = positive,
     .unit = "m",
     .meaning = "initial particle spacing dx",
     .target = at<&S::spacing>},
    {.table = "particles",
     .name = "kernel",
     .type = K::Choice,
     .choices = {{"cubic_spline"}, {"wendland_c2"}, {"quintic_spline"}},
     .meaning = "smoothing kernel",
     .target = at<&S::kernel>},
    {.table = "particles",
     .name = "h_over_dx",
     .type = K::Float,
     .range = {1.0, 3.0},
     .meaning = "smoothing length h = h_over_dx · dx",
     .target = at<&S::h_over_dx>},
    {.table = "particles",
     .name = "mls_weighting",
     .type = K::Choice,
     .choices = {{"W"}, {"WV", "W_V"}},
     .meaning = "MLS moment weighting: classical W (eq. 6) or volume-weighted W_V (eq. 5)",
     .target = at<&S::mls_weighting>},
    {.table = "particles",
     .name = "mls_derivative",
     .type = K::Choice,
     .choices = {{"full"}, {"diffuse"}, {"kernel"}},
     .meaning =
         "MLS derivatives: full, or diffuse (derivative of the basis only); `\"kernel\"` is the "
         "plain-kernel baseline, not MLS (N = V W, grad N = V grad W, the symmetric SPH momentum, "
         "particles moving with their own velocity; docs/formulation.md, Sec. 2), for comparisons",
     .target = at<&S::mls_derivative>},
    {.table = "particles",
     .name = "mls_max_condition",
     .type = K::Float,
     .range = {1.0, inf, true, false},
     .meaning = "fall back to order 0 when the 1-norm condition number of the scaled moment matrix "
                "exceeds this (full supports have 4 to 14, `scripts/mls-condition`; "
                "docs/formulation.md, Sec. 3, says why 1e2)",
     .target = at<&S::mls_max_condition>},
    // Below half a spacing two neighbours can never meet and no particle reaches a wall.
    {.table = "particles",
     .name = "jitter",
     .type = K::Float,
     .range = {0.0, 0.5, false, true},
     .meaning = "initial disorder: each fluid particle is moved off its lattice point by a random "
                "displacement of length at most `jitter` · dx (uniform in the ball), before the "
                "initial fields are evaluated (they hold at the particle's actual position); below "
                "0.5 no two particles meet and none enters a wall",
     .target = at<&S::jitter>},
    {.table = "particles",
     .name = "jitter_seed",
     .type = K::Integer,
     .range = non_negative,
     .meaning = "seed of the jitter; the same seed gives the same particles on every machine",
     .target = at<&S::jitter_seed>},

    // ---- [physics]
    {.table = "physics",
     .name = "gravity",
     .type = K::Vector,
     .unit = "m/s²",
     .meaning = "body acceleration; y is \"up\" unless you set it. A 3D case with z up needs "
                "`gravity = [0, 0, -9.81]`",
     .target = at<&S::gravity>,
     .default_text = "`[0, -9.81]` (3D: `[0, -9.81, 0]`)"},
    {.table = "physics",
     .name = "viscous_operator",
     .type = K::Choice,
     .choices = {{"mls"}, {"morris"}, {"morris_normalised"}},
     .meaning =
         "the viscous force of fluids with `viscosity` > 0: `\"mls\"` is the paper's viscous "
         "stress 2μ(D − tr D/3 I) in (11), carried by momentum (9) (nested MLS gradients: exact "
         "torque balance, but blind to the 2 dx odd-even mode between particle layers); "
         "`\"morris\"` drops the viscous part of (11) and adds the pairwise Laplacian of Morris, "
         "Fox & Zhu (1997), eq. (8), which damps that mode (linear momentum kept, angular momentum "
         "not exactly); `\"morris_normalised\"` divides that Laplacian by the discrete second "
         "moment of the kernel gradient. docs/formulation.md, Sec. 4, derives them; "
         "docs/validation.md has the measurements",
     .target = at<&S::viscous_operator>},

    // ---- [[fluid]]
    {.table = "fluid",
     .name = "name",
     .type = K::Name,
     .required = true,
     .meaning = "fluid name (CSV columns `mass_NAME`, ...)",
     .target = at<&F::name>,
     .range_text = "a *name* (Conventions), unique among fluids"},
    {.table = "fluid",
     .name = "density",
     .type = K::Float,
     .required = true,
     .range = positive,
     .unit = "kg/m³",
     .meaning = "rest density ρ0",
     .target = at<&F::density>},
    {.table = "fluid",
     .name = "viscosity",
     .type = K::Float,
     .range = non_negative,
     .unit = "Pa s",
     .meaning = "dynamic viscosity μ",
     .target = at<&F::viscosity>},
    {.table = "fluid",
     .name = "gamma",
     .type = K::Float,
     .range = {1.0, inf},
     .meaning = "Tait exponent γ",
     .target = at<&F::eos, &EosSpec::gamma>},
    {.table = "fluid",
     .name = "sound_speed",
     .type = K::Float,
     .range = positive,
     .unit = "m/s",
     .meaning = "numerical speed of sound c0",
     .target = at<&F::eos, &EosSpec::sound_speed>,
     .default_text = "— (exactly one of the two)"},
    {.table = "fluid",
     .name = "bulk_modulus",
     .type = K::Float,
     .range = positive,
     .unit = "Pa",
     .meaning = "Tait constant B",
     .target = at<&F::eos, &EosSpec::bulk_modulus>,
     .default_text = "— (exactly one of the two)"},
    {.table = "fluid",
     .name = "background_pressure",
     .type = K::Float,
     .range = non_negative,
     .unit = "Pa",
     .meaning = "added to the gauge pressure",
     .target = at<&F::eos, &EosSpec::background_pressure>},
    {.table = "fluid",
     .name = "initial_velocity",
     .type = K::Vector,
     .unit = "m/s",
     .meaning = "initial velocity",
     .target = at<&F::initial_velocity>,
     .default_text = "zero"},
    {.table = "fluid",
     .name = "hydrostatic",
     .type = K::Boolean,
     .meaning = "initial pressure hydrostatic from the fluid's top (true) or zero (false)",
     .target = at<&F::hydrostatic_init>},
    {.table = "fluid",
     .name = "region",
     .type = K::Tables,
     .required = true,
     .meaning = "the regions the fluid initially fills ([[fluid.region]], at least one)"},

    // ---- [[fluid.region]]
    {.table = "fluid.region",
     .name = "box",
     .type = K::Box,
     .meaning = "an axis-aligned box",
     .default_text = "— (exactly one of the two)"},
    {.table = "fluid.region",
     .name = "polygon",
     .type = K::Polygon,
     .meaning = "a polygon",
     .default_text = "— (exactly one of the two)"},
    {.table = "fluid.region",
     .name = "inside",
     .type = K::Expression,
     .meaning = "keep only the lattice points of the box or polygon where the expression is "
                "non-zero, e.g. `\"x^2 + y^2 < 1\"` cuts a disc from a box"},
    {.table = "fluid.region",
     .name = "velocity",
     .type = K::Expressions,
     .unit = "m/s",
     .meaning = "initial velocity of the region's particles, e.g. `[\"-100 * x\", \"100 * y\"]`",
     .default_text = "the fluid's `initial_velocity`"},
    {.table = "fluid.region",
     .name = "pressure",
     .type = K::Expression,
     .unit = "Pa",
     .meaning = "initial pressure above the fluid's `background_pressure`; the density follows "
                "from the EOS and the mass from the density (the volume stays dx^Dim). Needs "
                "`hydrostatic = false` in the `[[fluid]]` (the hydrostatic start would replace it)",
     .range_text = "the EOS must accept it: p > -B",
     .default_text = "none (zero, or hydrostatic)"},

    // ---- [walls]
    {.table = "walls",
     .name = "tank",
     .type = K::Box,
     .meaning = "a tank: walls are built outside this box on the sides listed"},
    {.table = "walls",
     .name = "sides",
     .type = K::ChoiceList,
     .choices = {{tank_side_words[0], tank_side_axes[0]},
                 {tank_side_words[1], tank_side_axes[1]},
                 {tank_side_words[2], tank_side_axes[2]},
                 {tank_side_words[3], tank_side_axes[3]},
                 {tank_side_words[4], tank_side_axes[4], true},
                 {tank_side_words[5], tank_side_axes[5], true}},
     .meaning = "which sides of the tank have walls: each word names the side of the tank box "
                "facing that axis direction (left = the x = min face, front = the z = max face); "
                "in a 3D case with z up, the floor is `\"-z\"`",
     .target = at<&S::walls, &WallSpec::tank_sides>,
     .element = "side"},
    {.table = "walls",
     .name = "layers",
     .type = K::Integer,
     .range = non_negative,
     .meaning = "layers of wall particles; 0 = enough to fill the kernel support",
     .target = at<&S::walls, &WallSpec::layers>},
    {.table = "walls",
     .name = "condition",
     .type = K::Choice,
     .choices = {{"free_slip"}, {"no_slip"}},
     .meaning = "wall boundary condition: the fluid velocity extrapolated to the wall particles is "
                "mirrored in its normal part (free slip) or reversed whole (no slip: the "
                "interpolated velocity vanishes at the wall surface; docs/formulation.md, Walls; "
                "validated by the Poiseuille case of docs/validation.md)",
     .target = at<&S::walls, &WallSpec::condition>},
    {.table = "walls",
     .name = "pressure_floor",
     .type = K::Float,
     .range = finite,
     .unit = "Pa",
     .meaning = "extrapolated wall pressure is clipped below at this value",
     .target = at<&S::walls, &WallSpec::pressure_floor>},
    {.table = "walls",
     .name = "obstacle",
     .type = K::Tables,
     .meaning = "solid obstacles filled with wall particles ([[walls.obstacle]])"},

    // ---- [[walls.obstacle]]
    {.table = "walls.obstacle",
     .name = "box",
     .type = K::Box,
     .meaning = "an axis-aligned box",
     .default_text = "— (exactly one of the two)"},
    {.table = "walls.obstacle",
     .name = "polygon",
     .type = K::Polygon,
     .meaning = "a polygon",
     .default_text = "— (exactly one of the two)"},

    // ---- [domain]
    {.table = "domain",
     .name = "min",
     .type = K::Vector,
     .meaning = "lower corner of the domain box (with `max`)",
     .range_text = "min < max",
     .default_text = "none"},
    {.table = "domain",
     .name = "max",
     .type = K::Vector,
     .meaning = "upper corner of the domain box (with `min`)",
     .range_text = "min < max",
     .default_text = "none"},
    {.table = "domain",
     .name = "periodic",
     .type = K::BoolVector,
     .meaning = "periodic directions; any `true` needs `min` and `max`",
     .default_text = "all false"},

    // ---- [stabilisation]
    {.table = "stabilisation",
     .name = "mode",
     .type = K::Choice,
     .choices = {{"stabilised"}, {"paper"}},
     .meaning = "stabilisation mode: the stabilised scheme, or the scheme as in the paper",
     .target = at<&S::stabilisation, &StabilisationSpec::mode>},
    {.table = "stabilisation",
     .name = "bulk_viscosity",
     .type = K::Float,
     .range = non_negative,
     .meaning = "α in q = −α ρ c0 h ∇·v (added to p)",
     .target = at<&S::stabilisation, &StabilisationSpec::bulk_viscosity>},
    {.table = "stabilisation",
     .name = "artificial_viscosity",
     .type = K::Float,
     .range = non_negative,
     .meaning = "α of Monaghan's pairwise artificial viscosity (0 = off)",
     .target = at<&S::stabilisation, &StabilisationSpec::artificial_viscosity>},
    {.table = "stabilisation",
     .name = "reconstructed_viscosity",
     .type = K::Float,
     .range = non_negative,
     .meaning =
         "α of the same pairwise viscosity acting on the velocity jump left after a limited linear "
         "reconstruction with the MLS gradients (Frontiere, Raskin & Owen 2017): a linear velocity "
         "field feels none of it, the odd-even modes between particle layers (which the MLS "
         "gradient does not see) all of it; adds to `artificial_viscosity`; 0 = off (`mode = "
         "\"paper\"`: off). docs/formulation.md, Sec. 5",
     .target = at<&S::stabilisation, &StabilisationSpec::reconstructed_viscosity>},
    {.table = "stabilisation",
     .name = "tension_clip",
     .type = K::Boolean,
     .meaning =
         "fluid stress uses max(p, 0) and density never falls below that of zero gauge pressure",
     .target = at<&S::stabilisation, &StabilisationSpec::tension_clip>},
    {.table = "stabilisation",
     .name = "density_diffusion",
     .type = K::Float,
     .range = non_negative,
     .meaning = "δ of δ-SPH (Antuono et al. 2010); 0 = off",
     .target = at<&S::stabilisation, &StabilisationSpec::density_diffusion>},
    {.table = "stabilisation",
     .name = "density_diffusion_interfaces",
     .type = K::Boolean,
     .meaning =
         "the δ-SPH diffusion also between different fluids, on the pressure (docs/formulation.md)",
     .target = at<&S::stabilisation, &StabilisationSpec::density_diffusion_interfaces>},
    {.table = "stabilisation",
     .name = "density_reinit_interval",
     .type = K::Integer,
     .range = non_negative,
     .meaning = "every N steps the density is set from the particles' kernel number density, ρ_i = "
                "m_i Σ_j W_ij / (Δx^d Σ_k W(|k|Δx)) (Hu & Adams 2006); ties the density to how the "
                "particles are packed, which keeps a closed box filled (docs/formulation.md, Sec. "
                "7). Only for fluid that fills its domain: refused when a fluid particle sees less "
                "than 0.99 of the lattice's number density at the start (a free surface, a gap, a "
                "jittered start); 0 = off (`mode = \"paper\"`: off)",
     .target = at<&S::stabilisation, &StabilisationSpec::density_reinit_interval>},
    {.table = "stabilisation",
     .name = "shifting",
     .type = K::Float,
     .range = {0.0, 10.0},
     .meaning =
         "particle shifting coefficient A (Lind et al. 2012 with the coefficient form of Skillen "
         "et al. 2013): after each step a fluid particle moves by −A h |v| Δt ∇C, C the kernel "
         "sum, at most 0.1 dx; not where C < 0.9 (the free-surface treatment: a truncated support, "
         "where the shift would push particles out of the fluid); the fields are not corrected for "
         "the shift; 0 = off (`mode = \"paper\"`: off). Part of the default scheme because without "
         "it the wall push-out, not the pressure, holds the walls in a free-surface flow "
         "(docs/formulation.md, \"Stabilisation: the default\"); cases without a free surface may "
         "turn it off and say why (cases/poiseuille.toml, cases/rayleightaylor.toml)",
     .target = at<&S::stabilisation, &StabilisationSpec::shifting>},

    // ---- [time]
    {.table = "time",
     .name = "end",
     .type = K::Float,
     .required = true,
     .range = positive,
     .unit = "s",
     .meaning = "simulated end time",
     .target = at<&S::time, &TimeSpec::end_time>},
    {.table = "time",
     .name = "cfl",
     .type = K::Float,
     .range = acoustic_cfl_range,
     .meaning = "acoustic: dt <= cfl h / (c0 + |v|max); 0.4 is the usual acoustic stability limit "
                "of the explicit midpoint step (at 1 the dam break's step collapses, "
                "[robustness.md](robustness.md))",
     .target = at<&S::time, &TimeSpec::cfl>},
    {.table = "time",
     .name = "viscous_cfl",
     .type = K::Float,
     .range = viscous_cfl_range,
     .meaning = "viscous: dt <= viscous_cfl ρ h² / μ; above 0.25 viscous modes grow (measured, "
                "[robustness.md](robustness.md))",
     .target = at<&S::time, &TimeSpec::viscous_cfl>},
    {.table = "time",
     .name = "force_cfl",
     .type = K::Float,
     .range = force_cfl_range,
     .meaning = "body force: dt <= force_cfl sqrt(h / |a|max); 0.25 is the usual limit (at 0.5 the "
                "dam break's step collapses, [robustness.md](robustness.md))",
     .target = at<&S::time, &TimeSpec::force_cfl>},
    {.table = "time",
     .name = "max_dt",
     .type = K::Float,
     .range = positive,
     .unit = "s",
     .meaning = "upper bound on the step",
     .target = at<&S::time, &TimeSpec::max_dt>},
    {.table = "time",
     .name = "min_dt",
     .type = K::Float,
     .range = non_negative,
     .unit = "s",
     .meaning = "a step below this stops the run with a diagnosis; 0 = 1e-6 of the first dt",
     .target = at<&S::time, &TimeSpec::min_dt>,
     .range_text = ">= 0, <= `max_dt`"},
    {.table = "time",
     .name = "integrator",
     .type = K::Choice,
     .choices = {{"midpoint"}, {"pec"}},
     .meaning = "`\"midpoint\"`: the paper's explicit midpoint predictor-corrector, two rate "
                "evaluations a step; `\"pec\"`: predict-evaluate-correct, the predictor takes the "
                "last step's midpoint rates, one evaluation a step, half the midpoint rule's "
                "interval on the negative real axis ([formulation.md](formulation.md), Sec. 7)",
     .target = at<&S::time, &TimeSpec::integrator>},

    // ---- [output]
    {.table = "output",
     .name = "directory",
     .type = K::String,
     .meaning = "output directory",
     .target = at<&S::output, &OutputSpec::directory>,
     .non_empty = true},
    {.table = "output",
     .name = "interval",
     .type = K::Float,
     .range = non_negative,
     .unit = "s",
     .meaning = "simulated time between frames; 0 = no frames",
     .target = at<&S::output, &OutputSpec::interval>},
    {.table = "output",
     .name = "formats",
     .type = K::ChoiceList,
     .choices = {{"vtk"}, {"hdf5"}},
     .meaning = "frame formats",
     .target = at<&S::output, &OutputSpec::formats>,
     .element = "format"},
    {.table = "output",
     .name = "fields",
     .type = K::ChoiceList,
     .choices = {{"velocity"},
                 {"density"},
                 {"pressure"},
                 {"mass"},
                 {"volume"},
                 {"fluid"},
                 {"kind"},
                 {"id"},
                 {"fallback"},
                 {"velocity_gradient"}},
     .meaning = "particle fields written in frames",
     .target = at<&S::output, &OutputSpec::fields>,
     .element = "field"},
    {.table = "output",
     .name = "csv_interval",
     .type = K::Float,
     .range = non_negative,
     .unit = "s",
     .meaning = "time between probe CSV rows; 0 = the frame interval / 10",
     .target = at<&S::output, &OutputSpec::csv_interval>},
    {.table = "output",
     .name = "walls",
     .type = K::Boolean,
     .meaning = "write wall particles too",
     .target = at<&S::output, &OutputSpec::write_walls>},

    // ---- [checkpoint]
    {.table = "checkpoint",
     .name = "every_steps",
     .type = K::Integer,
     .range = non_negative,
     .meaning = "write `DIR/NAME.checkpoint.h5` every N steps; 0 = off",
     .target = at<&S::checkpoint, &CheckpointSpec::every_steps>},
    {.table = "checkpoint",
     .name = "every_seconds",
     .type = K::Float,
     .range = non_negative,
     .unit = "s",
     .meaning = "write it when this much wall time has passed since the last one; 0 = off",
     .target = at<&S::checkpoint, &CheckpointSpec::every_seconds>},
    {.table = "checkpoint",
     .name = "at_end",
     .type = K::Boolean,
     .meaning = "also write it when the run reaches `time.end` (only if one of the above is on)",
     .target = at<&S::checkpoint, &CheckpointSpec::at_end>},

    // ---- [probe] and its arrays
    {.table = "probe",
     .name = "point",
     .type = K::Tables,
     .meaning = "point probes ([[probe.point]])"},
    {.table = "probe",
     .name = "line",
     .type = K::Tables,
     .meaning = "free-surface height probes ([[probe.line]])"},
    {.table = "probe",
     .name = "segment",
     .type = K::Tables,
     .meaning = "pressure sensors ([[probe.segment]])"},
    {.table = "probe.point",
     .name = "name",
     .type = K::Name,
     .required = true,
     .meaning = "column name in the CSV",
     .target = at<&PointProbeSpec::name>,
     .range_text = "a *name* (Conventions), unique among probes"},
    {.table = "probe.point",
     .name = "position",
     .type = K::Vector,
     .required = true,
     .unit = "m",
     .meaning = "the sampling point",
     .target = at<&PointProbeSpec::position>},
    {.table = "probe.line",
     .name = "name",
     .type = K::Name,
     .required = true,
     .meaning = "column name in the CSV",
     .target = at<&LineProbeSpec::name>,
     .range_text = "a *name* (Conventions), unique among probes"},
    {.table = "probe.line",
     .name = "start",
     .type = K::Vector,
     .required = true,
     .unit = "m",
     .meaning = "the segment's start",
     .target = at<&LineProbeSpec::start>},
    {.table = "probe.line",
     .name = "end",
     .type = K::Vector,
     .required = true,
     .unit = "m",
     .meaning = "the segment's end: the height is the largest distance along start→end at which "
                "fluid is found (within one h of the segment)",
     .target = at<&LineProbeSpec::end>,
     .range_text = "finite, != `start`"},
    {.table = "probe.segment",
     .name = "name",
     .type = K::Name,
     .required = true,
     .meaning = "column `p_NAME` in the CSV",
     .target = at<&SegmentProbeSpec::name>,
     .range_text = "a *name* (Conventions), unique among probes"},
    {.table = "probe.segment",
     .name = "start",
     .type = K::Vector,
     .required = true,
     .unit = "m",
     .meaning = "one end of a pressure sensor's face (e.g. on a wall)",
     .target = at<&SegmentProbeSpec::start>},
    {.table = "probe.segment",
     .name = "end",
     .type = K::Vector,
     .required = true,
     .unit = "m",
     .meaning = "the face's other end",
     .target = at<&SegmentProbeSpec::end>,
     .range_text = "finite, != `start`"},
    {.table = "probe.segment",
     .name = "method",
     .type = K::Choice,
     .choices = {{"shepard"}, {"wall_force"}},
     .meaning = "`\"shepard\"`: the mean of the point-probe pressure at points along start→end at "
                "most dx/2 apart, ends included (a dry point counts as 0). `\"wall_force\"` (2D "
                "only; the face must lie along a wall surface, within dx/2 of it): the normal load "
                "the fluid puts on the wall particles behind the face through the stress of (9), "
                "per unit length, i.e. the force of the fluid's momentum balance, as a transducer "
                "measures it (docs/formulation.md, Sec. 6, \"Loads on walls\")",
     .target = at<&SegmentProbeSpec::method>},

    // ---- [limits]
    {.table = "limits",
     .name = "max_memory_gib",
     .type = K::Float,
     .range = positive,
     .unit = "GiB",
     .meaning = "a case needing more memory (estimated) is refused",
     .target = at<&S::max_memory_gib>},
};

} // namespace

std::span<const CaseKey> case_keys() {
    return keys;
}

} // namespace mlsph
