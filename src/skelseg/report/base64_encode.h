// Standard base64 (RFC 4648, with padding) of a byte string, for data: URIs.
#pragma once

#include <string>

namespace skelseg {

std::string base64_encode(const std::string& bytes);

}  // namespace skelseg
