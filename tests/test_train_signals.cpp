// Killed and interrupted training runs (issue 7): SIGINT writes a checkpoint and exits 130;
// SIGKILL at any moment leaves every file whole, and --resume continues from the checkpoint.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <string>

#include "core/common/files.h"
#include "core/data/synthetic.h"
#include "core/model/checkpoint.h"
#include "tests/support.h"

using namespace lm;

namespace {

// Starts `latentmap train` in the background, waits until its log shows `epoch N/`, sends
// `signal`, waits for it and returns its exit status (shell convention: 128+signal if killed).
int train_and_signal(const std::string& arguments, const fs::path& log, int epoch,
                     const char* signal) {
    const std::string script =
        std::string(LATENTMAP_BINARY) + " train " + arguments + " > '" + log.string() +
        "' 2>&1 & pid=$!; for i in $(seq 1 600); do grep -q 'epoch " + std::to_string(epoch) +
        "/' '" + log.string() + "' && break; sleep 0.05; done; kill -" + signal +
        " $pid; wait $pid; exit $?";
    const fs::path script_file = log.parent_path() / "signal.sh";
    write_file_atomic(script_file, script + "\n");
    const int status = std::system(("bash '" + script_file.string() + "'").c_str());
    return WEXITSTATUS(status);
}

}  // namespace

TEST_CASE("SIGINT during training writes a checkpoint, exits 130, and --resume continues",
          "[train][signals]") {
    test::TempDir dir("sigint");
    write_synthetic_dataset(dir / "data", 16, 12, 3);
    const std::string common = "--data " + (dir / "data").string() +
                               " --size 12 --filters 4 --hidden 16 --latent 2 --batch 8 --threads "
                               "1 --checkpoint-every 1000";
    const auto run = dir / "run";
    const int code = train_and_signal(common + " --out " + run.string() + " --epochs 100000",
                                      dir / "log.txt", 2, "INT");
    const std::string log = read_file(dir / "log.txt");
    INFO(log);
    CHECK(code == 130);
    CHECK(log.find("interrupted: checkpoint of epoch") != std::string::npos);
    REQUIRE(fs::exists(run / "model.lmv"));
    const auto checkpoint = read_checkpoint(run / "model.lmv");
    const int epoch = checkpoint.training["epoch"].get<int>();
    CHECK(epoch >= 2);
    CHECK_FALSE(fs::exists(run / ".lock"));
    auto resumed = test::run_cli("train " + common + " --out " + run.string() + " --epochs " +
                                 std::to_string(epoch + 2) + " --resume");
    INFO(resumed.output);
    CHECK(resumed.exit_code == 0);
}

TEST_CASE("SIGKILL mid-run leaves no truncated file and the run resumes", "[train][signals]") {
    test::TempDir dir("sigkill");
    write_synthetic_dataset(dir / "data", 16, 12, 4);
    const std::string common =
        "--data " + (dir / "data").string() +
        " --size 12 --filters 4 --hidden 16 --latent 2 --batch 8 --threads 1 --checkpoint-every 1";
    const auto run = dir / "run";
    train_and_signal(common + " --out " + run.string() + " --epochs 100000", dir / "log.txt", 3,
                     "KILL");
    // Every file under its final name is whole: the checkpoint passes its CRC, JSON parses.
    REQUIRE(fs::exists(run / "model.lmv"));
    CHECK_NOTHROW(read_checkpoint(run / "model.lmv"));
    CHECK_NOTHROW(read_json(run / "config.json"));
    // history.csv is rewritten whole after every epoch: each line after the header has all
    // five fields (a torn write would leave a short last line).
    const std::string history = read_file(run / "history.csv");
    CHECK(history.rfind("epoch,loss,reconstruction,kl,seconds\n", 0) == 0);
    CHECK(history.back() == '\n');
    std::istringstream lines(history);
    for (std::string line; std::getline(lines, line);)
        CHECK(std::count(line.begin(), line.end(), ',') == 4);
    // The killed process's lock is stale and is recovered by the resumed run.
    const int epoch = read_checkpoint(run / "model.lmv").training["epoch"].get<int>();
    auto resumed = test::run_cli("train " + common + " --out " + run.string() + " --epochs " +
                                 std::to_string(epoch + 1) + " --resume");
    INFO(resumed.output);
    CHECK(resumed.exit_code == 0);
}
