#pragma once
// Umbrella header of the numerical core.
#include "mlsph/core/domain.hpp"
#include "mlsph/core/particle_set.hpp"
#include "mlsph/core/types.hpp"
#include "mlsph/kernels/kernels.hpp"
#include "mlsph/mls/mls_shape_functions.hpp"
#include "mlsph/neighbors/neighbor_search.hpp"
#include "mlsph/neighbors/neighbor_table.hpp"
#include "mlsph/version.hpp"
