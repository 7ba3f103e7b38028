#include "skelseg/regress/compare_rig_outputs.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>

#include "skelseg/core/json_geometry.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/regress/check_rig_outputs.h"
#include "skelseg/regress/distances_to_surface.h"
#include "skelseg/regress/nearest_vertices.h"
#include "skelseg/regress/read_glb_rig.h"

namespace skelseg {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

struct DistanceStats {
  double mean = kInf, p95 = kInf, max = kInf;
};

// Distances in m -> mean, 95th percentile (nearest rank) and max in mm.
DistanceStats stats_mm(std::vector<double> d) {
  DistanceStats s;
  if (d.empty()) return s;
  double sum = 0;
  for (double x : d) sum += x;
  s.mean = 1000 * sum / double(d.size());
  const size_t rank = size_t(std::ceil(0.95 * double(d.size()))) - 1;
  std::nth_element(d.begin(), d.begin() + long(rank), d.end());
  s.p95 = 1000 * d[rank];
  s.max = 1000 * *std::max_element(d.begin(), d.end());
  return s;
}

double relative_change(double now, double base) {
  if (base == 0) return now == 0 ? 0 : kInf;
  return std::abs(now - base) / base;
}

std::vector<int64_t> voxels_per_bone(const nlohmann::json& report) {
  if (!report.contains("segmentation") || !report["segmentation"].contains("voxels_per_bone")) return {};
  return ints_of<int64_t>(report["segmentation"]["voxels_per_bone"]);
}

double number_or(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

}  // namespace

std::string RegressCheck::message() const {
  std::string s = metric + " = " + number(value) + (unit.empty() ? "" : " " + unit) + ", limit " +
                  (at_least ? ">= " : "<= ") + number(limit) + (unit.empty() ? "" : " " + unit);
  if (!passed()) {
    const double beyond = std::abs(value - limit);
    s += ": " + number(beyond) + (unit.empty() ? "" : " " + unit) + " beyond";
    if (!at_least && limit > 0 && std::isfinite(value)) s += " (" + number(value / limit) + "x the limit)";
  }
  if (!detail.empty()) s += " [" + detail + "]";
  return s;
}

bool RigComparison::regressed() const {
  return std::any_of(checks.begin(), checks.end(), [](const RegressCheck& c) { return !c.passed(); });
}

std::vector<const RegressCheck*> RigComparison::failed() const {
  std::vector<const RegressCheck*> out;
  for (const RegressCheck& c : checks)
    if (!c.passed()) out.push_back(&c);
  return out;
}

std::vector<int> dominant_joints(const SkinWeights& skin) {
  std::vector<int> out(skin.weights.size(), -1);
  for (size_t v = 0; v < skin.weights.size(); ++v) {
    float best = 0;
    for (int k = 0; k < kMaxSkinInfluences; ++k)
      if (skin.weights[v][size_t(k)] > best) {
        best = skin.weights[v][size_t(k)];
        out[v] = v < skin.joints.size() ? int(skin.joints[v][size_t(k)]) : -1;
      }
  }
  return out;
}

RigOutputs read_rig_outputs(const std::string& report_json) {
  RigOutputs out;
  out.report = read_json_file(report_json);
  JsonRef root(out.report, report_json);
  if (!root.is_object()) root.fail("expected a skelseg-report/1 object");
  const std::string glb = root["outputs"]["glb"].string();
  // What the comparison reads, checked here so a damaged report is an error naming it.
  if (root.has("nodes") && !root["nodes"].is_object()) root["nodes"].fail("expected an object of nodes");
  if (root.has("wall_s")) root["wall_s"].non_negative();
  if (root.has("segmentation") && root["segmentation"].has("voxels_per_bone")) {
    JsonRef counts = root["segmentation"]["voxels_per_bone"];
    if (!counts.is_array()) counts.fail("expected an array of voxel counts");
    for (size_t i = 0; i < counts.size(); ++i) counts[i].integer_in(0, std::numeric_limits<long long>::max());
  }
  out.rig = read_glb_rig(std::filesystem::path(report_json).parent_path() / glb);
  return out;
}

RigComparison compare_rig_outputs(const RigOutputs& now, const RigOutputs& baseline,
                                  const std::vector<std::string>& bone_names, const RegressThresholds& t) {
  RigComparison out;
  const Mesh& a = now.rig.mesh;
  const Mesh& b = baseline.rig.mesh;

  const std::vector<std::string> problems = rig_output_problems(now.rig, now.report, t.weight_sum_tolerance);
  std::string problem_text;
  for (const std::string& p : problems) problem_text += (problem_text.empty() ? "" : "; ") + p;
  out.checks.push_back({"validity", double(problems.size()), 0, false, "", problem_text});

  const DistanceStats ab = stats_mm(distances_to_surface(a.positions, b.positions, b.triangles));
  const DistanceStats ba = stats_mm(distances_to_surface(b.positions, a.positions, a.triangles));
  out.checks.push_back({"surface_mean_mm.new_to_baseline", ab.mean, t.surface_mean_mm, false, "mm", ""});
  out.checks.push_back({"surface_mean_mm.baseline_to_new", ba.mean, t.surface_mean_mm, false, "mm", ""});
  out.checks.push_back({"surface_p95_mm.new_to_baseline", ab.p95, t.surface_p95_mm, false, "mm",
                        "max " + number(ab.max) + " mm"});
  out.checks.push_back({"surface_p95_mm.baseline_to_new", ba.p95, t.surface_p95_mm, false, "mm",
                        "max " + number(ba.max) + " mm"});

  // Dominant joints compared by name: joint order may differ between the rigs.
  auto joint_name = [](const Rig& rig, int j) {
    return j >= 0 && size_t(j) < rig.joints.size() ? rig.joints[size_t(j)].name : std::string();
  };
  const std::vector<int> dom_a = dominant_joints(now.rig.skin), dom_b = dominant_joints(baseline.rig.skin);
  const std::vector<int32_t> nearest = nearest_vertices(a.positions, b.positions);
  size_t agree = 0;
  std::map<std::string, size_t> disagreeing;  // new vertex's joint -> count
  // Where the cuts separate parts, two vertices share one position (one per side):
  // every baseline joint at the nearest position counts.
  std::map<std::array<float, 3>, std::vector<int32_t>> at_position;
  for (size_t v = 0; v < b.positions.size(); ++v)
    at_position[{b.positions[v].x(), b.positions[v].y(), b.positions[v].z()}].push_back(int32_t(v));
  for (size_t v = 0; v < nearest.size(); ++v) {
    const std::string mine = v < dom_a.size() ? joint_name(now.rig, dom_a[v]) : "";
    bool same = false;
    if (nearest[v] >= 0 && !mine.empty()) {
      const Eigen::Vector3f& p = b.positions[size_t(nearest[v])];
      for (int32_t u : at_position[{p.x(), p.y(), p.z()}])
        if (size_t(u) < dom_b.size() && joint_name(baseline.rig, dom_b[size_t(u)]) == mine) same = true;
    }
    if (same) ++agree;
    else ++disagreeing[mine.empty() ? "(none)" : mine];
  }
  std::string worst_joint;
  size_t worst_count = 0;
  for (const auto& [joint, count] : disagreeing)
    if (count > worst_count) worst_count = count, worst_joint = joint;
  const double agreement = a.positions.empty() ? -kInf : double(agree) / double(a.positions.size());
  out.checks.push_back({"dominant_joint_agreement", agreement, t.dominant_joint_agreement, true, "",
                        worst_count ? std::to_string(a.positions.size() - agree) + " vertices disagree, most on " +
                                          worst_joint + " (" + std::to_string(worst_count) + ")"
                                    : ""});

  // Joints by name.
  std::map<std::string, Eigen::Vector3d> joints_b;
  for (const RigJoint& j : baseline.rig.joints) joints_b[j.name] = j.position;
  std::string only_one, moved_most;
  size_t only_count = 0;
  double max_move = 0;
  std::map<std::string, bool> seen;
  for (const RigJoint& j : now.rig.joints) {
    seen[j.name] = true;
    auto it = joints_b.find(j.name);
    if (it == joints_b.end()) {
      ++only_count;
      only_one += (only_one.empty() ? "" : ", ") + j.name + " (new only)";
      continue;
    }
    const double move = 1000 * (j.position - it->second).norm();
    if (move > max_move || moved_most.empty()) max_move = move, moved_most = j.name;
  }
  for (const auto& [name, p] : joints_b)
    if (!seen.count(name)) {
      ++only_count;
      only_one += (only_one.empty() ? "" : ", ") + name + " (baseline only)";
    }
  out.checks.push_back({"joint_names", double(only_count), 0, false, "", only_one});
  out.checks.push_back({"joint_position_mm", moved_most.empty() ? 0 : max_move, t.joint_position_mm, false, "mm",
                        moved_most.empty() ? "" : moved_most});

  // Solid voxels per bone.
  const std::vector<int64_t> vox_a = voxels_per_bone(now.report), vox_b = voxels_per_bone(baseline.report);
  out.checks.push_back({"bone_count", std::abs(double(vox_a.size()) - double(vox_b.size())), 0, false, "",
                        std::to_string(vox_a.size()) + " bones now, " + std::to_string(vox_b.size()) + " in the baseline"});
  double worst_ratio = -1, worst_change = 0, worst_allowance = 0;
  std::string worst_bone;
  for (size_t i = 0; i < std::min(vox_a.size(), vox_b.size()); ++i) {
    const double change = std::abs(double(vox_a[i]) - double(vox_b[i]));
    const double allowance = std::max(t.bone_voxels_relative * double(vox_b[i]), t.bone_voxels_absolute);
    const double ratio = allowance > 0 ? change / allowance : (change > 0 ? kInf : 0);
    if (ratio > worst_ratio) {
      worst_ratio = ratio, worst_change = change, worst_allowance = allowance;
      const std::string name = i < bone_names.size() ? bone_names[i] : "bone " + std::to_string(i);
      worst_bone = name + ": " + std::to_string(vox_a[i]) + " voxels now, " + std::to_string(vox_b[i]) + " in the baseline";
    }
  }
  out.checks.push_back({"bone_voxels", worst_change, worst_allowance, false, "", worst_bone});

  out.checks.push_back({"vertex_count_relative", relative_change(double(a.positions.size()), double(b.positions.size())),
                        t.vertex_count_relative, false, "",
                        std::to_string(a.positions.size()) + " now, " + std::to_string(b.positions.size()) + " in the baseline"});
  out.checks.push_back({"triangle_count_relative", relative_change(double(a.triangles.size()), double(b.triangles.size())),
                        t.triangle_count_relative, false, "",
                        std::to_string(a.triangles.size()) + " now, " + std::to_string(b.triangles.size()) + " in the baseline"});

  const double wall_now = number_or(now.report, "wall_s", -1), wall_base = number_or(baseline.report, "wall_s", -1);
  out.measures = {{"wall_s", wall_now},
                  {"baseline_wall_s", wall_base},
                  {"wall_ratio", wall_now >= 0 && wall_base > 0 ? nlohmann::json(wall_now / wall_base) : nlohmann::json(nullptr)},
                  {"vertices", a.positions.size()},
                  {"baseline_vertices", b.positions.size()},
                  {"triangles", a.triangles.size()},
                  {"baseline_triangles", b.triangles.size()},
                  {"surface_max_mm", {{"new_to_baseline", std::isfinite(ab.max) ? nlohmann::json(ab.max) : nlohmann::json(nullptr)},
                                      {"baseline_to_new", std::isfinite(ba.max) ? nlohmann::json(ba.max) : nlohmann::json(nullptr)}}}};
  return out;
}

}  // namespace skelseg
