#include "tests/support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <random>

#include "core/data/synthetic.h"

namespace lm::test {

TempDir::TempDir(const std::string& tag) {
    std::random_device device;
    const auto base = std::filesystem::temp_directory_path();
    for (int attempt = 0; attempt < 100; ++attempt) {
        auto candidate = base / ("latentmap-" + tag + "-" + std::to_string(::getpid()) + "-" +
                                 std::to_string(device() % 1000000));
        if (std::filesystem::create_directory(candidate)) {
            path_ = candidate;
            return;
        }
    }
    throw std::runtime_error("cannot create a temporary folder");
}

TempDir::~TempDir() {
    std::error_code ec;
    if (!std::getenv("LATENTMAP_KEEP_TEST_DIRS")) std::filesystem::remove_all(path_, ec);
}

CommandResult run_cli(const std::string& arguments, const std::string& shell_prefix) {
    const std::string command =
        shell_prefix + " exec " + std::string(LATENTMAP_BINARY) + " " + arguments + " 2>&1";
    CommandResult result;
    FILE* pipe = ::popen(command.c_str(), "r");
    if (!pipe) return result;
    std::array<char, 4096> buffer;
    size_t n;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
        result.output.append(buffer.data(), n);
    const int status = ::pclose(pipe);
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return result;
}

int error_lines(const std::string& output) {
    int count = 0;
    for (std::size_t at = output.find("latentmap:"); at != std::string::npos;
         at = output.find("latentmap:", at + 1))
        ++count;
    return count;
}

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

Dataset small_dataset(int count, const std::string& tag) {
    Dataset d;
    d.folder = "synthetic";
    d.width = d.height = 12;
    d.channels = 3;
    d.frames = synthetic_frames(count, 12, 4);
    d.hash = "synthetic-" + tag + "-" + std::to_string(count);
    return d;
}

}  // namespace lm::test
