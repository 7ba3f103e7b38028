// The code identity of a stage, for its cache key (issue 26 item 5): a digest of the file
// that registers it and of every project file that file reaches (its includes, their .cpp
// files, transitively), computed at build time by cmake/stage_code_digests.cmake. A stage
// whose code changed misses after an upgrade, an unchanged one still hits, and no
// hand-bumped number can be forgotten (Stage::version stays, for an output change that is
// not in the code: a changed default data file, say).
//
// In : the path of a stage-registration file as the compiler saw it (__builtin_FILE(),
//      absolute or relative, e.g. "../src/skelseg/skin/register_skin_stages.cpp").
// Out: 32 hex digits; "" for a file outside the project's registration files (a test's
//      own stages), whose keys then hold only their version, as before.
#pragma once

#include <map>
#include <string>

namespace skelseg {

// "<module>/register_<x>_stages.cpp" -> digest (the generated table).
const std::map<std::string, std::string>& stage_code_digests();

std::string stage_code_digest(const std::string& registered_in);

}  // namespace skelseg
