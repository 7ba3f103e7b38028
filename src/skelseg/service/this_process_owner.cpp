#include <unistd.h>

#include "skelseg/service/spool_owner.h"

namespace skelseg {

SpoolOwner this_process_owner() {
  SpoolOwner owner;
  char host[256] = {};
  owner.host = ::gethostname(host, sizeof host - 1) == 0 && host[0] ? host : "localhost";
  owner.pid = static_cast<long>(::getpid());
  owner.start_ticks = process_start_ticks(owner.pid).value_or(0);
  return owner;
}

}  // namespace skelseg
