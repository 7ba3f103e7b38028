// The humanoid's girth option (toy_model.h): every radius scales, the joints that do not
// depend on a radius stay, the contacts are re-solved (paws still press on the belly, the
// legs still touch), girth 1 is the standard toy, and the quadruped refuses it.
#include <gtest/gtest.h>

#include "skelseg/core/error.h"
#include "skelseg/synth/toy_model.h"

namespace {

using namespace skelseg;

TEST(ToyGirth, ScalesRadiiKeepsContacts) {
  const ToyModel base = make_toy_model("humanoid", 7);
  const ToyModel same = make_toy_model("humanoid", 7, 1.0);
  const ToyModel fat = make_toy_model("humanoid", 7, 1.55);
  ASSERT_EQ(base.primitives.size(), fat.primitives.size());
  for (size_t i = 0; i < base.nodes.size(); ++i) {
    EXPECT_EQ(base.nodes[i], same.nodes[i]);
    EXPECT_EQ(base.node_radii[i], same.node_radii[i]);
    EXPECT_NEAR(fat.node_radii[i], 1.55 * base.node_radii[i], 1e-12) << base.tree.names[i];
  }
  for (const char* n : {"pelvis", "spine", "neck", "l_shoulder"})
    EXPECT_EQ(fat.nodes[fat.tree.index_of(n)], base.nodes[base.tree.index_of(n)]) << n;
  EXPECT_NEAR(find_primitive(fat, "belly").ra, 1.55 * find_primitive(base, "belly").ra, 1e-12);
  for (const ToyModel* m : {&base, &fat}) {
    for (const char* paw : {"l_paw", "r_paw"}) {
      const double gap = primitive_gap(find_primitive(*m, paw), find_primitive(*m, "belly"));
      EXPECT_LT(gap, -0.5 * kContactOverlap) << paw;
      EXPECT_GT(gap, -2.0 * kContactOverlap) << paw;
    }
    EXPECT_NEAR(primitive_gap(find_primitive(*m, "l_thigh"), find_primitive(*m, "r_thigh")), -kContactOverlap,
                1e-9);
  }
  EXPECT_THROW(make_toy_model("quadruped", 7, 1.2), InternalError);
  EXPECT_THROW(make_toy_model("humanoid", 7, 3.0), InternalError);
}

}  // namespace
