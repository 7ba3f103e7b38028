#include "skelseg/regress/render_before_after.h"

#include <algorithm>
#include <map>

#include "skelseg/regress/compare_rig_outputs.h"
#include "skelseg/regress/distances_to_surface.h"
#include "skelseg/render/bone_palette.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/render/render_mesh.h"

namespace skelseg {

namespace {

std::vector<std::array<uint8_t, 3>> joint_colors(const Rig& rig, std::map<std::string, int>& index_of_name) {
  const std::vector<int> dominant = dominant_joints(rig.skin);
  std::vector<std::array<uint8_t, 3>> out(rig.mesh.positions.size(), bone_palette(-1));
  for (size_t v = 0; v < out.size() && v < dominant.size(); ++v) {
    const int j = dominant[v];
    if (j < 0 || size_t(j) >= rig.joints.size()) continue;
    auto [it, added] = index_of_name.emplace(rig.joints[size_t(j)].name, int(index_of_name.size()));
    out[v] = bone_palette(it->second);
  }
  return out;
}

}  // namespace

std::vector<BeforeAfterView> render_before_after(const Rig& baseline, const Rig& now, double saturate_mm,
                                                 int image_size) {
  std::map<std::string, int> index_of_name;
  for (const RigJoint& j : baseline.joints) index_of_name.emplace(j.name, int(index_of_name.size()));
  const auto colors_before = joint_colors(baseline, index_of_name);
  const auto colors_after = joint_colors(now, index_of_name);

  const std::vector<double> distance = distances_to_surface(now.mesh.positions, baseline.mesh.positions, baseline.mesh.triangles);
  std::vector<std::array<uint8_t, 3>> colors_distance(now.mesh.positions.size());
  for (size_t v = 0; v < distance.size(); ++v) {
    const double t = saturate_mm > 0 ? std::min(1.0, 1000 * distance[v] / saturate_mm) : (distance[v] > 0 ? 1.0 : 0.0);
    const auto fade = uint8_t(std::lround(235 * (1 - t)));
    colors_distance[v] = {235, fade, fade};
  }

  RenderOptions options;
  options.width = options.height = image_size;
  Eigen::AlignedBox3d box;
  for (const auto& p : baseline.mesh.positions) box.extend(p.cast<double>());
  for (const auto& p : now.mesh.positions) box.extend(p.cast<double>());
  if (box.isEmpty()) return {};
  options.fit_box = box;

  std::vector<BeforeAfterView> out;
  const std::pair<const char*, RenderView> views[] = {{"front", front_view()}, {"side", side_view()}, {"top", top_view()}};
  for (const auto& named : views) {
    // Not a structured binding: C++17 lets no lambda capture one (clang rejects it).
    const RenderView& view = named.second;
    BeforeAfterView v;
    v.view = named.first;
    auto png = [&](const Rig& rig, const std::vector<std::array<uint8_t, 3>>& colors) {
      if (rig.mesh.triangles.empty()) return std::string();
      return encode_png(render_mesh(rig.mesh.positions, rig.mesh.triangles, colors, rig.mesh.normals, view, options).image);
    };
    v.baseline_png = png(baseline, colors_before);
    v.new_png = png(now, colors_after);
    v.difference_png = png(now, colors_distance);
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace skelseg
