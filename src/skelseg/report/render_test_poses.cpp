#include "skelseg/report/render_test_poses.h"

#include <tbb/parallel_for.h>

#include <vector>

#include "skelseg/io/encode_png.h"
#include "skelseg/render/bone_palette.h"
#include "skelseg/render/draw_labelled_points.h"
#include "skelseg/render/render_mesh.h"
#include "skelseg/skin/named_poses.h"
#include "skelseg/skin/pose_rig.h"

namespace skelseg {

// Each pose is its own task, into its own slot: the section is the same for any thread
// count.
ReportSection render_test_poses(const Rig& rig, const ReportFigureOptions& options) {
  const Mesh& mesh = rig.mesh;
  const std::vector<std::array<uint8_t, 3>> by_bone = bone_colors(mesh);
  ReportSection s;
  s.title = "Test poses";
  s.intro = "Linear blend skinning with the exported weights; node sizes shape these deformations.";
  std::vector<RigPose> poses = {rest_pose(rig.joints.size())};
  poses.front().name = "rest (as scanned)";
  for (RigPose& p : named_poses(rig.joints)) poses.push_back(std::move(p));
  std::vector<PosedMesh> posed(poses.size());
  tbb::parallel_for(size_t(0), poses.size(), [&](size_t i) { posed[i] = pose_rig(rig, poses[i]); });
  Eigen::AlignedBox3d box;
  for (const PosedMesh& p : posed) box.extend(points_box(p.positions));
  RenderOptions o;
  o.width = o.height = options.image_size;
  o.cull_back_faces = true;  // the mesh's parts are closed and outward (mesh_with_cuts)
  o.fit_box = box;
  s.figures.resize(poses.size());
  tbb::parallel_for(size_t(0), poses.size(), [&](size_t i) {
    MeshRender r = render_mesh(posed[i].positions, mesh.triangles, by_bone, posed[i].normals, turned(front_view(), options.yaw), o);
    const std::vector<Eigen::Isometry3d> m = joint_skinning_transforms(rig.joints, poses[i]);
    std::vector<LabelledPoint> joints;
    for (size_t j = 0; j < rig.joints.size(); ++j) {
      LabelledPoint p;
      p.pixel = r.projection.to_pixel(m[j] * rig.joints[j].position);
      p.color = {20, 20, 20};
      p.radius = 2.5;
      joints.push_back(p);
    }
    draw_labelled_points(r.image, joints);
    s.figures[i] = {poses[i].name, "front view", encode_png(r.image)};
  });
  return s;
}

}  // namespace skelseg
