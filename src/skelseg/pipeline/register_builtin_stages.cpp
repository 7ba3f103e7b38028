#include "skelseg/pipeline/stage_registry.h"

#include "skelseg/cleanup/register_cleanup_stages.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/mesh/register_mesh_stages.h"
#include "skelseg/report/register_report_stages.h"
#include "skelseg/segment/register_segment_stages.h"
#include "skelseg/skin/register_skin_stages.h"
#include "skelseg/fusion/register_fusion_stages.h"
#include "skelseg/texture/register_texture_stages.h"
#include "skelseg/skeleton/register_skeleton_stages.h"

namespace skelseg {

// One line per concern, declared in that concern's header. Kept explicit so the
// static library never drops a stage.
void register_builtin_stages(StageRegistry& registry) {
  register_fusion_stages(registry);
  register_cleanup_stages(registry);
  register_skeleton_stages(registry);
  register_distance_stages(registry);
  register_segment_stages(registry);
  register_mesh_stages(registry);
  register_skin_stages(registry);
  register_texture_stages(registry);
  register_report_stages(registry);
}

}  // namespace skelseg
