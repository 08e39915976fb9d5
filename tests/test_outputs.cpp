// Unwritable and full outputs (issue 7): a read-only run folder and a file-size limit that
// fills the "disk" mid-run. Each command exits 2 with one line naming the file it could not
// write, and every file that was there before is byte-identical afterwards.
#include <catch2/catch.hpp>

#include <sys/mount.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "core/common/files.h"
#include "core/data/synthetic.h"
#include "tests/support.h"

using namespace lm;

namespace {

// Every regular file under `folder` with its SHA-256.
std::map<std::string, std::string> snapshot(const fs::path& folder) {
    std::map<std::string, std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(folder))
        if (e.is_regular_file())
            out[fs::relative(e.path(), folder).string()] = sha256_file(e.path());
    return out;
}

bool no_temporaries(const fs::path& folder) {
    for (const auto& e : fs::recursive_directory_iterator(folder))
        if (e.path().filename().string().find(".tmp.") != std::string::npos) return false;
    return true;
}

std::string train_arguments(const fs::path& data, const fs::path& run, int epochs) {
    return "train --data " + data.string() + " --out " + run.string() +
           " --size 12 --filters 4 --hidden 16 --latent 2 --batch 8 --epochs " +
           std::to_string(epochs) + " --checkpoint-every 1";
}

// A tmpfs of `size` mounted at `where` for the test's lifetime, when this process may mount
// (root in a container with CAP_SYS_ADMIN); otherwise ok() is false and the caller skips.
class TmpfsMount {
  public:
    TmpfsMount(const fs::path& where, const std::string& size) : where_(where) {
        fs::create_directories(where);
        ok_ = ::mount("tmpfs", where.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
    }
    ~TmpfsMount() {
        if (ok_) ::umount2(where_.c_str(), MNT_DETACH);
    }
    TmpfsMount(const TmpfsMount&) = delete;
    TmpfsMount& operator=(const TmpfsMount&) = delete;
    bool ok() const { return ok_; }
    bool remount_read_only() {
        return ::mount("tmpfs", where_.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
    }

  private:
    fs::path where_;
    bool ok_ = false;
};

}  // namespace

TEST_CASE("a full disk (file-size limit) fails with one line and keeps earlier results",
          "[cli][outputs]") {
    test::TempDir dir("full");
    write_synthetic_dataset(dir / "data", 16, 12, 3);
    const fs::path run = dir / "run";
    REQUIRE(test::run_cli(train_arguments(dir / "data", run, 2)).exit_code == 0);
    REQUIRE(test::run_cli("figures --run " + run.string()).exit_code == 0);
    const auto before = snapshot(run);
    REQUIRE(before.count("model.lmv"));

    // 4 KiB per file: config.json and history.csv still fit, the checkpoint (and PNGs) do not.
    // The shell ignores SIGXFSZ so that write() reports EFBIG instead of killing the process.
    const std::string limit = "trap '' XFSZ; ulimit -f 4;";
    const auto resumed = test::run_cli(train_arguments(dir / "data", run, 4) + " --resume", limit);
    INFO(resumed.output);
    CHECK(resumed.exit_code == 2);
    CHECK(resumed.output.find("model.lmv") != std::string::npos);
    CHECK(resumed.output.find("File too large") != std::string::npos);
    CHECK(test::error_lines(resumed.output) == 1);
    CHECK(sha256_file(run / "model.lmv") == before.at("model.lmv"));
    CHECK(no_temporaries(run));

    const auto figures = test::run_cli("figures --run " + run.string(), limit);
    INFO(figures.output);
    CHECK(figures.exit_code == 2);
    CHECK(figures.output.find(".png") != std::string::npos);
    CHECK(no_temporaries(run));
    // Nothing that existed before changed, except the history and config the resumed run
    // rewrote whole (both still parse).
    const auto after = snapshot(run);
    for (const auto& [file, hash] : before) {
        INFO(file);
        REQUIRE(after.count(file));
        if (file != "history.csv" && file != "config.json") CHECK(after.at(file) == hash);
    }
    CHECK_NOTHROW(read_json(run / "config.json"));
    CHECK(read_file(run / "history.csv").rfind("epoch,loss,reconstruction,kl,seconds\n", 0) == 0);

    // With the limit lifted the same commands finish: the failure left nothing in the way.
    CHECK(test::run_cli(train_arguments(dir / "data", run, 4) + " --resume").exit_code == 0);
    CHECK(test::run_cli("figures --run " + run.string()).exit_code == 0);
}

TEST_CASE("a read-only or full run folder fails with one line and keeps earlier results",
          "[cli][outputs]") {
    test::TempDir dir("readonly");
    write_synthetic_dataset(dir / "data", 16, 12, 3);
    TmpfsMount mount(dir / "mnt", "8m");
    if (!mount.ok()) {
        WARN(
            "cannot mount a tmpfs here (needs root with CAP_SYS_ADMIN): read-only and ENOSPC cases "
            "not run");
        return;
    }
    const fs::path run = dir / "mnt/run";
    REQUIRE(test::run_cli(train_arguments(dir / "data", run, 2)).exit_code == 0);
    REQUIRE(test::run_cli("figures --run " + run.string()).exit_code == 0);
    const auto before = snapshot(run);

    // Full: fill the tmpfs to the last few KB, then redraw the figures over the old ones.
    {
        std::string filler(64 * 1024, 'x');
        int blocks = 0;
        for (;; ++blocks) {
            try {
                write_file_atomic(dir / ("mnt/filler-" + std::to_string(blocks)), filler);
            } catch (const std::exception&) {
                break;
            }
        }
        REQUIRE(blocks > 0);
    }
    const auto full = test::run_cli("figures --run " + run.string());
    INFO(full.output);
    CHECK(full.exit_code == 2);
    CHECK(full.output.find("No space left on device") != std::string::npos);
    CHECK(test::error_lines(full.output) == 1);
    CHECK(no_temporaries(run));
    CHECK(snapshot(run).size() >= before.size());
    for (const auto& [file, hash] : before) CHECK(snapshot(run).at(file) == hash);
    for (const auto& e : fs::directory_iterator(dir / "mnt"))
        if (e.path().filename().string().rfind("filler-", 0) == 0) fs::remove(e.path());

    // Read-only: every writing command names the file it could not write.
    REQUIRE(mount.remount_read_only());
    for (const std::string& arguments :
         {train_arguments(dir / "data", run, 3) + " --resume", "figures --run " + run.string(),
          "report --run " + run.string()}) {
        INFO(arguments);
        const auto result = test::run_cli(arguments);
        INFO(result.output);
        CHECK(result.exit_code == 2);
        CHECK(result.output.find("Read-only file system") != std::string::npos);
        CHECK(result.output.find(run.string()) != std::string::npos);
        CHECK(test::error_lines(result.output) == 1);
    }
    for (const auto& [file, hash] : before) CHECK(snapshot(run).at(file) == hash);
}
