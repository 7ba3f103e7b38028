// Cache entry data through the registered deserializer of every artifact type a built-in
// stage outputs. Input: the type name, a newline, the entry's data bytes (an unknown type
// name picks a type by the name's length, so mutations of the name still test something). run_pipeline treats any
// std::exception from a deserializer as "cannot be read back: recompute" (stage_registry.h),
// so those are accepted; a value that deserializes must serialize again.
#include <set>

#include "fuzz_support.h"
#include "skelseg/pipeline/stage_registry.h"

namespace skelseg::fuzz {

int fuzz_cache_entry(const uint8_t* data, size_t size) {
  static const StageRegistry registry = [] {
    StageRegistry r;
    register_builtin_stages(r);
    return r;
  }();
  static const std::vector<std::string> types = [] {
    std::set<std::string> names;
    for (const auto& stage : registry.stages()) names.insert(stage->output_type);
    return std::vector<std::string>(names.begin(), names.end());
  }();
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t newline = input.find('\n');
  if (newline == std::string::npos || types.empty()) return 0;
  const std::string name = input.substr(0, newline);
  const std::string bytes = input.substr(newline + 1);
  const ArtifactDeserializer* deserialize = registry.deserializer(name);
  if (!deserialize) deserialize = registry.deserializer(types[name.size() % types.size()]);
  if (!deserialize) return 0;
  ArtifactPtr value;
  try {
    value = (*deserialize)(bytes, "0123456789abcdef0123456789abcdef");
  } catch (const std::exception&) {
    return 0;
  }
  value->serialize();
  return 0;
}

}  // namespace skelseg::fuzz
