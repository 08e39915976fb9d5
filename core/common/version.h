// Where this binary came from: the program version and the git revision of its sources
// ("<12 hex digits>", "-dirty" when built from uncommitted changes, or "unknown").
// The revision lives in one generated file, so a commit recompiles only version.cpp.
#pragma once

namespace lm {

const char* program_version();
const char* source_revision();

}  // namespace lm
