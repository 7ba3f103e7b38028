#include "skelseg/synth/choose_artifact_blobs.h"

#include <algorithm>

#include "skelseg/core/error.h"
#include "skelseg/synth/synth_random.h"

namespace skelseg {

std::vector<ArtifactBlob> choose_artifact_blobs(const ToyModel& model, int count, int cameras,
                                                uint64_t key) {
  std::vector<ArtifactBlob> blobs;
  if (count <= 0) return blobs;
  double fattest = 0;
  for (const auto& p : model.primitives) fattest = std::max({fattest, p.ra, p.rb});
  std::vector<const Primitive*> fat;
  for (const auto& p : model.primitives)
    if (std::max(p.ra, p.rb) >= 0.6 * fattest) fat.push_back(&p);
  if (fat.empty()) throw InternalError("choose_artifact_blobs: the toy has no primitives");

  for (int b = 0; b < count; ++b) {
    SynthRng rng(stream_key(key, {static_cast<uint64_t>(b)}));
    const Primitive& p = *fat[rng.below(fat.size())];
    const double t = p.is_sphere() ? 0.0 : rng.uniform(0.2, 0.8);
    ArtifactBlob blob;
    blob.centre = p.a + t * (p.b - p.a);
    const double depth = -toy_sdf(model, blob.centre);  // never deeper than the truth
    blob.radius = std::min(0.3 * (p.ra + t * (p.rb - p.ra)), depth - kArtifactBlobClearance);
    if (blob.radius < 0.003) {
      throw InternalError("choose_artifact_blobs: no room for a blob inside " + p.name);
    }
    const int first = static_cast<int>(rng.below(static_cast<uint64_t>(cameras)));
    for (int m = 0; m < kArtifactFramesPerBlob; ++m) {
      blob.frames.push_back((first + m * cameras / kArtifactFramesPerBlob) % cameras);
    }
    blobs.push_back(blob);
  }
  return blobs;
}

}  // namespace skelseg
