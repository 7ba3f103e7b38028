// An output folder that appears whole or not at all.
//
// OutputFolder(final): makes a staging folder beside `final` (".NAME.tmp-HOST-PID-RANDOM");
//   an InputError when `final` exists and is not a folder or its parent cannot be made.
//   It first removes what killed writers of `final` on this host left beside it (their
//   pid is gone): staging folders, and previous outputs moved aside (put back when
//   `final` is missing).
// staging(): where the job writes its files. write_file() / write_text(): write one file
//   into it and start its writeback, without waiting for the disk.
// commit(): fsyncs the staging tree (a file that cannot be made durable is an
//   InternalError and nothing is swapped), then swaps it with an existing `final` in one
//   renameat2(RENAME_EXCHANGE) and removes the previous outputs; with no `final`, one
//   rename. A process killed at any point leaves the previous outputs or the new ones,
//   whole. On a file system without RENAME_EXCHANGE it falls back to two renames, and a
//   kill between them leaves none (the previous ones sit in ".NAME.old-*" until the next
//   OutputFolder for `final` puts them back).
// Destroyed without commit() (an error): the staging folder is removed.
#pragma once

#include <filesystem>
#include <string>

namespace skelseg {

class OutputFolder {
 public:
  explicit OutputFolder(std::filesystem::path final_dir);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& final_dir() const { return final_; }
  void write_file(const std::string& file_name, const std::string& bytes) const;
  void write_text(const std::string& file_name, const std::string& text) const;
  void commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

// Writes bytes to `path` and fsyncs it; InternalError (with the OS reason) on failure.
void write_file_synced(const std::filesystem::path& path, const std::string& bytes);

}  // namespace skelseg
