#include "fuzz_support.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace skelseg::fuzz {

namespace fs = std::filesystem;

namespace {
struct Scratch {
  fs::path path;
  Scratch() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/skelseg-fuzz-XXXXXX";
    if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed for " + pattern);
    path = pattern;
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
}  // namespace

const fs::path& scratch_dir() {
  static Scratch scratch;
  return scratch.path;
}

fs::path write_scratch(const std::string& relative, const std::string& bytes) {
  fs::path p = scratch_dir() / relative;
  // POSIX calls, not std::ofstream: every execution writes its input, and a filebuf's
  // 8 KB buffer (fresh, quarantined memory under ASan) cost more than the reader under test.
  int fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0 && errno == ENOENT) {
    fs::create_directories(p.parent_path());
    fd = ::open(p.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  }
  if (fd < 0) throw std::runtime_error("cannot open " + p.string() + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      throw std::runtime_error("cannot write " + p.string());
    }
    done += static_cast<size_t>(n);
  }
  ::close(fd);
  return p;
}

void write_or_remove_scratch(const std::string& relative, const std::string& bytes) {
  if (!bytes.empty()) {
    write_scratch(relative, bytes);
    return;
  }
  if (::unlink((scratch_dir() / relative).c_str()) != 0 && errno != ENOENT) {
    throw std::runtime_error("cannot remove " + (scratch_dir() / relative).string() + ": " + std::strerror(errno));
  }
}

fs::path fresh_scratch_folder(const std::string& relative) {
  fs::path p = scratch_dir() / relative;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::vector<std::string> split_parts(const uint8_t* data, size_t size, size_t parts) {
  std::string all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> out;
  const std::string sep = kPartSeparator;
  size_t at = 0;
  while (out.size() + 1 < parts) {
    size_t next = all.find(sep, at);
    if (next == std::string::npos) break;
    out.push_back(all.substr(at, next - at));
    at = next + sep.size();
  }
  out.push_back(all.substr(std::min(at, all.size())));
  out.resize(parts);
  return out;
}

const std::vector<FuzzEntry>& fuzz_entries() {
  static const std::vector<FuzzEntry> entries = {
      {"fuzz_read_scan", fuzz_read_scan},
      {"fuzz_read_annotations", fuzz_read_annotations},
      {"fuzz_read_tum", fuzz_read_tum},
      {"fuzz_read_7scenes", fuzz_read_7scenes},
      {"fuzz_load_frame", fuzz_load_frame},
      {"fuzz_read_job_manifest", fuzz_read_job_manifest},
      {"fuzz_read_farm_jobs", fuzz_read_farm_jobs},
      {"fuzz_read_calibration", fuzz_read_calibration},
      {"fuzz_read_marker_board", fuzz_read_marker_board},
      {"fuzz_read_model_pose", fuzz_read_model_pose},
      {"fuzz_cache_manifest", fuzz_cache_manifest},
      {"fuzz_cache_entry", fuzz_cache_entry},
  };
  return entries;
}

}  // namespace skelseg::fuzz
