#include "skelseg/pipeline/stage_registry.h"

namespace skelseg {

// One line per concern, e.g. `register_fusion_stages(registry);`, declared in that
// concern's header. Kept explicit so the static library never drops a stage.
void register_builtin_stages(StageRegistry& registry) { (void)registry; }

}  // namespace skelseg
