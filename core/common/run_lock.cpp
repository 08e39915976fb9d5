#include "core/common/run_lock.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "core/common/error.h"
#include "core/common/files.h"

namespace lm {

namespace {

bool process_alive(pid_t pid) {
    return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM);
}

}  // namespace

RunLock::RunLock(const std::filesystem::path& folder) : file_(folder / ".lock") {
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec) throw_input_error(folder.string(), "cannot create run folder: " + ec.message());
    for (int attempt = 0; attempt < 3; ++attempt) {
        // O_EXCL makes the claim atomic: exactly one process creates the file.
        const int fd = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
        if (fd >= 0) {
            const std::string pid = std::to_string(::getpid()) + "\n";
            const bool ok = ::write(fd, pid.data(), pid.size()) == static_cast<ssize_t>(pid.size());
            ::close(fd);
            if (!ok) throw_input_error(file_.string(), "cannot write the lock file");
            return;
        }
        if (errno != EEXIST)
            throw_input_error(file_.string(),
                              std::string("cannot create the lock file: ") + std::strerror(errno));
        pid_t owner = 0;
        try {
            owner = static_cast<pid_t>(std::stol(read_file(file_)));
        } catch (...) {
            owner = 0;  // empty or garbled: its writer died mid-write
        }
        if (process_alive(owner) && owner != ::getpid())
            throw_input_error(folder.string(), "in use by process " + std::to_string(owner) +
                                                   " (lock file " + file_.filename().string() +
                                                   "); wait for it or stop it");
        std::filesystem::remove(file_, ec);  // stale: its owner is gone
    }
    throw_input_error(file_.string(), "cannot claim the run folder");
}

RunLock::~RunLock() {
    std::error_code ec;
    std::filesystem::remove(file_, ec);
}

}  // namespace lm
