// Helpers for tests: a fresh temporary folder per test, and running the CLI binary.
#pragma once

#include <filesystem>
#include <string>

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

}  // namespace lm::test
