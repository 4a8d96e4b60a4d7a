#pragma once
// The solver settings and fluid materials mlsph-run derives from a case, for programs that build
// a Simulation themselves (the micro-benchmarks, the allocation test) and must run exactly what
// mlsph-run runs.
#include "mlsph/case/case_spec.hpp"
#include "mlsph/solver/simulation.hpp"

#include <vector>

namespace mlsph {

/// SolverSettings of a validated case (what run_case uses).
SolverSettings solver_settings(const CaseSpec& spec);

/// The case's fluids as the solver's materials, in case order.
std::vector<FluidMaterial> fluid_materials(const CaseSpec& spec);

} // namespace mlsph
