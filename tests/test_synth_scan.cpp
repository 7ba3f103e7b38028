// synth_scan against its own analytic truth: the files are deterministic, every
// depth pixel lies on the true surface, clicks are where the truth says, the
// world is tilted, the contacts that later stages must cut are really there.
// Scans are read back with read_image_file (the PNG decoder test_decode_image checks against
// OpenCV) and nlohmann::json only.
#include "skelseg/synth/synth_scan.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "skelseg/core/error.h"
#include "skelseg/io/read_image_file.h"
#include "skelseg/synth/primitive.h"
#include "skelseg/synth/toy_model.h"
#include "skelseg/synth/truth.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using nlohmann::json;
using skelseg::SynthOptions;
using skelseg::Truth;

namespace {

constexpr double kPi = 3.14159265358979323846;

SynthOptions small(const std::string& toy, uint64_t seed, bool noise) {
  SynthOptions o;
  o.toy = toy;
  o.seed = seed;
  o.noise = noise;
  o.cameras = 24;
  o.rings = 2;
  o.width = 160;
  o.height = 120;
  return o;
}

json load_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every file under a folder, by relative path, with its bytes.
std::map<std::string, std::string> tree_bytes(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = file_bytes(e.path());
  return out;
}

struct ScanView {
  double fx, fy, cx, cy;
  int width, height;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<fs::path> depth, color;
};

ScanView load_scan(const fs::path& dir) {
  const json j = load_json(dir / "scan.json");
  ScanView s;
  const json& k = j["depth_intrinsics"];
  s.fx = k["fx"];
  s.fy = k["fy"];
  s.cx = k["cx"];
  s.cy = k["cy"];
  s.width = k["width"];
  s.height = k["height"];
  for (const auto& f : j["frames"]) {
    Eigen::Matrix4d m;
    for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = f["camera_to_world"][i];
    s.poses.emplace_back(m);
    s.depth.push_back(dir / f["depth"].get<std::string>());
    s.color.push_back(dir / f["color"].get<std::string>());
  }
  return s;
}

Eigen::Vector3d back_project(const ScanView& s, int frame, double u, double v, double z) {
  return s.poses[frame] * Eigen::Vector3d((u - s.cx) / s.fx * z, (v - s.cy) / s.fy * z, z);
}

Eigen::Vector2d project(const ScanView& s, int frame, const Eigen::Vector3d& p_world) {
  const Eigen::Vector3d c = s.poses[frame].inverse() * p_world;
  return {s.fx * c.x() / c.z() + s.cx, s.fy * c.y() / c.z() + s.cy};
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

// Distances (m) of every valid depth pixel's back-projection to the true scene
// (toy or slab); also counts the pixels on the toy.
std::vector<double> depth_errors(const fs::path& dir, const Truth& t, size_t* toy_pixels) {
  const ScanView s = load_scan(dir);
  std::vector<double> err;
  *toy_pixels = 0;
  for (size_t f = 0; f < s.poses.size(); ++f) {
    const cv::Mat d = skelseg::read_image_file(s.depth[f]);
    EXPECT_EQ(d.type(), CV_16UC1);
    EXPECT_EQ(d.cols, s.width);
    for (int y = 0; y < d.rows; ++y) {
      for (int x = 0; x < d.cols; ++x) {
        const uint16_t mm = d.at<uint16_t>(y, x);
        if (mm == 0) continue;
        const Eigen::Vector3d p = back_project(s, static_cast<int>(f), x, y, mm / 1000.0);
        const double toy = std::abs(t.distance_to_surface(p)), slab = std::abs(t.distance_to_slab(p));
        if (toy < slab) ++*toy_pixels;
        err.push_back(std::min(toy, slab));
      }
    }
  }
  return err;
}

}  // namespace

TEST(SynthScan, SameSeedSameBytesAnyThreadCount) {
  skelseg::testing::ScratchDir dir("synth-determinism");
  const auto o = small("humanoid", 7, true);
  skelseg::synth_scan(o, dir / "a");
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    skelseg::synth_scan(o, dir / "b");
  }
  const auto a = tree_bytes(dir / "a"), b = tree_bytes(dir / "b");
  ASSERT_EQ(a.size(), 2u * 24 + 4);  // depth + colour frames, scan, annotations, truth, side file
  EXPECT_TRUE(a == b);

  skelseg::synth_scan(small("humanoid", 8, true), dir / "c");
  const auto c = tree_bytes(dir / "c");
  EXPECT_NE(a.at("scan.json"), c.at("scan.json"));
  EXPECT_NE(a.at("truth_surface.bin"), c.at("truth_surface.bin"));
  EXPECT_NE(a.at("depth/000000.png"), c.at("depth/000000.png"));
}

TEST(SynthScan, ExactDepthLiesOnTheTrueSurface) {
  skelseg::testing::ScratchDir dir("synth-exact");
  for (const char* toy : {"humanoid", "quadruped"}) {
    const auto r = skelseg::synth_scan(small(toy, 2, false), dir / toy);
    const Truth t = skelseg::read_truth(r.truth);
    size_t toy_pixels = 0;
    const auto err = depth_errors(r.scan_dir, t, &toy_pixels);
    ASSERT_GT(err.size(), 24u * 160 * 120 / 4) << toy;
    EXPECT_GT(toy_pixels, 24u * 600) << toy;
    // 1 mm quantisation moves a point by at most 0.5 mm / cos(ray, optical axis).
    EXPECT_LT(percentile(err, 0.5), 0.0003) << toy;
    EXPECT_LT(percentile(err, 1.0), 0.0005 / 0.88 + 0.0001) << toy;
  }
}

TEST(SynthScan, NoisyDepthLiesNearTheTrueSurface) {
  skelseg::testing::ScratchDir dir("synth-noisy");
  const auto r = skelseg::synth_scan(small("quadruped", 3, true), dir.path());
  const Truth t = skelseg::read_truth(r.truth);
  size_t toy_pixels = 0;
  const auto err = depth_errors(r.scan_dir, t, &toy_pixels);
  EXPECT_GT(toy_pixels, 24u * 800);
  const double median = percentile(err, 0.5), p95 = percentile(err, 0.95);
  EXPECT_GT(median, 0.0002);  // the noise is really there
  EXPECT_LT(median, 0.0012);
  EXPECT_LT(p95, 0.0032);
  // A few outliers, far off.
  const size_t far = std::count_if(err.begin(), err.end(), [](double e) { return e > 0.015; });
  EXPECT_GT(far, 0u);
  EXPECT_LT(far, err.size() / 500);
}

TEST(SynthScan, GroundClicksSeeTheSlabTop) {
  skelseg::testing::ScratchDir dir("synth-ground");
  const auto r = skelseg::synth_scan(small("humanoid", 4, true), dir.path());
  const Truth t = skelseg::read_truth(r.truth);
  const ScanView s = load_scan(r.scan_dir);
  const json ann = load_json(r.annotations);
  EXPECT_EQ(ann["format"], "skelseg-annotations/1");
  const auto& clicks = ann["ground"]["clicks"];
  ASSERT_GE(clicks.size(), 4u);
  std::set<int> frames;
  const Eigen::Vector3d n = t.ground_plane_world.head<3>();
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  for (const auto& c : clicks) {
    const int f = c["frame"];
    frames.insert(f);
    const double u = c["pixel"][0], v = c["pixel"][1];
    const cv::Mat d = skelseg::read_image_file(s.depth[f]);
    const uint16_t mm = d.at<uint16_t>(static_cast<int>(std::lround(v)), static_cast<int>(std::lround(u)));
    ASSERT_GT(mm, 0);
    const Eigen::Vector3d p = back_project(s, f, u, v, mm / 1000.0);
    EXPECT_LT(std::abs(n.dot(p) + t.ground_plane_world[3]), 0.005);  // on the ground plane
    EXPECT_GT(t.distance_to_surface(p), 0.005);                      // not on the toy
    const Eigen::Vector3d m = t.world_to_model * p;                  // within the top face
    EXPECT_LT(std::max(std::abs(m.x()), std::abs(m.z())), 0.2);
  }
  EXPECT_GE(frames.size(), 2u);
  // The plane's normal points towards the cameras.
  for (const auto& pose : s.poses) EXPECT_GT(n.dot(pose.translation()) + t.ground_plane_world[3], 0.05);
}

TEST(SynthScan, NodeClicksAreProjectionsOfTheTrueNodes) {
  skelseg::testing::ScratchDir dir("synth-nodes");
  for (const char* toy : {"humanoid", "quadruped"}) {
    auto o = small(toy, 5, true);
    o.click_noise_px = 2.0;
    const auto r = skelseg::synth_scan(o, dir / toy);
    const Truth t = skelseg::read_truth(r.truth);
    const ScanView s = load_scan(r.scan_dir);
    const json ann = load_json(r.annotations);
    EXPECT_EQ(ann["skeleton"]["template"], toy);
    const auto& nodes = ann["skeleton"]["nodes"];
    ASSERT_EQ(nodes.size(), static_cast<size_t>(t.model.tree.size()));
    double sum = 0;
    int count = 0;
    for (int i = 0; i < t.model.tree.size(); ++i) {
      const auto& node = nodes.at(t.model.tree.names[i]);
      EXPECT_DOUBLE_EQ(node["radius"].get<double>(), t.model.node_radii[i]);
      ASSERT_EQ(node["clicks"].size(), 2u);
      EXPECT_NE(node["clicks"][0]["frame"], node["clicks"][1]["frame"]);
      for (const auto& c : node["clicks"]) {
        const int f = c["frame"];
        const Eigen::Vector2d px(c["pixel"][0], c["pixel"][1]);
        const Eigen::Vector2d proj = project(s, f, t.nodes_world[i]);
        EXPECT_TRUE(proj.x() > 0 && proj.y() > 0 && proj.x() < s.width - 1 && proj.y() < s.height - 1);
        const double e = (px - proj).norm();
        EXPECT_LE(e, 3.0 * std::sqrt(2.0) * o.click_noise_px + 1e-9);
        sum += e;
        ++count;
      }
    }
    // Mean of a 2D normal's length is sigma * sqrt(pi/2) = 2.5 px here.
    EXPECT_GT(sum / count, 1.5) << toy;
    EXPECT_LT(sum / count, 3.5) << toy;
  }
}

TEST(SynthScan, WorldIsTiltedAndVolumeHoldsTheToy) {
  skelseg::testing::ScratchDir dir("synth-tilt");
  auto o = small("humanoid", 6, true);
  o.tilt_deg = 20.0;
  const auto r = skelseg::synth_scan(o, dir.path());
  const Truth t = skelseg::read_truth(r.truth);
  const double angle = Eigen::AngleAxisd(t.world_to_model.linear()).angle() * 180.0 / kPi;
  EXPECT_NEAR(angle, 20.0, 1e-6);
  const Eigen::Vector3d up = t.world_to_model.linear().transpose() * Eigen::Vector3d::UnitY();
  EXPECT_LT((up - t.ground_plane_world.head<3>()).norm(), 1e-12);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::abs(up[k]), std::cos(15.0 * kPi / 180.0)) << "world axis " << k << " is up";
  }
  // The model origin (on the ground under the toy) lies on the ground plane.
  const Eigen::Vector3d origin = t.world_to_model.inverse().translation();
  EXPECT_NEAR(up.dot(origin) + t.ground_plane_world[3], 0.0, 1e-12);

  const json scan = load_json(r.scan_dir / "scan.json");
  EXPECT_EQ(scan["format"], "skelseg-scan/1");
  EXPECT_EQ(scan["name"], "synth_humanoid_s6");
  EXPECT_EQ(scan["depth_scale"], 1000.0);
  const auto& vol = scan["volume"];
  EXPECT_EQ(vol["size"], 0.25);
  EXPECT_EQ(vol["resolution"], 128);
  const Eigen::Vector3d lo(vol["origin"][0], vol["origin"][1], vol["origin"][2]);
  for (const auto& p : t.surface_points) {
    const Eigen::Vector3d q = p.cast<double>() - lo;
    ASSERT_TRUE(q.minCoeff() > 0.002 && q.maxCoeff() < 0.248);
  }
}

TEST(SynthScan, ArmsTouchTheBellyAndLegsTouchEachOther) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const auto bear = skelseg::make_toy_model("humanoid", seed);
    auto gap = [](const skelseg::ToyModel& m, const char* a, const char* b) {
      return skelseg::primitive_gap(skelseg::find_primitive(m, a), skelseg::find_primitive(m, b));
    };
    for (const char* arm : {"l_paw", "r_paw", "l_forearm", "r_forearm"}) {
      const double g = gap(bear, arm, "belly");
      EXPECT_LE(g, 0.001) << arm << " seed " << seed;
      EXPECT_GE(g, -0.003) << arm << " seed " << seed;
    }
    for (const auto& pair : {std::pair{"l_thigh", "r_thigh"}, std::pair{"l_shin", "r_shin"}}) {
      EXPECT_NEAR(gap(bear, pair.first, pair.second), -skelseg::kContactOverlap, 1e-9);
    }
    const auto dog = skelseg::make_toy_model("quadruped", seed);
    for (const auto& pair : {std::pair{"fl_lower_leg", "fr_lower_leg"}, std::pair{"bl_lower_leg", "br_lower_leg"},
                             std::pair{"fl_upper_leg", "fr_upper_leg"}, std::pair{"bl_thigh", "br_thigh"}}) {
      EXPECT_NEAR(gap(dog, pair.first, pair.second), -skelseg::kContactOverlap, 1e-9);
    }
    // Away from the contacts the arms are free: the upper arm does not sink in.
    EXPECT_GT(gap(bear, "l_hip", "l_paw"), 0.0);
  }
}

TEST(SynthScan, PrimitiveGeometryIsExact) {
  // A round cone's ray hit and SDF agree with each other and with brute force.
  const auto c = skelseg::make_round_cone("c", 0, {0, 0, 0}, 0.03, {0.05, 0.02, 0}, 0.015);
  for (int i = 0; i < 600; ++i) {
    const double a = 0.0033 * i, b = 0.0123 * i;
    const Eigen::Vector3d o(0.2 * std::cos(a), 0.15 * std::sin(b), 0.2 * std::sin(a));
    const Eigen::Vector3d target(0.025 + 0.04 * std::sin(3 * a), 0.01 + 0.04 * std::cos(5 * a), 0.03 * std::sin(7 * b));
    const Eigen::Vector3d d = (target - o).normalized();
    double t;
    const bool hit = skelseg::intersect_primitive(c, o, d, &t);
    // Brute force: march in 10 um steps from the bounding sphere on.
    double first = -1;
    const double start = std::max(0.0, (o - c.bound_centre()).norm() - c.bound_radius());
    for (double s = start; s < start + 2 * c.bound_radius(); s += 1e-5) {
      if (skelseg::primitive_sdf(c, o + s * d) <= 0) {
        first = s;
        break;
      }
    }
    ASSERT_EQ(hit, first >= 0) << i;
    if (hit) {
      EXPECT_NEAR(t, first, 1.1e-5) << i;
      EXPECT_NEAR(skelseg::primitive_sdf(c, o + t * d), 0.0, 1e-9) << i;
    }
  }
  // Points on the normal line at distance h have SDF h.
  const Eigen::Vector3d p(0.02, 0.04, 0.01);
  const Eigen::Vector3d n = skelseg::primitive_normal(c, p);
  const double d0 = skelseg::primitive_sdf(c, p);
  EXPECT_NEAR(skelseg::primitive_sdf(c, p + 0.01 * n), d0 + 0.01, 1e-12);
}

TEST(SynthScan, SurfaceSamplesAreOnTheSurfaceWithSaneLabels) {
  skelseg::testing::ScratchDir dir("synth-samples");
  for (const char* toy : {"humanoid", "quadruped"}) {
    const auto r = skelseg::synth_scan(small(toy, 9, true), dir / toy);
    const Truth t = skelseg::read_truth(r.truth);
    EXPECT_EQ(t.toy, toy);
    EXPECT_EQ(t.seed, 9u);
    const size_t n = t.surface_points.size();
    EXPECT_GE(n, 20000u) << toy;
    EXPECT_LE(n, 50000u) << toy;
    ASSERT_EQ(t.surface_labels.size(), n);
    std::vector<int> per_bone(t.bones.size(), 0);
    size_t agree = 0;
    double worst = 0, lowest = 1;
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d p = t.surface_points[i].cast<double>();
      worst = std::max(worst, std::abs(t.distance_to_surface(p)));
      lowest = std::min(lowest, (t.world_to_model * p).y());
      ++per_bone[t.surface_labels[i]];
      agree += t.label_at(p) == t.surface_labels[i];
    }
    EXPECT_LT(worst, 1e-6) << toy;   // float32 storage
    EXPECT_GT(lowest, -1e-6) << toy;  // nothing inside the slab
    EXPECT_LT(lowest, 0.002) << toy;  // but the feet reach the ground
    EXPECT_GT(agree, n * 99 / 100) << toy;
    for (size_t b = 0; b < per_bone.size(); ++b) EXPECT_GE(per_bone[b], 40) << toy << " " << t.bone_names[b];

    // Skeleton and model sizes.
    EXPECT_EQ(t.model.tree.size(), std::string(toy) == "humanoid" ? 18 : 20);
    double top = 0;
    for (const auto& p : t.model.nodes) top = std::max(top, p.y());
    EXPECT_GT(top, 0.09);
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1), hi = -lo;
    for (const auto& p : t.surface_points) {
      const Eigen::Vector3d m = t.world_to_model * p.cast<double>();
      lo = lo.cwiseMin(m);
      hi = hi.cwiseMax(m);
    }
    EXPECT_LT((hi - lo).maxCoeff(), 0.25) << toy;
    EXPECT_GT((hi - lo).maxCoeff(), 0.17) << toy;
    // Nodes in world and model agree with world_to_model.
    for (int i = 0; i < t.model.tree.size(); ++i)
      EXPECT_LT((t.world_to_model * t.nodes_world[i] - t.model.nodes[i]).norm(), 1e-12);
  }
}

TEST(SynthScan, ColourIsRgbTintedPerBone) {
  skelseg::testing::ScratchDir dir("synth-colour");
  const auto r = skelseg::synth_scan(small("humanoid", 2, false), dir.path());
  const Truth t = skelseg::read_truth(r.truth);
  const ScanView s = load_scan(r.scan_dir);
  size_t checked = 0, matched = 0;
  for (int f : {0, 6, 12}) {
    const cv::Mat d = skelseg::read_image_file(s.depth[f]);
    const cv::Mat c = skelseg::read_image_file(s.color[f]);  // BGR in memory
    for (int y = 0; y < d.rows; ++y) {
      for (int x = 0; x < d.cols; ++x) {
        if (d.at<uint16_t>(y, x) == 0) continue;
        const Eigen::Vector3d p = back_project(s, f, x, y, d.at<uint16_t>(y, x) / 1000.0);
        if (std::abs(t.distance_to_surface(p)) > 0.001) continue;
        const cv::Vec3b bgr = c.at<cv::Vec3b>(y, x);
        const Eigen::Vector3d rgb(bgr[2], bgr[1], bgr[0]);
        if (rgb.sum() < 120) continue;
        // Shading and stripes scale all channels alike: chromaticity is the bone's.
        const Eigen::Vector3d want = t.bone_colors[t.label_at(p)];
        ++checked;
        matched += (rgb / rgb.sum() - want / want.sum()).cwiseAbs().maxCoeff() < 0.03;
      }
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(matched, checked * 9 / 10);
}

TEST(SynthScan, BadOptionsNameTheOption) {
  skelseg::testing::ScratchDir dir("synth-bad");
  auto expect_error = [&](SynthOptions o, const std::string& field) {
    try {
      skelseg::synth_scan(o, dir.path());
      ADD_FAILURE() << "no error for " << field;
    } catch (const skelseg::InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
    }
  };
  auto o = small("humanoid", 1, true);
  o.cameras = 10;
  expect_error(o, "cameras");
  o = small("humanoid", 1, true);
  o.rings = 4;
  expect_error(o, "rings");
  o = small("dragon", 1, true);
  expect_error(o, "toy");
  o = small("humanoid", 1, true);
  o.tilt_deg = -5;
  expect_error(o, "tilt_deg");
}

TEST(SynthScan, ReadTruthRejectsBadFiles) {
  skelseg::testing::ScratchDir dir("synth-badtruth");
  const auto r = skelseg::synth_scan(small("quadruped", 1, true), dir.path());
  json j = load_json(r.truth);
  j["world_to_model"][0] = 2.0;
  skelseg::testing::write_text(dir / "bad.json", j.dump());
  try {
    skelseg::read_truth(dir / "bad.json");
    ADD_FAILURE() << "accepted a non-rigid world_to_model";
  } catch (const skelseg::InputError& e) {
    EXPECT_EQ(e.field(), "/world_to_model") << e.what();
  }
  fs::resize_file(dir / "truth_surface.bin", 100);
  EXPECT_THROW(skelseg::read_truth(r.truth), skelseg::InputError);
}
