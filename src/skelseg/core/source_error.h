// Builds an InputError from a "FILE:/json/pointer" source string (Click.source,
// NodeAnnotation.source), so that the error names the file and the field apart.
// A source without ":/" is taken as the field with an empty file.
#pragma once

#include <string>

#include "skelseg/core/error.h"

namespace skelseg {

inline InputError input_error_at(const std::string& source, const std::string& message) {
  const size_t split = source.rfind(":/");
  if (split == std::string::npos) return InputError("", source, message);
  return InputError(source.substr(0, split), source.substr(split + 1), message);
}

}  // namespace skelseg
