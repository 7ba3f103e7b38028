#include "skelseg/pipeline/stage_registry.h"

#include "skelseg/fusion/register_fusion_stages.h"

namespace skelseg {

// One line per concern, declared in that concern's header. Kept explicit so the
// static library never drops a stage.
void register_builtin_stages(StageRegistry& registry) {
  register_fusion_stages(registry);
}

}  // namespace skelseg
