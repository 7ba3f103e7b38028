// Skin weights (paper 5.3) against truth:
// - a hand-made three-bone fork with hand-set fields, where the Dionne-de Lasa weights,
//   the adjacency rule, the joint sums (two bones leaving one node), the seed case d = 0
//   and unreached bones are computed by hand;
// - a voxelised bar along Y with a chain of three bones, fields by fast marching,
//   vertices on the bar's surface: sums, influence counts, which joints may carry
//   weight, weights deep inside a bone, monotonic blending across a joint, pruning,
//   determinism; and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "distance_solids.h"
#include "skelseg/core/error.h"
#include "skelseg/distance/bone_distances.h"
#include "skelseg/distance/bone_seeds.h"
#include "skelseg/skin/skin_weights.h"

namespace {

using namespace skelseg;
using skelseg::testing::make_grid;
using skelseg::testing::make_mask;

constexpr float kInf = std::numeric_limits<float>::infinity();

double falloff(double d, double a) {
  const double f = 1.0 / ((1 - a) * d + a * d * d);
  return f * f;
}

std::vector<const std::vector<float>*> pointers(const std::vector<std::vector<float>>& fields) {
  std::vector<const std::vector<float>*> out;
  for (const auto& f : fields) out.push_back(&f);
  return out;
}

// Weight of `joint` at vertex v (0 when absent).
double weight_of(const SkinWeights& s, size_t v, int joint) {
  double w = 0;
  for (int i = 0; i < kMaxSkinInfluences; ++i)
    if (s.joints[v][i] == joint) w += s.weights[v][i];
  return w;
}

// ---------------------------------------------------------------- hand-made fork
// Nodes r(0) -> a(1), r -> b(2), a -> c(3). Bones: 0 = r->a, 1 = r->b, 2 = a->c.
// Bone 0 is adjacent to 1 (shares r) and 2 (shares a); bone 1 only to 0.
struct Fork {
  SkeletonTree tree;
  SolidIndex index;
  std::vector<std::vector<float>> fields;
  Mesh mesh;
  Fork() {
    tree.names = {"r", "a", "b", "c"};
    tree.parent = {-1, 0, 0, 1};
    const VolumeGrid g = make_grid(4, 1, 1, 0.01);
    index = make_solid_index(g, make_mask(g, [](int, int, int) { return true; }));
    //        voxel:   0      1      2      3
    fields = {{0.0f, 0.010f, 0.030f, 0.0f},    // r->a
              {0.03f, 0.020f, 0.020f, 0.01f},  // r->b
              {0.02f, 0.050f, 0.001f, 0.0f}};  // a->c
  }
  void add(const Eigen::Vector3d& p, int bone, int voxel) {
    mesh.positions.push_back(p.cast<float>());
    mesh.bone.push_back(bone);
    mesh.solid_voxel.push_back(voxel);
  }
  Eigen::Vector3d centre(int s) const { return index.center_world(s); }
};

TEST(SkinWeights, ForkMatchesTheFormulaByHand) {
  Fork f;
  f.add(f.centre(1) + Eigen::Vector3d(0, 0.003, 0), 0, 1);  // A: general case
  f.add(f.centre(2) + Eigen::Vector3d(0, 0, 0.004), 1, 2);  // B: r->b; a->c is not adjacent
  f.add(f.centre(0), 0, 0);                                 // C: at r->a's seed
  f.add(f.centre(3), 0, 3);                                 // D: at both r->a's and a->c's seeds
  f.add(Eigen::Vector3d(0.3, 0.4, 0.0), 0, 1);              // far corner: sets the diagonal
  const SkinWeights s = skin_weights(f.mesh, f.index, pointers(f.fields), f.tree,
                                     Eigen::Isometry3d::Identity());
  Eigen::AlignedBox3d box;
  for (const auto& p : f.mesh.positions) box.extend(p.cast<double>());
  const double diag = box.diagonal().norm();

  // A: bones 0, 1 (both to joint r) and 2 (joint a), offset 3 mm.
  const double off = (f.mesh.positions[0].cast<double>() - f.centre(1)).norm();
  ASSERT_NEAR(off, 0.003, 1e-7);
  const double w0 = falloff((0.010 + off) / diag, 0.2), w1 = falloff((0.020 + off) / diag, 0.2),
               w2 = falloff((0.050 + off) / diag, 0.2);
  const double total = w0 + w1 + w2;
  EXPECT_EQ(s.joints[0][0], 0);
  EXPECT_EQ(s.joints[0][1], 1);
  EXPECT_NEAR(s.weights[0][0], (w0 + w1) / total, 1e-6);  // two bones leaving r add up
  EXPECT_NEAR(s.weights[0][1], w2 / total, 1e-6);
  EXPECT_EQ(s.weights[0][2], 0.f);
  EXPECT_EQ(s.joints[0][2], 0);

  // B: r->b's only neighbour is r->a (joint r too): everything on r, although a->c's
  // field is smallest there (a wrongly propagated distance the rule must ignore).
  EXPECT_EQ(s.joints[1][0], 0);
  EXPECT_EQ(s.weights[1][0], 1.f);
  EXPECT_EQ(s.weights[1][1], 0.f);

  // C: d = 0 for r->a only: it takes everything.
  EXPECT_EQ(s.joints[2][0], 0);
  EXPECT_EQ(s.weights[2][0], 1.f);
  EXPECT_EQ(s.weights[2][1], 0.f);

  // D: d = 0 for r->a and a->c: equal shares, r and a.
  EXPECT_EQ(s.joints[3][0], 0);
  EXPECT_EQ(s.joints[3][1], 1);
  EXPECT_FLOAT_EQ(s.weights[3][0], 0.5f);
  EXPECT_FLOAT_EQ(s.weights[3][1], 0.5f);
}

TEST(SkinWeights, FalloffOptionChangesTheBlend) {
  Fork f;
  f.add(f.centre(1), 0, 1);
  f.add(Eigen::Vector3d(0.3, 0.4, 0.0), 0, 1);
  SkinOptions linear;
  linear.falloff = 0.0;  // w = 1 / d^2 exactly
  const SkinWeights s = skin_weights(f.mesh, f.index, pointers(f.fields), f.tree,
                                     Eigen::Isometry3d::Identity(), linear);
  const double w0 = 1 / (0.01 * 0.01), w1 = 1 / (0.02 * 0.02), w2 = 1 / (0.05 * 0.05);
  EXPECT_NEAR(s.weights[0][0], (w0 + w1) / (w0 + w1 + w2), 1e-6);
}

TEST(SkinWeights, UnreachedBonesGetNothing) {
  Fork f;
  f.fields[2].assign(4, kInf);  // a->c reaches nowhere
  f.add(f.centre(1) + Eigen::Vector3d(0, 0.003, 0), 0, 1);
  const SkinWeights s = skin_weights(f.mesh, f.index, pointers(f.fields), f.tree,
                                     Eigen::Isometry3d::Identity());
  EXPECT_EQ(s.joints[0][0], 0);
  EXPECT_EQ(s.weights[0][0], 1.f);
  EXPECT_EQ(s.weights[0][1], 0.f);

  // No candidate reaches the vertex's voxel: the user's skeleton misses that part.
  Fork g;
  for (auto& field : g.fields) field[2] = kInf;
  g.add(g.centre(2), 1, 2);
  try {
    skin_weights(g.mesh, g.index, pointers(g.fields), g.tree, Eigen::Isometry3d::Identity());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "skeleton");
    EXPECT_NE(std::string(e.what()).find("vertex 0"), std::string::npos) << e.what();
  }
}

TEST(SkinWeights, BadInputsAreClearErrors) {
  Fork f;
  EXPECT_THROW(skin_weights(f.mesh, f.index, pointers(f.fields), f.tree, Eigen::Isometry3d::Identity()),
               InputError);  // empty mesh
  f.add(f.centre(1), 0, 1);
  f.add(f.centre(2), 0, -1);  // no solid voxel: the mesher's contract broken
  EXPECT_THROW(skin_weights(f.mesh, f.index, pointers(f.fields), f.tree, Eigen::Isometry3d::Identity()),
               InternalError);
  f.mesh.solid_voxel[1] = 2;
  f.mesh.bone[1] = -1;  // a part no bone reached
  EXPECT_THROW(skin_weights(f.mesh, f.index, pointers(f.fields), f.tree, Eigen::Isometry3d::Identity()),
               InputError);
  f.mesh.bone[1] = 0;
  auto short_fields = pointers(f.fields);
  short_fields.pop_back();
  EXPECT_THROW(skin_weights(f.mesh, f.index, short_fields, f.tree, Eigen::Isometry3d::Identity()),
               InternalError);
  SkinOptions bad;
  bad.max_influences = 5;
  try {
    skin_weights(f.mesh, f.index, pointers(f.fields), f.tree, Eigen::Isometry3d::Identity(), bad);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "config");
    EXPECT_EQ(e.field(), "/skin/max_influences");
  }
  bad = SkinOptions();
  bad.falloff = 1.5;
  EXPECT_THROW(skin_weights(f.mesh, f.index, pointers(f.fields), f.tree, Eigen::Isometry3d::Identity(), bad),
               InputError);
}

// ---------------------------------------------------------------- voxelised bar
// A round bar (radius 8 mm) along grid y, voxels of 2 mm, nodes n0..n3 on its axis 60 mm
// apart: bones n0->n1, n1->n2, n2->n3 (joints n0, n1, n2), seeded by capsules of 5 mm.
// Vertices sit at the centres of the solid's exposed voxel faces. The grid sits rotated
// and shifted in the world, and the model frame is yet another rigid frame, so the
// voxel-to-vertex offset must go through both transforms.
struct Bar {
  static constexpr double h = 0.002;
  VolumeGrid grid = make_grid(12, 100, 12, h);
  SolidIndex index;
  SkeletonTree tree;
  std::vector<double> node_y = {0.01, 0.07, 0.13, 0.19};  // grid-local y (m)
  std::vector<std::vector<float>> fields;
  Eigen::Isometry3d world_to_model = Eigen::Isometry3d::Identity();
  Mesh mesh;
  std::vector<double> local_y;  // per vertex: grid-local y
  std::vector<int> face;        // per vertex: exposed face direction (-x, +x, -y, +y, -z, +z)
  std::vector<int> row_k;       // per vertex: its voxel's k

  Bar() {
    grid.grid_to_world = Eigen::Translation3d(0.3, -0.1, 0.05) *
                         Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized());
    world_to_model = Eigen::Translation3d(-0.02, 0.01, 0.2) * Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitY());
    index = make_solid_index(grid, make_mask(grid, [](int i, int j, int k) {
      const double x = (i + 0.5) * h - 0.012, z = (k + 0.5) * h - 0.012;
      return x * x + z * z <= 0.008 * 0.008 && j >= 1 && j < 99;
    }));
    tree.names = {"n0", "n1", "n2", "n3"};
    tree.parent = {-1, 0, 1, 2};
    std::vector<std::vector<int32_t>> seeds;
    for (int b = 0; b < 3; ++b) {
      const BoneShape shape(world(Eigen::Vector3d(0.012, node_y[b], 0.012)), 0.005,
                            world(Eigen::Vector3d(0.012, node_y[b + 1], 0.012)), 0.005);
      seeds.push_back(bone_seeds(index, shape).voxels);
    }
    fields = bone_distances(index, seeds);
    for (int32_t s = 0; s < index.size(); ++s)
      for (int d = 0; d < 6; ++d) {
        if (index.neighbours[s][d] >= 0) continue;
        const Eigen::Vector3i v = index.voxel(s);
        Eigen::Vector3d out = Eigen::Vector3d::Zero();
        out[d / 2] = d % 2 ? 1 : -1;
        const Eigen::Vector3d local = grid.voxel_center_local(v.x(), v.y(), v.z()) + 0.5 * h * out;
        mesh.positions.push_back((world_to_model * world(local)).cast<float>());
        mesh.solid_voxel.push_back(s);
        int best = 0;  // the assigned bone: nearest field, ties to the lower bone
        for (int b = 1; b < 3; ++b)
          if (fields[b][s] < fields[best][s]) best = b;
        mesh.bone.push_back(best);
        local_y.push_back(local.y());
        face.push_back(d);
        row_k.push_back(v.z());
      }
  }
  Eigen::Vector3d world(const Eigen::Vector3d& local) const { return grid.grid_to_world * local; }
  SkinWeights skin(const SkinOptions& o = {}) const {
    return skin_weights(mesh, index, pointers(fields), tree, world_to_model, o);
  }
};

TEST(SkinWeights, BarSumsCountsAndAllowedJoints) {
  const Bar bar;
  const SkinWeights s = bar.skin();
  ASSERT_EQ(s.joints.size(), bar.mesh.vertex_count());
  // Allowed joints per associated bone: the parents of the bone and its neighbours.
  const std::vector<std::vector<int>> allowed = {{0, 1}, {0, 1, 2}, {1, 2}};
  int with_three = 0;
  for (size_t v = 0; v < bar.mesh.vertex_count(); ++v) {
    double sum = 0;
    int used = 0;
    for (int i = 0; i < kMaxSkinInfluences; ++i) {
      sum += s.weights[v][i];
      if (s.weights[v][i] > 0) {
        ++used;
        const auto& ok = allowed[bar.mesh.bone[v]];
        EXPECT_NE(std::find(ok.begin(), ok.end(), s.joints[v][i]), ok.end())
            << "vertex " << v << " of bone " << bar.mesh.bone[v] << " weights joint " << s.joints[v][i];
      } else {
        EXPECT_EQ(s.joints[v][i], 0);
      }
      if (i > 0) {
        EXPECT_LE(s.weights[v][i], s.weights[v][i - 1] + 1e-7f);
      }
    }
    EXPECT_NEAR(sum, 1.0, 1e-6);
    EXPECT_LE(used, kMaxSkinInfluences);
    with_three += used == 3;
  }
  EXPECT_GT(with_three, 0);  // the middle bone's vertices do blend three joints
}

TEST(SkinWeights, BarDeepInsideABoneIsThatBonesJoint) {
  const Bar bar;
  const SkinWeights s = bar.skin();
  for (int b = 0; b < 3; ++b) {
    const double mid = 0.5 * (bar.node_y[b] + bar.node_y[b + 1]);
    int checked = 0;
    double least = 1;
    for (size_t v = 0; v < bar.mesh.vertex_count(); ++v) {
      if (std::abs(bar.local_y[v] - mid) > 0.005) continue;
      ++checked;
      least = std::min(least, weight_of(s, v, b));  // bone b's joint is node b
    }
    EXPECT_GT(checked, 100);
    EXPECT_GE(least, 0.9) << "bone " << b;
  }
}

TEST(SkinWeights, BarBlendsMonotonicallyAcrossAJoint) {
  const Bar bar;
  const SkinWeights s = bar.skin();
  // A line of vertices along y (the -x and +x faces of voxel rows k = 5), from the
  // middle of bone 0 to that of bone 1.
  for (int f = 0; f < 2; ++f) {
    double previous_n1 = -1, previous_n0 = 2;
    double first = -1, last = -1;
    for (size_t v = 0; v < bar.mesh.vertex_count(); ++v) {
      if (bar.face[v] != f || bar.row_k[v] != 5) continue;
      if (bar.local_y[v] < 0.04 || bar.local_y[v] > 0.10) continue;
      const double w1 = weight_of(s, v, 1), w0 = weight_of(s, v, 0);
      EXPECT_GE(w1, previous_n1 - 1e-6) << "y " << bar.local_y[v];
      EXPECT_LE(w0, previous_n0 + 1e-6) << "y " << bar.local_y[v];
      previous_n1 = w1;
      previous_n0 = w0;
      if (first < 0) first = w1;
      last = w1;
    }
    EXPECT_LT(first, 0.1);
    EXPECT_GT(last, 0.9);
  }
}

TEST(SkinWeights, BarPruningKeepsTheStrongestAndRenormalises) {
  const Bar bar;
  const SkinWeights four = bar.skin();
  SkinOptions two_only;
  two_only.max_influences = 2;
  const SkinWeights two = bar.skin(two_only);
  int pruned = 0;
  for (size_t v = 0; v < bar.mesh.vertex_count(); ++v) {
    EXPECT_EQ(two.weights[v][2], 0.f);
    EXPECT_NEAR(two.weights[v][0] + two.weights[v][1], 1.0, 1e-6);
    if (four.weights[v][2] == 0) {
      EXPECT_EQ(two.joints[v], four.joints[v]);
      continue;
    }
    ++pruned;
    EXPECT_EQ(two.joints[v][0], four.joints[v][0]);
    EXPECT_EQ(two.joints[v][1], four.joints[v][1]);
    const double kept = four.weights[v][0] + four.weights[v][1];
    EXPECT_NEAR(two.weights[v][0], four.weights[v][0] / kept, 1e-6);
  }
  EXPECT_GT(pruned, 0);
}

TEST(SkinWeights, BarIsDeterministicForAnyGrain) {
  const Bar bar;
  SkinOptions fine, coarse;
  fine.grain = 1;
  coarse.grain = 1 << 20;
  const SkinWeights a = bar.skin(fine), b = bar.skin(coarse);
  EXPECT_EQ(a.joints, b.joints);
  EXPECT_EQ(a.weights, b.weights);
}

TEST(SkinWeights, WrongFrameIsCaught) {
  // Sanity of the test itself: ignoring world_to_model makes the offsets metres long, so
  // the deep-inside weights collapse (this is what the transform protects against).
  Bar bar;
  const SkinWeights s = skin_weights(bar.mesh, bar.index, pointers(bar.fields), bar.tree,
                                     Eigen::Isometry3d::Identity());
  double least = 1;
  for (size_t v = 0; v < bar.mesh.vertex_count(); ++v)
    if (std::abs(bar.local_y[v] - 0.1) < 0.005) least = std::min(least, weight_of(s, v, 1));
  EXPECT_LT(least, 0.9);
}

TEST(SkinWeights, AdjacentBones) {
  SkeletonTree t;
  t.names = {"r", "a", "b", "c", "d"};
  t.parent = {-1, 0, 0, 1, 3};  // bones: r->a, r->b, a->c, c->d
  const auto adj = adjacent_bones(t);
  ASSERT_EQ(adj.size(), 4u);
  EXPECT_EQ(adj[0], (std::vector<int>{1, 2}));
  EXPECT_EQ(adj[1], (std::vector<int>{0}));
  EXPECT_EQ(adj[2], (std::vector<int>{0, 3}));
  EXPECT_EQ(adj[3], (std::vector<int>{2}));
}

}  // namespace

namespace {

// skin_weights_from_bone_weights (the harmonic weights' skinning) on the fork, weights set
// by hand: a vertex blends its voxel's weights over the bones the cut rule keeps joined
// to its own bone, and never a bone the rule cuts apart from it.
TEST(SkinWeightsFromBoneWeights, BlendsOnlyBonesTheCutRuleKeepsJoined) {
  Fork f;
  // Voxel 1: bones 0, 1, 2 weigh 0.5, 0.2, 0.3. Voxel 3: nothing positive.
  const std::vector<std::vector<float>> w = {{0.f, 0.5f, 0.f, 0.f}, {0.f, 0.2f, 0.f, 0.f}, {0.f, 0.3f, 0.f, 0.f}};
  f.add(f.centre(1), 1, 1);  // bone r->b: bones 1 and 2 are 2 edges apart
  f.add(f.centre(1), 0, 1);  // bone r->a: joined to both others
  f.add(f.centre(3), 2, 3);  // no weight reaches voxel 3
  // Threshold 2 cuts bone 1 (r->b) from bone 2 (a->c): the first vertex keeps r only.
  const SkinWeights cut = skin_weights_from_bone_weights(f.mesh, f.index, w, f.tree, 2);
  EXPECT_NEAR(weight_of(cut, 0, 0), 1.0, 1e-6);  // joint r = bones 0 and 1
  EXPECT_EQ(weight_of(cut, 0, 1), 0.0);          // joint a (bone a->c) is cut apart
  EXPECT_NEAR(weight_of(cut, 1, 0), 0.7, 1e-6);  // bone r->a joins every bone
  EXPECT_NEAR(weight_of(cut, 1, 1), 0.3, 1e-6);
  EXPECT_NEAR(weight_of(cut, 2, 1), 1.0, 1e-6);  // nothing reaches: all on its own bone's joint (a)
  // Threshold 3 joins all three: the first vertex blends a->c too.
  const SkinWeights joined = skin_weights_from_bone_weights(f.mesh, f.index, w, f.tree, 3);
  EXPECT_NEAR(weight_of(joined, 0, 0), 0.7, 1e-6);
  EXPECT_NEAR(weight_of(joined, 0, 1), 0.3, 1e-6);
  EXPECT_THROW(skin_weights_from_bone_weights(f.mesh, f.index, w, f.tree, 0), InternalError);
  Mesh unlabelled = f.mesh;
  unlabelled.bone[0] = -1;
  EXPECT_THROW(skin_weights_from_bone_weights(unlabelled, f.index, w, f.tree, 3), InputError);
}

}  // namespace
