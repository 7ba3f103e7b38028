#include "skelseg/skeleton/build_skeleton.h"

#include <algorithm>
#include <sstream>

#include "skelseg/core/error.h"
#include "skelseg/core/source_error.h"

namespace skelseg {

Skeleton3d build_skeleton(const Annotations& annotations, const Scan& scan,
                          const SkeletonOptions& options) {
  if (annotations.nodes.size() != annotations.tree.names.size()) {
    throw InternalError("build_skeleton: annotations.nodes is not parallel to tree.names");
  }
  Skeleton3d skeleton;
  skeleton.tree = annotations.tree;
  for (size_t i = 0; i < annotations.nodes.size(); ++i) {
    const NodeAnnotation& a = annotations.nodes[i];
    SkeletonNode3d node;
    node.name = annotations.tree.names[i];
    node.radius = a.radius;
    if (a.position) {
      node.position = *a.position;
    } else {
      const TriangulatedNode t = triangulate_node(a, scan, options.triangulation);
      node.position = t.position;
      node.reprojection_px = t.reprojection_px;
      node.triangulated = true;
      const auto worst = std::max_element(t.reprojection_px.begin(), t.reprojection_px.end());
      if (worst != t.reprojection_px.end() && *worst > options.max_reprojection_px) {
        const Click& c = a.clicks[static_cast<size_t>(worst - t.reprojection_px.begin())];
        std::ostringstream s;
        s.precision(3);
        s << "node \"" << node.name << "\": the click in frame " << c.frame << " at (" << c.pixel.x()
          << ", " << c.pixel.y() << ") is " << *worst << " px from the triangulated point (at most "
          << options.max_reprojection_px << " px allowed); the clicks do not show the same point";
        throw input_error_at(a.source, s.str());
      }
    }
    skeleton.nodes.push_back(node);
  }
  return skeleton;
}

}  // namespace skelseg
