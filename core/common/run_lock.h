// An exclusive claim on a run folder for one process: RUN/.lock holds the owner's pid.
// A second process that tries to claim a folder whose owner is alive gets an InputError
// naming the folder and the pid; a lock left by a dead process (killed run) is taken over.
// The lock file is removed when the object dies.
#pragma once

#include <filesystem>

namespace lm {

class RunLock {
  public:
    // Creates `folder` when missing. throws InputError when another live process holds it.
    explicit RunLock(const std::filesystem::path& folder);
    ~RunLock();
    RunLock(const RunLock&) = delete;
    RunLock& operator=(const RunLock&) = delete;

  private:
    std::filesystem::path file_;
};

}  // namespace lm
