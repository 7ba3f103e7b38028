#include "skelseg/core/memory_budget.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

namespace skelseg {

namespace {

// The first whole number in a file, or nullopt-like 0 with ok = false ("max" and missing
// files are no limit).
bool read_number(const std::string& path, uint64_t* value) {
  std::ifstream in(path);
  unsigned long long v = 0;
  if (!(in >> v)) return false;
  *value = v;
  return true;
}

uint64_t meminfo_available() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  uint64_t kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit) {
    if (key == "MemAvailable:") return kb * 1024;
  }
  return 0;
}

// Room left in this process's memory cgroup; max() when no limit is set or readable.
uint64_t cgroup_room() {
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  uint64_t room = std::numeric_limits<uint64_t>::max();
  auto consider = [&room](const std::string& limit_file, const std::string& usage_file) {
    uint64_t limit = 0, usage = 0;
    // v1 reports "no limit" as a huge page-rounded number: treat anything past 2^60 as none.
    if (!read_number(limit_file, &limit) || limit >= (uint64_t(1) << 60)) return false;
    if (!read_number(usage_file, &usage)) usage = 0;
    room = std::min(room, limit > usage ? limit - usage : 0);
    return true;
  };
  while (std::getline(in, line)) {
    // "hierarchy-id:controllers:path"
    const size_t a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = line.substr(a + 1, b - a - 1), path = line.substr(b + 1);
    if (controllers.empty()) {  // cgroup v2
      const std::string dir = "/sys/fs/cgroup" + (path == "/" ? std::string() : path);
      consider(dir + "/memory.max", dir + "/memory.current");
    } else if ((',' + controllers + ',').find(",memory,") != std::string::npos) {  // v1
      // Inside a cgroup namespace the path may not exist under the mount: the mount's
      // root is then this process's group.
      const std::string root = "/sys/fs/cgroup/memory";
      if (!consider(root + path + "/memory.limit_in_bytes", root + path + "/memory.usage_in_bytes"))
        consider(root + "/memory.limit_in_bytes", root + "/memory.usage_in_bytes");
    }
  }
  return room;
}

}  // namespace

uint64_t available_memory_bytes() {
  const uint64_t available = meminfo_available();
  const uint64_t room = cgroup_room();
  if (available == 0) return room == std::numeric_limits<uint64_t>::max() ? 0 : room;
  return std::min(available, room);
}

MemoryBudget default_memory_budget() { return MemoryBudget{available_memory_bytes(), "the memory available"}; }

uint64_t parse_byte_size(const std::string& text, const std::string& source) {
  auto bad = [&] {
    return InputError(source, "", "expected a size such as 0 (unlimited), 512M, 8G or 1.5GB, got \"" + text + "\"");
  };
  size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    throw bad();
  }
  std::string unit = text.substr(used);
  if (!unit.empty() && unit.back() == 'B') unit.pop_back();
  double scale = 1;
  if (unit.empty()) scale = 1;
  else if (unit == "k" || unit == "K") scale = 1e3;
  else if (unit == "M") scale = 1e6;
  else if (unit == "G") scale = 1e9;
  else if (unit == "T") scale = 1e12;
  else if (unit == "Ki") scale = 1024.0;
  else if (unit == "Mi") scale = 1024.0 * 1024;
  else if (unit == "Gi") scale = 1024.0 * 1024 * 1024;
  else if (unit == "Ti") scale = 1024.0 * 1024 * 1024 * 1024;
  else throw bad();
  const double bytes = value * scale;
  if (!std::isfinite(bytes) || bytes < 0 || bytes > 1.8e19) throw bad();
  return static_cast<uint64_t>(bytes);
}

std::string format_bytes(uint64_t bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1000.0 && u < 5) {
    v /= 1000.0;
    ++u;
  }
  char text[32];
  std::snprintf(text, sizeof text, v < 10 && u > 0 ? "%.1f %s" : "%.0f %s", v, units[u]);
  return text;
}

void check_memory_budget(uint64_t needed_bytes, const MemoryBudget& budget, const std::string& file,
                         const std::string& field, const std::string& what) {
  if (budget.bytes == 0 || needed_bytes <= budget.bytes) return;
  throw OverBudgetError(file, field,
                        what + " would need about " + format_bytes(needed_bytes) + ", more than the memory budget of " +
                            format_bytes(budget.bytes) + " (" + budget.source +
                            "); lower the resolution or the number of nodes, or raise --memory-budget");
}

}  // namespace skelseg
