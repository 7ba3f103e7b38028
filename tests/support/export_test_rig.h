// A small hand-made rig for the export tests, and the real readers that judge the files:
// the Khronos glTF validator (tools/gltf_validator) and Blender
// (scripts/blender_check_rig.py).
//
// cylinder_rig(): a closed cylinder along +Y (radius 0.05 m, height 0.4 m, base on the
// ground, `segments` around x `rings` along Y, plus the two cap centres), coloured by
// height, with a chain of joints pelvis -> spine -> neck -> head at y = 0, 0.1, 0.2,
// 0.3. Weights by height: a vertex below y = 0.1 belongs to pelvis, between 0.1 and 0.2
// to spine, above 0.2 to neck (head moves nothing), blended linearly within 0.03 m of
// the two inner joints (two influences there). Unused slots: joint 0, weight 0.
// textured_cylinder_rig(): the same with a 64 x 32 texture: the side wrapped once around
// (u = angle / 2 pi, v = 1 - y / height, so the wrap is a seam: u = 0 and u = 1 at one
// vertex), each cap a disc in the image's bottom-left square; the image a colour ramp.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include <opencv2/core.hpp>

#include "skelseg/core/rig.h"
#include "skelseg/io/decode_png.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/io/split_rig_by_uv.h"
#include "testing.h"

namespace skelseg::testing {

inline Rig cylinder_rig(int segments = 24, int rings = 17) {
  constexpr double kPi = 3.14159265358979323846;
  const float radius = 0.05f, height = 0.4f;
  Rig rig;
  rig.name = "cylinder";
  const char* names[] = {"pelvis", "spine", "neck", "head"};
  for (int j = 0; j < 4; ++j) {
    rig.joints.push_back({names[j], j - 1, Eigen::Vector3d(0, 0.1 * j, 0)});
  }
  Mesh& mesh = rig.mesh;
  auto add = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& n) {
    mesh.positions.push_back(p);
    mesh.normals.push_back(n);
    mesh.colors.push_back({static_cast<uint8_t>(255 * p.y() / height), 128,
                           static_cast<uint8_t>(255 - 255 * p.y() / height)});
    mesh.bone.push_back(0);
    mesh.solid_voxel.push_back(-1);
    mesh.part.push_back(0);
  };
  for (int r = 0; r < rings; ++r) {
    const float y = height * r / (rings - 1);
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * kPi * s / segments;
      const Eigen::Vector3f n(static_cast<float>(std::cos(a)), 0, static_cast<float>(-std::sin(a)));
      add(Eigen::Vector3f(radius * n.x(), y, radius * n.z()), n);
    }
  }
  const int bottom = static_cast<int>(mesh.positions.size());
  add(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(0, -1, 0));
  const int top = bottom + 1;
  add(Eigen::Vector3f(0, height, 0), Eigen::Vector3f(0, 1, 0));
  auto at = [&](int r, int s) { return r * segments + (s % segments); };
  // Counter-clockwise seen from outside: around +Y the angle turns from +X to -Z.
  for (int r = 0; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      mesh.triangles.push_back({at(r, s), at(r, s + 1), at(r + 1, s + 1)});
      mesh.triangles.push_back({at(r, s), at(r + 1, s + 1), at(r + 1, s)});
    }
  }
  for (int s = 0; s < segments; ++s) {
    mesh.triangles.push_back({bottom, at(0, s + 1), at(0, s)});
    mesh.triangles.push_back({top, at(rings - 1, s), at(rings - 1, s + 1)});
  }

  for (const Eigen::Vector3f& p : mesh.positions) {
    std::array<uint16_t, kMaxSkinInfluences> joints{0, 0, 0, 0};
    std::array<float, kMaxSkinInfluences> weights{0, 0, 0, 0};
    const double blend = 0.03;
    int lower = p.y() < 0.15 ? 0 : 1;  // the segment's joint below the nearest inner joint
    const double boundary = 0.1 * (lower + 1);
    const double t = std::clamp((p.y() - (boundary - blend)) / (2 * blend), 0.0, 1.0);
    if (t <= 0 || t >= 1) {
      joints[0] = static_cast<uint16_t>(t <= 0 ? lower : lower + 1);
      weights[0] = 1;
    } else {
      const bool upper_first = t > 0.5;
      joints[0] = static_cast<uint16_t>(upper_first ? lower + 1 : lower);
      joints[1] = static_cast<uint16_t>(upper_first ? lower : lower + 1);
      weights[0] = static_cast<float>(upper_first ? t : 1 - t);
      weights[1] = 1 - weights[0];
    }
    rig.skin.joints.push_back(joints);
    rig.skin.weights.push_back(weights);
  }
  return rig;
}

inline Rig textured_cylinder_rig(int segments = 24, int rings = 17) {
  constexpr double kPi = 3.14159265358979323846;
  Rig rig = cylinder_rig(segments, rings);
  const float height = 0.4f;
  auto side_uv = [&](int32_t v, bool wrap) {
    const Eigen::Vector3f& p = rig.mesh.positions[size_t(v)];
    double a = std::atan2(-p.z(), p.x());
    if (a < 0) a += 2 * kPi;
    double u = a / (2 * kPi);
    if (wrap && u < 1e-6) u = 1.0;
    return Eigen::Vector2f(float(u), float(1.0 - p.y() / height));
  };
  const int bottom = segments * rings, top = bottom + 1;
  for (const auto& tri : rig.mesh.triangles) {
    std::array<Eigen::Vector2f, 3> uv;
    const bool cap = tri[0] == bottom || tri[0] == top;
    if (cap) {  // a disc around (0.125, 0.75) (bottom) or (0.375, 0.75) (top)
      const float cx = tri[0] == bottom ? 0.125f : 0.375f;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3f& p = rig.mesh.positions[size_t(tri[size_t(k)])];
        uv[size_t(k)] = Eigen::Vector2f(cx + 2.0f * p.x(), 0.75f + 2.0f * p.z());
      }
    } else {
      // A triangle across the wrap (one corner at angle 0 after one near 2 pi) takes u = 1 there.
      bool near_end = false;
      for (int32_t v : tri) near_end = near_end || side_uv(v, false).x() > 0.5f;
      for (int k = 0; k < 3; ++k) uv[size_t(k)] = side_uv(tri[size_t(k)], near_end);
    }
    rig.texture.corner_uv.push_back(uv);
  }
  cv::Mat bgr(32, 64, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(4 * x), uint8_t(8 * y), 200);
  rig.texture.png = encode_png(bgr);
  rig.texture.width = 64;
  rig.texture.height = 32;
  return rig;
}

// What blender_check_rig.py compares against (model frame). For a textured rig's .glb the
// vertices are those the file holds (split_rig_by_uv.h: one per vertex and UV).
inline nlohmann::json blender_expectation(const Rig& textured_or_not, const std::string& pose_bone, bool gltf = false) {
  const bool split = gltf && !textured_or_not.texture.empty();
  Rig split_rig;
  if (split) {
    split_rig = split_rig_by_uv(textured_or_not).rig;
    split_rig.texture = textured_or_not.texture;
  }
  const Rig& rig = split ? split_rig : textured_or_not;
  nlohmann::json bones = nlohmann::json::array();
  for (const RigJoint& joint : rig.joints) {
    bones.push_back({{"name", joint.name},
                     {"parent", joint.parent < 0 ? nlohmann::json(nullptr)
                                                 : nlohmann::json(rig.joints[joint.parent].name)}});
  }
  nlohmann::json vertices = nlohmann::json::array(), weights = nlohmann::json::array();
  for (size_t v = 0; v < rig.mesh.vertex_count(); ++v) {
    const Eigen::Vector3f& p = rig.mesh.positions[v];
    vertices.push_back({p.x(), p.y(), p.z()});
    nlohmann::json w = nlohmann::json::object();
    for (int k = 0; k < kMaxSkinInfluences; ++k) {
      if (rig.skin.weights[v][k] > 0) {
        w[rig.joints[rig.skin.joints[v][k]].name] = rig.skin.weights[v][k];
      }
    }
    weights.push_back(w);
  }
  nlohmann::json out = {{"bones", bones}, {"vertices", vertices}, {"weights", weights},
                        {"pose_bone", pose_bone}, {"tolerance_m", 1e-4}};
  if (!rig.texture.empty()) {
    nlohmann::json uvs = nlohmann::json::array();
    for (const auto& corners : rig.texture.corner_uv)
      for (const Eigen::Vector2f& uv : corners) uvs.push_back({uv.x(), uv.y()});
    const cv::Vec3b bgr = decode_png(rig.texture.png, "texture", "png").at<cv::Vec3b>(0, 0);
    out["texture"] = {{"width", rig.texture.width}, {"height", rig.texture.height}, {"uvs", uvs},
                      {"top_left_rgb", {bgr[2], bgr[1], bgr[0]}}};
  }
  return out;
}

inline bool have_command(const std::string& name) {
  return run_shell("command -v " + name + " >/dev/null 2>&1").exit_code == 0;
}

// Why the validator cannot run here, or "" when it can.
inline std::string gltf_validator_missing() {
  if (!have_command("node")) return "node is not installed (scripts/install_deps.sh)";
  if (!std::filesystem::exists(repo_dir() / "tools/gltf_validator/node_modules/gltf-validator")) {
    return "gltf-validator is not installed (tools/gltf_validator/install.sh)";
  }
  return "";
}

inline CommandResult run_gltf_validator(const std::filesystem::path& glb) {
  return run_shell("node '" + (repo_dir() / "tools/gltf_validator/validate.js").string() + "' '" +
                   glb.string() + "'");
}

// Why three.js cannot load files here, or "" when it can.
inline std::string threejs_missing() {
  if (!have_command("node")) return "node is not installed (scripts/install_deps.sh)";
  if (!std::filesystem::exists(repo_dir() / "tools/threejs_load/node_modules/three/package.json"))
    return "three is not installed (tools/threejs_load/install.sh)";
  return "";
}

// tools/threejs_load/load_glb.mjs on a .glb: what three.js's GLTFLoader built, one JSON line.
inline CommandResult run_threejs_load(const std::filesystem::path& glb) {
  return run_shell("node '" + (repo_dir() / "tools/threejs_load/load_glb.mjs").string() + "' '" + glb.string() + "' 2>&1");
}

inline std::string blender_missing() {
  return have_command("blender") ? "" : "blender is not installed (scripts/install_deps.sh)";
}

// Runs scripts/blender_check_rig.py on `file` against blender_expectation(rig, pose_bone).
inline CommandResult run_blender_check(const std::filesystem::path& file, const Rig& rig,
                                       const std::string& pose_bone) {
  const std::filesystem::path expect = file.string() + ".expect.json";
  const std::string ext = file.extension().string();
  write_text(expect, blender_expectation(rig, pose_bone, ext == ".glb" || ext == ".gltf").dump());
  return run_shell("blender -b --factory-startup --python '" +
                   (repo_dir() / "scripts/blender_check_rig.py").string() + "' -- '" +
                   file.string() + "' '" + expect.string() + "' 2>&1");
}

}  // namespace skelseg::testing
