// The `latentmap` command line as a reusable object: `make_app` registers every subcommand
// on a fresh CLI11 app; `run_command_line` parses and runs one command line and maps errors
// to exit codes (0 ok, 2 bad usage or input, 1 internal, 3 a regression gate failed). `main`
// and `demo` both use it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace lm::cli {

std::unique_ptr<CLI::App> make_app();

// `compare --fail-on`: a gated metric regressed or is missing from a run (outputs are written).
inline constexpr int k_exit_gate_failed = 3;

// Thrown by a command that ran another command line which failed: carries its exit code
// (the failing command has already printed its one line).
struct ExitCode {
    int code;
};

// arguments exclude the program name. Prints errors to stderr; returns the exit code.
int run_command_line(const std::vector<std::string>& arguments);

}  // namespace lm::cli
