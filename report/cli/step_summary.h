// CI step summaries: when GITHUB_STEP_SUMMARY names a file (GitHub Actions sets it for every
// step), `report` and `compare` append their summary.md to it, so the job page shows the
// headline table. Unset or empty: nothing happens.
#pragma once

#include <filesystem>

namespace lm::cli {

// Appends the bytes of `summary` and a blank line to $GITHUB_STEP_SUMMARY (created when absent).
// throws InputError naming the file when it cannot be appended to.
void append_step_summary(const std::filesystem::path& summary);

}  // namespace lm::cli
