#include "skelseg/service/spool_owner.h"

namespace skelseg {

nlohmann::json owner_json(const SpoolOwner& owner) {
  return {{"host", owner.host}, {"pid", owner.pid}, {"start_ticks", owner.start_ticks}};
}

std::optional<SpoolOwner> owner_from_json(const nlohmann::json& json) {
  if (!json.is_object() || !json.contains("host") || !json.contains("pid") || !json.contains("start_ticks") ||
      !json["host"].is_string() || !json["pid"].is_number_integer() || !json["start_ticks"].is_number_integer())
    return std::nullopt;
  SpoolOwner owner;
  owner.host = json["host"].get<std::string>();
  owner.pid = json["pid"].get<long>();
  owner.start_ticks = json["start_ticks"].get<unsigned long long>();
  return owner;
}

}  // namespace skelseg
