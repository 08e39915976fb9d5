#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include "core/common/error.h"
#include "core/common/files.h"
#include "core/common/run_lock.h"
#include "tests/support.h"

using namespace lm;

TEST_CASE("a run folder has one writer, and a stale lock is recovered", "[common][lock]") {
    test::TempDir dir("lock");
    const auto run = dir / "run";
    {
        RunLock first(run);
        CHECK(fs::exists(run / ".lock"));
        // A live owner (the parent, seen from a child process) refuses a second claim.
        const pid_t child = ::fork();
        if (child == 0) {
            int code = 1;
            try {
                RunLock second(run);
            } catch (const InputError& e) {
                code = std::string(e.what()).find("in use by process") != std::string::npos ? 0 : 3;
            }
            ::_exit(code);
        }
        int status = 0;
        ::waitpid(child, &status, 0);
        CHECK(WEXITSTATUS(status) == 0);
    }
    CHECK_FALSE(fs::exists(run / ".lock"));
    // A lock left by a process that no longer exists is taken over.
    const pid_t dead = ::fork();
    if (dead == 0) ::_exit(0);
    ::waitpid(dead, nullptr, 0);
    write_file_atomic(run / ".lock", std::to_string(dead) + "\n");
    CHECK_NOTHROW(RunLock(run));
    write_file_atomic(run / ".lock", "garbage");
    CHECK_NOTHROW(RunLock(run));
}
