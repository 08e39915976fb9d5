#include "report/cli/step_summary.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "core/common/error.h"
#include "core/common/files.h"

namespace lm::cli {

void append_step_summary(const std::filesystem::path& summary) {
    const char* target = std::getenv("GITHUB_STEP_SUMMARY");
    if (!target || !*target) return;
    // An append, not an atomic replace: other steps' summaries in the file must stay.
    const std::string text = read_file(summary) + "\n";
    std::ofstream out(target, std::ios::binary | std::ios::app);
    if (out) out.write(text.data(), std::streamsize(text.size()));
    out.flush();
    if (!out)
        throw_input_error(std::string("GITHUB_STEP_SUMMARY=") + target,
                          "cannot append the summary to this file");
    std::printf("step summary: appended %s to %s\n", summary.c_str(), target);
}

}  // namespace lm::cli
