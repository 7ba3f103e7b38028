// A pose file for `skelseg synth --model` (skelseg-pose/1) through read_model_pose: the
// skeleton inline, or in a second file beside it (the input's second part, as
// skeleton.json, which a pose names with "skeleton": "skeleton.json").
#include "fuzz_support.h"
#include "skelseg/core/error.h"
#include "skelseg/synth/read_model_pose.h"

namespace skelseg::fuzz {

int fuzz_read_model_pose(const uint8_t* data, size_t size) {
  const std::vector<std::string> parts = split_parts(data, size, 2);
  write_or_remove_scratch("model_pose/skeleton.json", parts[1]);
  const auto file = write_scratch("model_pose/pose.json", parts[0]);
  try {
    const ModelPose pose = read_model_pose(file);
    // What reads is whole: one place per template node, weights only on nodes that move.
    if (pose.nodes.size() != size_t(pose.tree.size())) throw InternalError("read_model_pose: nodes missing");
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace skelseg::fuzz
