// Rig quality on real artist rigs (issue 23 item 2): skelseg against Blender's bone heat,
// both scored against the artists' own weights by the same code in the same run.
//
// For every case of CASES.json (tests/data/rig_cases/cases.json): `skelseg synth --model
// --pose` scans the posed character (in process), the built-in pipeline runs on the scan,
// and its rig is scored (synth/score_rig_against_truth.h). The peer runs on what it can
// be given:
//   - "blender_fused_x100": the fused surface of the same scan (the cleaned solid meshed
//     with no cuts), loose pieces dropped (its largest connected part kept), scaled 100x:
//     Blender's best setting (bone heat gives a triangle whose cross product is below
//     FLT_EPSILON no weight, and fails on every bone with "failed to find solution" when
//     such triangles cut a region off: at 10x our meshes keep 46-116 of them, at 100x none);
//   - "blender_fused_x10": the same at 10x, the scale first tried (issue 23);
//   - "blender_fused_pieces_x100": where the fused surface fell into pieces (a thin neck
//     fused open), every piece of at least 2% of its vertices, so the peer's score covers
//     the character (its largest piece alone may be half of it: see "coverage");
//   - "blender_skelseg_mesh_x100": skelseg's own separated mesh, scaled 100x.
// Blender runs as `blender -b --factory-startup --python bench/blender_bone_heat.py` on the
// skeleton the pipeline found (the same nodes skelseg's rig uses); its failures ("failed
// to find solution", bones without weights) are recorded in the JSON line, and vertices
// it left without weights score as wrong.
// Prints a table; writes one JSON line per case and method to WORK_DIR/rig.jsonl (stderr
// carries the pipeline's log).
// Usage: bench_rig_quality CASES.json MODELS_DIR WORK_DIR [blender=blender]
#include <tbb/parallel_for.h>

#include <cstdio>
#include <cstdlib>
#include <functional>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelseg/core/json_reader.h"
#include "skelseg/core/rig.h"
#include "skelseg/cleanup/register_cleanup_stages.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/fusion/register_fusion_stages.h"
#include "skelseg/skin/register_skin_stages.h"
#include "skelseg/io/artifact_types.h"
#include "skelseg/io/read_annotations.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/job/builtin_pipelines.h"
#include "skelseg/mesh/connected_parts.h"
#include "skelseg/mesh/mesh_with_cuts.h"
#include "skelseg/pipeline/read_pipeline.h"
#include "skelseg/pipeline/run_pipeline.h"
#include "skelseg/synth/score_rig_against_truth.h"
#include "skelseg/synth/synth_scan.h"
#include "skelseg/synth/truth.h"

namespace {

using namespace skelseg;
namespace fs = std::filesystem;
using nlohmann::json;

void write_ply(const fs::path& path, const std::vector<Eigen::Vector3f>& positions,
               const std::vector<std::array<int32_t, 3>>& triangles) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << positions.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : positions) out.write(reinterpret_cast<const char*>(p.data()), 12);
  for (const auto& t : triangles) {
    const unsigned char three = 3;
    out.write(reinterpret_cast<const char*>(&three), 1);
    out.write(reinterpret_cast<const char*>(t.data()), 12);
  }
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

json score_json(const RigScores& s) {
  return {{"vertices", s.vertices}, {"scored", s.scored}, {"far", s.far}, {"off_surface", s.off_surface},
          {"dominant_accuracy", s.dominant_accuracy}, {"gross_errors", s.gross_errors},
          {"weight_l1", s.weight_l1}, {"triangles", s.triangles},
          {"cross_part_triangles", s.cross_part_triangles}, {"parts", s.parts}, {"closed_parts", s.closed_parts},
          {"coverage", s.coverage}};
}

// Runs Blender's bone heat on a model-frame mesh; returns the peer's JSON (with its scores
// under "scores") or a JSON holding "error".
json run_blender(const std::string& blender, const fs::path& dir, const std::string& tag, int scale, const Truth& truth,
                 const Eigen::Isometry3d& world_to_model, const std::vector<Eigen::Vector3f>& positions,
                 const std::vector<std::array<int32_t, 3>>& triangles, const Rig& rig) {
  const fs::path ply = dir / (tag + ".ply"), skeleton = dir / (tag + ".skeleton.json"), out = dir / (tag + ".weights.json");
  write_ply(ply, positions, triangles);
  json nodes = json::array();
  for (const RigJoint& j : rig.joints)
    nodes.push_back({{"name", j.name},
                     {"parent", j.parent < 0 ? json(nullptr) : json(rig.joints[size_t(j.parent)].name)},
                     {"position", {j.position.x(), j.position.y(), j.position.z()}}});
  std::ofstream(skeleton) << json{{"nodes", nodes}}.dump();
  const std::string cmd = blender + " -b --factory-startup --python " SKELSEG_SOURCE_DIR "/bench/blender_bone_heat.py -- --mesh '" +
                          ply.string() + "' --skeleton '" + skeleton.string() + "' --out '" + out.string() + "' --scale " + std::to_string(scale) + " > '" +
                          (dir / (tag + ".blender.log")).string() + "' 2>&1";
  if (std::system(cmd.c_str()) != 0) return {{"error", "blender failed: see " + (dir / (tag + ".blender.log")).string()}};
  json peer = read_json_file(out);
  const json& w = peer["weights"];
  if (w.size() != positions.size()) return {{"error", "the peer's vertex count differs"}};
  std::vector<Eigen::Vector3d> world;
  std::vector<NodeWeights> weights;
  const Eigen::Isometry3d model_to_world = world_to_model.inverse();
  for (size_t v = 0; v < positions.size(); ++v) {
    world.push_back(model_to_world * positions[v].cast<double>());
    NodeWeights nw;
    for (const auto& pair : w[v]) nw.emplace_back(truth.model.tree.index_of(pair[0].get<std::string>()), pair[1].get<float>());
    weights.push_back(nw);
  }
  json summary = {{"peer", peer["peer"]}, {"seconds", peer["seconds"]},
                  {"failed_bones_warning", peer["failed_bones_warning"]},
                  {"unweighted_vertices", peer["unweighted_vertices"]},
                  {"bones_without_weights", peer.value("bones_without_weights", json::array())}};
  summary["scores"] = score_json(score_rig_against_truth(truth, world, triangles, weights));
  return summary;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: bench_rig_quality CASES.json MODELS_DIR WORK_DIR [blender]\n");
    return 2;
  }
  const fs::path cases_file = argv[1], models = argv[2], work = argv[3];
  const std::string blender = argc > 4 ? argv[4] : "blender";
  const json doc = read_json_file(cases_file);
  fs::create_directories(work);
  std::ofstream jsonl(work / "rig.jsonl");
  std::printf("%-28s %-26s %9s %7s %7s %9s %8s %8s\n", "case", "method", "dominant", "gross", "L1", "cross-tri", "closed",
              "coverage");
  for (const auto& c : doc["cases"]) {
    const std::string name = c["name"];
    const fs::path dir = work / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    SynthOptions o;
    o.model_file = (models / c["model"].get<std::string>()).string();
    o.pose_file = (cases_file.parent_path() / c["pose"].get<std::string>()).string();
    o.seed = c["seed"];
    o.tilt_deg = c["tilt_deg"];
    o.cameras = 24;
    o.rings = 2;
    const SynthResult s = synth_scan(o, dir / "scan");
    const Scan scan = read_scan(s.scan_dir);
    const Annotations annotations = read_annotations(s.annotations);
    StageRegistry registry;
    register_builtin_stages(registry);
    const Pipeline pipeline = parse_pipeline(json::parse(builtin_pipeline_scan_to_rig()), "scan_to_rig", registry,
                                             {{"scan", artifact_type<Scan>()}, {"annotations", artifact_type<Annotations>()}});
    const PipelineResult result = run_pipeline(pipeline, {{"scan", make_artifact(scan)}, {"annotations", make_artifact(annotations)}},
                                               resolve_stage_options(registry, nullptr, "config"));
    const Rig& rig = value_of<Rig>(*result.outputs.at("skin"));
    const Eigen::Isometry3d world_to_model = value_of<ModelFrame>(*result.outputs.at("frame")).world_to_model;
    const Truth truth = read_truth(s.truth);

    // skelseg's rig.
    std::vector<Eigen::Vector3d> world;
    std::vector<NodeWeights> weights;
    for (size_t v = 0; v < rig.mesh.positions.size(); ++v) {
      world.push_back(world_to_model.inverse() * rig.mesh.positions[v].cast<double>());
      NodeWeights nw;
      for (int k = 0; k < kMaxSkinInfluences; ++k)
        if (rig.skin.weights[v][size_t(k)] > 0)
          nw.emplace_back(truth.model.tree.index_of(rig.joints[rig.skin.joints[v][size_t(k)]].name), rig.skin.weights[v][size_t(k)]);
      weights.push_back(nw);
    }
    std::vector<std::pair<std::string, json>> rows;
    rows.emplace_back("skelseg", json{{"scores", score_json(score_rig_against_truth(truth, world, rig.mesh.triangles, weights))}});

    // The fused surface: the cleaned solid meshed as one material, its largest part.
    const CleanVolume& clean = value_of<CleanVolume>(*result.outputs.at("clean"));
    const SolidIndex& index = value_of<SolidIndex>(*result.outputs.at("index"));
    Mesh fused = mesh_with_cuts(clean, index, std::vector<int32_t>(size_t(index.size()), 0), {{0}}, world_to_model);
    const int parts = connected_parts(fused);
    std::vector<int64_t> part_size(size_t(parts), 0);
    for (int32_t p : fused.part) ++part_size[size_t(p)];
    const int largest = int(std::max_element(part_size.begin(), part_size.end()) - part_size.begin());
    // The fused surface's parts that `keep` accepts, renumbered.
    auto pieces = [&](const std::function<bool(int)>& keep, std::vector<Eigen::Vector3f>* kept,
                      std::vector<std::array<int32_t, 3>>* kept_triangles) {
      std::vector<int32_t> remap(fused.positions.size(), -1);
      for (size_t v = 0; v < fused.positions.size(); ++v)
        if (keep(fused.part[v])) remap[v] = int32_t(kept->size()), kept->push_back(fused.positions[v]);
      for (const auto& t : fused.triangles)
        if (remap[size_t(t[0])] >= 0) kept_triangles->push_back({remap[size_t(t[0])], remap[size_t(t[1])], remap[size_t(t[2])]});
    };
    std::vector<Eigen::Vector3f> kept, big;
    std::vector<std::array<int32_t, 3>> kept_triangles, big_triangles;
    pieces([&](int p) { return p == largest; }, &kept, &kept_triangles);
    pieces([&](int p) { return part_size[size_t(p)] * 50 >= int64_t(fused.positions.size()); }, &big, &big_triangles);
    rows.emplace_back("blender_fused_x100",
                      run_blender(blender, dir, "fused_x100", 100, truth, world_to_model, kept, kept_triangles, rig));
    rows.emplace_back("blender_fused_x10",
                      run_blender(blender, dir, "fused_x10", 10, truth, world_to_model, kept, kept_triangles, rig));
    if (big.size() != kept.size())
      rows.emplace_back("blender_fused_pieces_x100",
                        run_blender(blender, dir, "fused_pieces_x100", 100, truth, world_to_model, big, big_triangles, rig));
    rows.emplace_back("blender_skelseg_mesh_x100", run_blender(blender, dir, "skelseg_mesh_x100", 100, truth, world_to_model,
                                                               rig.mesh.positions, rig.mesh.triangles, rig));
    for (auto& [method, row] : rows) {
      row["case"] = name;
      row["method"] = method;
      jsonl << row.dump() << "\n" << std::flush;
      if (!row.contains("scores")) {
        std::printf("%-28s %-26s %s\n", name.c_str(), method.c_str(), row.value("error", std::string("?")).c_str());
        continue;
      }
      const json& sc = row["scores"];
      std::printf("%-28s %-26s %9.3f %7.3f %7.3f %9lld %5d/%d %8.3f%s\n", name.c_str(), method.c_str(),
                  sc["dominant_accuracy"].get<double>(), sc["gross_errors"].get<double>(), sc["weight_l1"].get<double>(),
                  (long long)sc["cross_part_triangles"].get<int64_t>(), sc["closed_parts"].get<int>(), sc["parts"].get<int>(),
                  sc["coverage"].get<double>(),
                  row.value("failed_bones_warning", false) ? "  (Blender: failed to find solution)" : "");
    }
    std::fflush(stdout);
  }
  return 0;
}
