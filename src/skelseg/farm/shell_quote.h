// A string as one POSIX shell word: 'single-quoted', with ' written as '\''.
// Plain words ([A-Za-z0-9_./:=,+-]) stay unquoted so scripts read naturally.
#pragma once

#include <string>

namespace skelseg {

std::string shell_quote(const std::string& word);

}  // namespace skelseg
