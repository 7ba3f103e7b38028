// Who owns a claimed job: the daemon process, told apart across restarts.
//
// SpoolOwner: host name, pid, and the process's start time (clock ticks since boot,
//   /proc/PID/stat field 22) so that a pid reused by another process is not mistaken
//   for the owner. folder_name(): "HOST.PID.START", the owner's folder under running/.
// this_process_owner(): the calling process.
// owner_is_alive(owner): false only when sure the owner is gone: same host, and no
//   process with that pid or one that started at another time. Another host's owner
//   counts as alive (its pids cannot be checked from here).
// owner_json / owner_from_json: owner.json's content ({"host", "pid", "start_ticks"});
//   owner_from_json returns nullopt for a file that is not one.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace skelseg {

struct SpoolOwner {
  std::string host;
  long pid = 0;
  unsigned long long start_ticks = 0;
  std::string folder_name() const {
    return host + "." + std::to_string(pid) + "." + std::to_string(start_ticks);
  }
};

SpoolOwner this_process_owner();
bool owner_is_alive(const SpoolOwner& owner);
nlohmann::json owner_json(const SpoolOwner& owner);
std::optional<SpoolOwner> owner_from_json(const nlohmann::json& json);

// The start time of process `pid` in clock ticks since boot; nullopt when there is none.
std::optional<unsigned long long> process_start_ticks(long pid);

}  // namespace skelseg
