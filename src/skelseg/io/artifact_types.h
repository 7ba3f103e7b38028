// The job's source artifacts: the scan and the annotations, as the pipeline sees them.
//
// Scan: digest = XXH3-128 of everything fusion reads: the parsed description (format,
//   depth scale, intrinsics, extrinsics, per-frame poses and times, volume hint) and the
//   bytes of every depth and colour image. Computed once per job, when a cache needs it.
// Annotations: digest = XXH3-128 of the annotations file's bytes; digest_for("ground") =
//   of the parsed ground part only (clicks, points, plane), so the ground stage, which
//   reads nothing else, keys on it (StageInputSpec::key_slice) and a node edit skips it;
//   digest_for("clicks") = of every node's clicks only (frame and pixel), for the report's
//   node frames, which a radius edit then leaves alone.
// Sources are given to every run by the job, never read back from the cache, so their
// serialize() is a readable JSON summary and deserialize() is an InternalError.
#pragma once

#include <string>

#include "skelseg/core/annotations.h"
#include "skelseg/core/scan.h"
#include "skelseg/pipeline/artifact.h"

namespace skelseg {

template <>
struct ArtifactTraits<Scan> {
  static constexpr const char* type = "scan";
  static std::string serialize(const Scan& scan);
  static Scan deserialize(const std::string& bytes);
  static std::string digest(const Scan& scan);
};

template <>
struct ArtifactTraits<Annotations> {
  static constexpr const char* type = "annotations";
  static std::string serialize(const Annotations& annotations);
  static Annotations deserialize(const std::string& bytes);
  static std::string digest(const Annotations& annotations);
  static std::string digest_for(const Annotations& annotations, const std::string& slice);
};

}  // namespace skelseg
