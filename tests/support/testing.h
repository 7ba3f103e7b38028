// Shared helpers for the test suite: scratch folders, running the skelseg binary,
// and where the shared data lives.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace skelseg::testing {

// A fresh folder under the build tree's scratch space, removed at destruction
// unless SKELSEG_KEEP_TEST_FILES=1.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name);
  ~ScratchDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& child) const { return path_ / child; }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs the built skelseg binary with arguments (no shell quoting needed).
CommandResult run_skelseg(const std::vector<std::string>& args);
// Runs any command line through /bin/sh.
CommandResult run_shell(const std::string& command);

// ../shared/ beside the repository (FORMATS.md, external data).
std::filesystem::path shared_dir();
std::filesystem::path repo_dir();
std::filesystem::path skelseg_binary();

// The what() of the InputError that f throws, or "no error" (other exceptions escape).
std::string error_of(const std::function<void()>& f);

void write_text(const std::filesystem::path& path, const std::string& text);
std::string read_text(const std::filesystem::path& path);

}  // namespace skelseg::testing
