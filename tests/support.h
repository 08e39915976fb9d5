// Helpers for tests: a fresh temporary folder per test, running the CLI binary, and the small
// things several test files need (a substring check, a small synthetic data set).
#pragma once

#include <filesystem>
#include <string>

#include "core/data/dataset.h"

namespace lm::test {

// A new empty folder under the system temp dir, removed when the object dies.
class TempDir {
  public:
    explicit TempDir(const std::string& tag = "t");
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

  private:
    std::filesystem::path path_;
};

struct CommandResult {
    int exit_code = -1;
    std::string output;  // stdout and stderr together
};

// Runs `latentmap <arguments>` (arguments already shell-quoted as needed). shell_prefix runs
// in the same /bin/sh first, e.g. "trap '' XFSZ; ulimit -f 2;" to cap file sizes.
CommandResult run_cli(const std::string& arguments, const std::string& shell_prefix = "");

// How many "latentmap: …" error lines an output holds (progress lines on stdout may come
// before or after the one error line, as the two streams share the pipe).
int error_lines(const std::string& output);

// Whether `part` occurs in `text`.
bool contains(const std::string& text, const std::string& part);

// `count` synthetic 12x12x3 frames (synthetic_frames, seed 4) as a data set whose hash is
// "synthetic-<tag>-<count>".
Dataset small_dataset(int count, const std::string& tag);

}  // namespace lm::test
