#include "core/common/error.h"

#include <cstdio>
#include <cstdlib>

namespace lm {

void throw_input_error(const std::string& where, const std::string& what) {
    throw InputError(where + ": " + what);
}

void check_failed(const char* expression, const char* file, int line, const std::string& message) {
    std::fprintf(stderr, "latentmap: internal error at %s:%d: check `%s` failed: %s\n", file, line,
                 expression, message.c_str());
    std::fflush(stderr);
    std::abort();
}

}  // namespace lm
