#include "skelseg/pipeline/stage_code_digest.h"

namespace skelseg {

std::string stage_code_digest(const std::string& registered_in) {
  // The part after the last "skelseg/": the table's key whatever the build's paths are.
  const std::string marker = "skelseg/";
  const size_t at = registered_in.rfind(marker);
  if (at == std::string::npos) return "";
  const auto& table = stage_code_digests();
  const auto it = table.find(registered_in.substr(at + marker.size()));
  return it == table.end() ? "" : it->second;
}

}  // namespace skelseg
