// Library identity, so that the shared library always has at least one symbol of its own.
#include "mlsph/version.hpp"

namespace mlsph {
const char* library_version() {
    return version_string;
}
} // namespace mlsph
