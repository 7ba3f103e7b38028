// The skeleton's key slices (ArtifactTraits<Skeleton3d>::digest_for, register_skeleton_stages.h),
// which decide what a node edit reruns: a bone item "parent->child" keys on its two nodes'
// positions and radii only; "tree" (the report's bone legend) on names and parents only;
// "nodes" (the report's node frames) on those, the positions and the reprojection errors,
// never the radii. Each slice must change exactly when what it covers changes.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "skelseg/skeleton/register_skeleton_stages.h"

namespace {

using namespace skelseg;

// pelvis -> spine -> head, pelvis -> hip -> knee.
Skeleton3d small_skeleton() {
  Skeleton3d s;
  s.tree.names = {"pelvis", "spine", "head", "hip", "knee"};
  s.tree.parent = {-1, 0, 1, 0, 3};
  const double heights[] = {0.07, 0.11, 0.16, 0.065, 0.04};
  for (size_t n = 0; n < s.tree.names.size(); ++n) {
    SkeletonNode3d node;
    node.name = s.tree.names[n];
    node.position = Eigen::Vector3d(n >= 3 ? 0.02 : 0.0, heights[n], 0.0);
    node.radius = 0.02 + 0.001 * double(n);
    node.reprojection_px = {0.4, 0.7};
    node.triangulated = true;
    s.nodes.push_back(node);
  }
  return s;
}

std::string slice(const Skeleton3d& s, const std::string& item) { return ArtifactTraits<Skeleton3d>::digest_for(s, item); }

struct Edit {
  const char* what;
  std::function<void(Skeleton3d&)> apply;
  // Which slices must change: bone spine->head, bone hip->knee, "tree", "nodes".
  bool spine_head, hip_knee, tree, nodes;
};

TEST(SkeletonDigestFor, EachSliceChangesExactlyWithWhatItCovers) {
  const Skeleton3d base = small_skeleton();
  const Edit edits[] = {
      {"head radius", [](Skeleton3d& s) { s.nodes[2].radius = 0.03; }, true, false, false, false},
      {"head radius to be estimated", [](Skeleton3d& s) { s.nodes[2].radius.reset(); }, true, false, false, false},
      {"head position", [](Skeleton3d& s) { s.nodes[2].position.y() += 0.001; }, true, false, false, true},
      {"knee radius", [](Skeleton3d& s) { s.nodes[4].radius = 0.01; }, false, true, false, false},
      {"pelvis position (no bone item here touches it)", [](Skeleton3d& s) { s.nodes[0].position.x() += 0.002; },
       false, false, false, true},
      {"head reprojection error", [](Skeleton3d& s) { s.nodes[2].reprojection_px[1] = 0.9; }, false, false, false, true},
      {"knee reparented to the spine", [](Skeleton3d& s) { s.tree.parent[4] = 1; }, false, false, true, true},
      {"pelvis renamed", [](Skeleton3d& s) { s.tree.names[0] = s.nodes[0].name = "hips"; }, false, false, true, true},
  };
  for (const Edit& e : edits) {
    SCOPED_TRACE(e.what);
    Skeleton3d edited = base;
    e.apply(edited);
    EXPECT_EQ(slice(edited, "spine->head") != slice(base, "spine->head"), e.spine_head);
    EXPECT_EQ(slice(edited, "hip->knee") != slice(base, "hip->knee"), e.hip_knee);
    EXPECT_EQ(slice(edited, "tree") != slice(base, "tree"), e.tree);
    EXPECT_EQ(slice(edited, "nodes") != slice(base, "nodes"), e.nodes);
  }
}

TEST(SkeletonDigestFor, SlicesAreDistinctAndAnythingElseIsTheWholeSkeleton) {
  const Skeleton3d s = small_skeleton();
  EXPECT_NE(slice(s, "tree"), slice(s, "nodes"));
  EXPECT_NE(slice(s, "spine->head"), slice(s, "hip->knee"));
  // Not a bone of this tree, or not a slice at all: the digest of the whole skeleton, so
  // any edit changes it.
  const std::string whole = slice(s, "no->such");
  EXPECT_EQ(slice(s, "something"), whole);
  Skeleton3d edited = s;
  edited.nodes[4].radius = 0.05;
  EXPECT_NE(slice(edited, "no->such"), whole);
  // The same content gives the same digest.
  EXPECT_EQ(slice(small_skeleton(), "hip->knee"), slice(s, "hip->knee"));
}

}  // namespace
