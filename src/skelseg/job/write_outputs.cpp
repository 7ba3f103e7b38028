#include "skelseg/job/write_outputs.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE (glibc >= 2.28)
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>
#include <vector>

#include "skelseg/core/error.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {
std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "localhost";
  return buf;
}

// HOST-PID-RANDOM: the host and pid tell a later run whether the writer is gone.
std::string unique_suffix() {
  std::random_device rd;
  return host_name() + "-" + std::to_string(::getpid()) + "-" + std::to_string(rd() % 100000000);
}

// True when `suffix` (HOST-PID-RANDOM) names a process on this host that no longer runs.
bool writer_is_gone(const std::string& suffix) {
  const size_t last = suffix.rfind('-');
  if (last == std::string::npos || last == 0) return false;
  const size_t before = suffix.rfind('-', last - 1);
  if (before == std::string::npos) return false;
  if (suffix.substr(0, before) != host_name()) return false;  // another host's: not ours to judge
  const std::string pid_text = suffix.substr(before + 1, last - before - 1);
  if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) return false;
  const long pid = std::stol(pid_text);
  if (pid <= 0 || pid == ::getpid()) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

// Folders left by killed writers of `final_dir`: a staging folder is dropped; a set of
// previous outputs moved aside (killed between the two renames of the fallback swap)
// is put back when nothing took its place, else dropped.
void clean_up_after_killed_writers(const fs::path& parent, const fs::path& final_dir) {
  const std::string tmp_prefix = "." + final_dir.filename().string() + ".tmp-";
  const std::string old_prefix = "." + final_dir.filename().string() + ".old-";
  std::error_code ec;
  std::vector<fs::path> stale_tmp, stale_old;
  for (const auto& entry : fs::directory_iterator(parent, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(tmp_prefix, 0) == 0 && writer_is_gone(name.substr(tmp_prefix.size())))
      stale_tmp.push_back(entry.path());
    else if (name.rfind(old_prefix, 0) == 0 && writer_is_gone(name.substr(old_prefix.size())))
      stale_old.push_back(entry.path());
  }
  for (const fs::path& p : stale_tmp) fs::remove_all(p, ec);
  for (const fs::path& p : stale_old) {
    if (!fs::exists(final_dir, ec) && ::rename(p.c_str(), final_dir.c_str()) == 0) continue;
    fs::remove_all(p, ec);
  }
}

void fsync_path(const fs::path& path, int flags) {
  int fd = ::open(path.c_str(), flags);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// The staged files are written without waiting for the disk (write_file starts their
// writeback); here every one is made durable before the swap, and a file the disk could
// not take (EIO, ENOSPC at writeback) fails the commit instead of being swapped in.
void fsync_tree(const fs::path& dir) {
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) {
      int fd = ::open(entry.path().c_str(), O_RDONLY | O_CLOEXEC);
      if (fd < 0 || ::fsync(fd) != 0) {
        const int err = errno;
        if (fd >= 0) ::close(fd);
        throw InternalError("cannot write " + entry.path().string() + ": " + std::strerror(err));
      }
      ::close(fd);
    } else if (entry.is_directory()) {
      fsync_path(entry.path(), O_RDONLY | O_DIRECTORY);
    }
  }
  fsync_path(dir, O_RDONLY | O_DIRECTORY);
}
}  // namespace

namespace {

// Creates `path` and writes all of `bytes`; the open descriptor, for the caller to sync
// and close. InternalError (with the OS reason) on failure.
int create_and_write(const fs::path& path, const std::string& bytes) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InternalError("cannot create " + path.string() + ": " + std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      int err = errno;
      ::close(fd);
      throw InternalError("cannot write " + path.string() + ": " + std::strerror(err));
    }
    done += static_cast<size_t>(n);
  }
  return fd;
}

}  // namespace

void write_file_synced(const fs::path& path, const std::string& bytes) {
  int fd = create_and_write(path, bytes);
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    throw InternalError("cannot write " + path.string() + ": " + std::strerror(errno));
  }
}

OutputFolder::OutputFolder(fs::path final_dir) : final_(std::move(final_dir)) {
  std::error_code ec;
  if (final_.filename().empty()) final_ = final_.parent_path();  // "out/" -> "out"
  if (fs::exists(final_, ec) && !fs::is_directory(final_, ec)) {
    throw InputError(final_.string(), "", "output path exists and is not a folder");
  }
  fs::path parent = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string(), "", "cannot create the output folder's parent: " + ec.message());
  clean_up_after_killed_writers(parent, final_);
  staging_ = parent / ("." + final_.filename().string() + ".tmp-" + unique_suffix());
  fs::create_directory(staging_, ec);
  if (ec) throw InputError(parent.string(), "", "cannot write in the output folder's parent: " + ec.message());
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void OutputFolder::write_file(const std::string& file_name, const std::string& bytes) const {
  const fs::path path = staging_ / file_name;
  int fd = create_and_write(path, bytes);
  // Starts the writeback now, without waiting for it: commit()'s fsync then finds most of
  // the data on disk already (the outputs of a 265k-voxel toy are about 45 MB).
  ::sync_file_range(fd, 0, 0, SYNC_FILE_RANGE_WRITE);
  if (::close(fd) != 0) throw InternalError("cannot write " + path.string() + ": " + std::strerror(errno));
}

void OutputFolder::write_text(const std::string& file_name, const std::string& text) const {
  write_file(file_name, text);
}

void OutputFolder::commit() {
  fsync_tree(staging_);
  std::error_code ec;
  fs::path parent = staging_.parent_path();
  fs::path old;
  if (fs::exists(final_, ec)) {
    // One atomic swap: `final` is the previous outputs or the new ones at every instant.
    // The previous ones end up under the staging name and are removed after.
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) == 0) {
      committed_ = true;
      fsync_path(parent, O_RDONLY | O_DIRECTORY);
      fs::remove_all(staging_, ec);
      return;
    }
    // A file system without RENAME_EXCHANGE: two renames, with a moment of no outputs.
    if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
      throw InternalError("cannot swap the outputs into " + final_.string() + ": " + std::strerror(errno));
    old = parent / ("." + final_.filename().string() + ".old-" + unique_suffix());
    fs::rename(final_, old, ec);
    if (ec) throw InternalError("cannot move the previous outputs aside: " + ec.message());
  }
  fs::rename(staging_, final_, ec);
  if (ec) throw InternalError("cannot move the outputs into " + final_.string() + ": " + ec.message());
  committed_ = true;
  fsync_path(parent, O_RDONLY | O_DIRECTORY);
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace skelseg
