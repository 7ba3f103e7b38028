#include <signal.h>

#include <cerrno>

#include "skelseg/service/spool_owner.h"

namespace skelseg {

bool owner_is_alive(const SpoolOwner& owner) {
  if (owner.host != this_process_owner().host) return true;
  if (owner.pid <= 0) return false;
  if (::kill(static_cast<pid_t>(owner.pid), 0) != 0 && errno == ESRCH) return false;
  // The pid exists (EPERM: another user's, still a process): is it the same process?
  const std::optional<unsigned long long> ticks = process_start_ticks(owner.pid);
  if (!ticks) return true;  // no /proc: trust the pid
  return *ticks == owner.start_ticks;
}

}  // namespace skelseg
