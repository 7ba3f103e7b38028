#include "skelseg/regress/describe_source_commit.h"

#include <cstdio>
#include <cstdlib>
#include <string>

#include "skelseg/farm/shell_quote.h"

namespace skelseg {

namespace {

// Runs a shell command; its stdout, or nullopt-like false when it failed.
bool capture(const std::string& command, std::string* out) {
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return false;
  char buf[512];
  out->clear();
  while (size_t n = std::fread(buf, 1, sizeof buf, pipe)) out->append(buf, n);
  return ::pclose(pipe) == 0;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

nlohmann::json describe_source_commit() {
  nlohmann::json out = {{"skelseg_version", SKELSEG_VERSION}, {"commit", nullptr}, {"dirty", nullptr}};
  if (const char* env = std::getenv("SKELSEG_BASELINE_COMMIT"); env && *env) {
    out["commit"] = env;
    out["commit_from"] = "SKELSEG_BASELINE_COMMIT";
    return out;
  }
  const std::string dir = SKELSEG_SOURCE_DIR;
  std::string sha, status;
  const std::string git = "git -C " + shell_quote(dir) + " ";
  if (capture(git + "rev-parse HEAD 2>/dev/null", &sha) && !trimmed(sha).empty()) {
    out["commit"] = trimmed(sha);
    out["commit_from"] = "git rev-parse HEAD in " + dir + " at update time";
    if (capture(git + "status --porcelain --untracked-files=no 2>/dev/null", &status)) out["dirty"] = !trimmed(status).empty();
    return out;
  }
  out["commit_from"] = "unknown (no SKELSEG_BASELINE_COMMIT, no git checkout at " + dir + ")";
  return out;
}

}  // namespace skelseg
