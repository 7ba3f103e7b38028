#include "skelseg/mesh/vertex_normals.h"

#include <Eigen/Geometry>

namespace skelseg {

void vertex_normals(Mesh& mesh) {
  std::vector<Eigen::Vector3d> sum(mesh.positions.size(), Eigen::Vector3d::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>(), b = mesh.positions[t[1]].cast<double>(),
                          c = mesh.positions[t[2]].cast<double>();
    const Eigen::Vector3d n = (b - a).cross(c - a);  // length = twice the area
    for (int v : t) sum[v] += n;
  }
  mesh.normals.resize(mesh.positions.size());
  for (size_t v = 0; v < sum.size(); ++v) {
    const double length = sum[v].norm();
    mesh.normals[v] = length > 1e-30 ? (sum[v] / length).cast<float>() : Eigen::Vector3f(0, 1, 0);
  }
}

}  // namespace skelseg
