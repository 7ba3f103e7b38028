#include "skelseg/job/write_outputs.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>

#include "skelseg/core/error.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {
std::string unique_suffix() {
  std::random_device rd;
  return std::to_string(::getpid()) + "-" + std::to_string(rd() % 100000000);
}

void fsync_path(const fs::path& path, int flags) {
  int fd = ::open(path.c_str(), flags);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

void fsync_tree(const fs::path& dir) {
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file()) fsync_path(entry.path(), O_RDONLY);
    else if (entry.is_directory()) fsync_path(entry.path(), O_RDONLY | O_DIRECTORY);
  }
  fsync_path(dir, O_RDONLY | O_DIRECTORY);
}
}  // namespace

void write_file_synced(const fs::path& path, const std::string& bytes) {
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
  staging_ = parent / ("." + final_.filename().string() + ".tmp-" + unique_suffix());
  fs::create_directory(staging_, ec);
  if (ec) throw InputError(parent.string(), "", "cannot write in the output folder's parent: " + ec.message());
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void OutputFolder::write_text(const std::string& file_name, const std::string& text) const {
  write_file_synced(staging_ / file_name, text);
}

void OutputFolder::commit() {
  fsync_tree(staging_);
  std::error_code ec;
  fs::path parent = staging_.parent_path();
  fs::path old;
  if (fs::exists(final_, ec)) {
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
