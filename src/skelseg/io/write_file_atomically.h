// Writes a whole file under its final name or not at all.
//
// In: the target path and its bytes. The bytes go to a temporary file beside the target
// (".NAME.tmp-PID-N", same folder so the rename stays on one file system), are fsynced,
// and renamed onto the target; the folder is fsynced after. A reader never sees a half
// file under the final name; a failure removes the temporary file.
// Errors: InternalError "cannot write PATH: reason" (reason from the OS).
#pragma once

#include <string>

namespace skelseg {

void write_file_atomically(const std::string& path, const std::string& bytes);

}  // namespace skelseg
