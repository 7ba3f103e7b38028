// A job's memory budget, and the refusal when an estimate of what it needs exceeds it.
//
// A farm runs many jobs on shared nodes: a job that would not fit must say so before
// it allocates, with the numbers, rather than be killed by the kernel's OOM killer
// halfway (which a scheduler cannot tell from a crash).
//
// available_memory_bytes(): what this process may still take, in bytes: MemAvailable
//   from /proc/meminfo, lowered to the remaining room of this process's memory cgroup
//   (v2 memory.max - memory.current, or v1 memory.limit_in_bytes - memory.usage_in_bytes)
//   when one is set, as under Slurm or a container. 0 when nothing can be read.
// MemoryBudget: bytes == 0 means unlimited; `source` says where the figure came from,
//   for messages ("--memory-budget", "the memory available").
// check_memory_budget: throws OverBudgetError (exit code 4) when needed > budget,
//   naming the input that asks for the memory (file and field, as InputError does),
//   what needs it, both figures and the budget's source.
#pragma once

#include <cstdint>
#include <string>

#include "skelseg/core/error.h"

namespace skelseg {

struct MemoryBudget {
  uint64_t bytes = 0;  // 0 = unlimited
  std::string source;  // where the figure came from
};

// The input asks for more memory than the job may use. An InputError (it names the
// file and field that ask for it), with its own exit code: a scheduler may rerun the
// job on a bigger node, which would not help bad data.
class OverBudgetError : public InputError {
 public:
  using InputError::InputError;
};

uint64_t available_memory_bytes();

// The default budget: all of available_memory_bytes() (unlimited when unknown).
MemoryBudget default_memory_budget();

void check_memory_budget(uint64_t needed_bytes, const MemoryBudget& budget, const std::string& file,
                         const std::string& field, const std::string& what);

// A size as a user writes it: "0" (unlimited), "2000000000", "512M", "8G", "1.5GB",
// "300MiB" (k/M/G/T decimal, Ki/Mi/Gi/Ti binary; a trailing "B" optional). InputError
// naming `source` (e.g. "--memory-budget") otherwise.
uint64_t parse_byte_size(const std::string& text, const std::string& source);

// "1.5 GB", "310 MB", "12 kB": decimal units, 2-3 significant digits.
std::string format_bytes(uint64_t bytes);

}  // namespace skelseg
