// A run folder read whole for reporting (figures, report, compare): every file of the run
// through core/data/run_folder.h's readers, plus ablation.json (report/ablation.h), the
// figures in RUN/figures and the data set folder that config.json names. config.json marks a
// run folder; every other file is optional; a file that exists but is malformed throws
// InputError naming it. Nothing here renders or writes.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/data/run_folder.h"

namespace lm {

// throws InputError: RUN is not a folder, has no config.json (when config_required), or one
// of its files is malformed: a bad line, a non-finite number in a CSV, a JSON field of the
// wrong type (naming the file, the field and the line where there is one).
RunFolder read_run_folder(const std::filesystem::path& dir, bool config_required = true);

// Thesis wording and figure numbers of the three cases ("" / 0 for other keys).
std::string case_title(const std::string& key);
int case_index(const std::string& key);  // 1..3, or 0

// The member `key` of `object`, or a JSON null when object is not an object or lacks it.
const nlohmann::json& json_field(const nlohmann::json& object, const std::string& key);
const nlohmann::json& json_null();

}  // namespace lm
