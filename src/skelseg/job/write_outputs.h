// An output folder that appears whole or not at all.
//
// OutputFolder(final): makes a staging folder beside `final` (".NAME.tmp-PID-RANDOM");
//   an InputError when `final` exists and is not a folder or its parent cannot be made.
// staging(): where the job writes its files. write_text(): writes and fsyncs one file.
// commit(): fsyncs, renames an existing `final` aside, renames staging onto `final`,
//   removes the old one. A process killed before commit() leaves the previous outputs;
//   killed between the two renames, it leaves none (the previous ones sit in ".NAME.old-*").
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
