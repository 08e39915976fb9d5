// Two kinds of errors, and nothing else:
//  - InputError: the user gave us something wrong (a file, a field, an option). The message
//    names the input and what was expected; `main` catches it once, prints one line, exits 2.
//  - LM_CHECK: a programmer mistake (broken invariant). Prints file:line and aborts.
#pragma once

#include <stdexcept>
#include <string>

namespace lm {

class InputError : public std::runtime_error {
  public:
    explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// "<where>: <what>" — where is usually a path, optionally with a field or line number.
[[noreturn]] void throw_input_error(const std::string& where, const std::string& what);

[[noreturn]] void check_failed(const char* expression, const char* file, int line,
                               const std::string& message);

}  // namespace lm

#define LM_CHECK(condition, message)                                                     \
    do {                                                                                 \
        if (!(condition)) ::lm::check_failed(#condition, __FILE__, __LINE__, (message)); \
    } while (false)
