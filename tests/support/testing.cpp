#include "testing.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "skelseg/core/error.h"

namespace skelseg::testing {

namespace fs = std::filesystem;

ScratchDir::ScratchDir(const std::string& name) {
  std::random_device rd;
  fs::path base = fs::temp_directory_path() / "skelseg-tests";
  fs::create_directories(base);
  path_ = base / (name + "-" + std::to_string(::getpid()) + "-" + std::to_string(rd() % 1000000));
  fs::remove_all(path_);
  fs::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  const char* keep = std::getenv("SKELSEG_KEEP_TEST_FILES");
  if (keep && std::string(keep) == "1") return;
  std::error_code ec;
  fs::remove_all(path_, ec);
}

static std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

CommandResult run_shell(const std::string& command) {
  CommandResult result;
  std::string full = command + " 2>&1";
  FILE* pipe = ::popen(full.c_str(), "r");
  if (!pipe) throw std::runtime_error("popen failed for: " + command);
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) result.output.append(buf.data(), n);
  int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

CommandResult run_skelseg(const std::vector<std::string>& args) {
  std::string cmd = shell_quote(skelseg_binary().string());
  for (const auto& a : args) cmd += " " + shell_quote(a);
  return run_shell(cmd);
}

fs::path skelseg_binary() { return SKELSEG_BINARY; }
fs::path repo_dir() { return SKELSEG_SOURCE_DIR; }
fs::path shared_dir() {
  const char* env = std::getenv("SKELSEG_SHARED_DIR");
  if (env && *env) return env;
  return fs::weakly_canonical(fs::path(SKELSEG_SHARED_DIR));
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const skelseg::InputError& e) {
    return e.what();
  }
  return "no error";
}

// SKELSEG_TEST_INPUTS_DIR=DIR: every file the tests write is also copied to
// DIR/<pid>-<n>__<its path, '/' as '%'>, so fuzz/make_corpora.sh can seed the fuzzers with
// the bad-input tests' files (grouped by name and folder).
static void record_test_input(const fs::path& path, const std::string& text) {
  const char* dir = std::getenv("SKELSEG_TEST_INPUTS_DIR");
  if (!dir || !*dir) return;
  static int count = 0;
  std::string flat = fs::absolute(path).lexically_normal().string();
  std::replace(flat.begin(), flat.end(), '/', '%');
  fs::create_directories(dir);
  std::ofstream copy(fs::path(dir) / (std::to_string(::getpid()) + "-" + std::to_string(count++) + "__" + flat),
                     std::ios::binary);
  copy << text;
}

void write_text(const fs::path& path, const std::string& text) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
  record_test_input(path, text);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace skelseg::testing
