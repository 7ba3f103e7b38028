#include "skelseg/regress/check_rig_outputs.h"

#include <cmath>
#include <set>
#include <utility>

namespace skelseg {

namespace {

// Counts offenders of one kind and remembers the first.
struct Tally {
  explicit Tally(std::string what_) : what(std::move(what_)) {}
  std::string what;
  size_t count = 0;
  std::string first;
  void add(const std::string& where) {
    if (count++ == 0) first = where;
  }
  void report(std::vector<std::string>& out) const {
    if (count > 0) out.push_back(std::to_string(count) + " " + what + " (first: " + first + ")");
  }
};

}  // namespace

std::vector<std::string> rig_output_problems(const Rig& rig, const nlohmann::json& report, double weight_sum_tolerance) {
  std::vector<std::string> out;
  const Mesh& mesh = rig.mesh;
  const size_t n = mesh.positions.size();
  if (n == 0) out.push_back("the mesh has no vertex");
  Tally bad_position{"vertices with a non-finite position or normal"}, bad_index{"triangles with an index out of range"};
  for (size_t v = 0; v < n; ++v)
    if (!mesh.positions[v].allFinite() || (v < mesh.normals.size() && !mesh.normals[v].allFinite()))
      bad_position.add("vertex " + std::to_string(v));
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int32_t i : mesh.triangles[t])
      if (i < 0 || size_t(i) >= n) {
        bad_index.add("triangle " + std::to_string(t));
        break;
      }
  bad_position.report(out);
  bad_index.report(out);

  Tally bad_weight{"vertices with a negative or non-finite weight"},
      bad_sum{"vertices whose weights do not sum to 1 within " + std::to_string(weight_sum_tolerance)},
      bad_joint{"vertices with a weight on a joint that does not exist"};
  if (rig.skin.weights.size() != n || rig.skin.joints.size() != n)
    out.push_back("skin weights for " + std::to_string(rig.skin.weights.size()) + " vertices, the mesh has " +
                  std::to_string(n));
  for (size_t v = 0; v < std::min(n, std::min(rig.skin.weights.size(), rig.skin.joints.size())); ++v) {
    double sum = 0;
    bool negative = false, unknown = false;
    for (int k = 0; k < kMaxSkinInfluences; ++k) {
      const float w = rig.skin.weights[v][size_t(k)];
      if (!std::isfinite(w) || w < 0) negative = true;
      else sum += w;
      if (w > 0 && rig.skin.joints[v][size_t(k)] >= rig.joints.size()) unknown = true;
    }
    const std::string where = "vertex " + std::to_string(v);
    if (negative) bad_weight.add(where);
    else if (std::abs(sum - 1) > weight_sum_tolerance) bad_sum.add(where + ", sum " + std::to_string(sum));
    if (unknown) bad_joint.add(where);
  }
  bad_weight.report(out);
  bad_sum.report(out);
  bad_joint.report(out);

  std::set<std::string> nodes;
  if (report.contains("nodes") && report["nodes"].is_object())
    for (const auto& [name, node] : report["nodes"].items()) nodes.insert(name);
  else
    out.push_back("report.json has no \"nodes\" object to name the joints by");
  std::set<std::string> joints;
  Tally duplicate{"duplicate joint names"}, unnamed{"joints named as no skeleton node"};
  int roots = 0;
  for (const RigJoint& j : rig.joints) {
    if (!joints.insert(j.name).second) duplicate.add(j.name);
    if (!nodes.empty() && !nodes.count(j.name)) unnamed.add(j.name);
    if (j.parent < 0) ++roots;
  }
  duplicate.report(out);
  unnamed.report(out);
  if (rig.joints.empty()) out.push_back("the rig has no joint");
  else if (roots != 1) out.push_back(std::to_string(roots) + " root joints (expected 1)");
  Tally missing{"skeleton nodes without a joint"};
  for (const std::string& node : nodes)
    if (!joints.count(node)) missing.add(node);
  missing.report(out);
  return out;
}

}  // namespace skelseg
