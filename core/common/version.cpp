#include "core/common/version.h"

#include "revision.inc"  // generated into the build folder by cmake/revision.cmake

namespace lm {

const char* program_version() {
    return LATENTMAP_VERSION;
}
const char* source_revision() {
    return LATENTMAP_SOURCE_REVISION;
}

}  // namespace lm
