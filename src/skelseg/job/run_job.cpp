#include "skelseg/job/run_job.h"

#include <unistd.h>

#include <tbb/parallel_for.h>

#include <chrono>
#include <fstream>
#include <map>
#include <random>

#include "skelseg/core/error.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/core/log.h"
#include "skelseg/cleanup/register_cleanup_stages.h"
#include "skelseg/core/json_geometry.h"
#include "skelseg/distance/register_distance_stages.h"
#include "skelseg/segment/register_segment_stages.h"
#include "skelseg/fusion/register_fusion_stages.h"
#include "skelseg/skeleton/register_skeleton_stages.h"
#include "skelseg/fusion/tsdf_vdb.h"
#include "skelseg/io/artifact_types.h"
#include "skelseg/io/read_annotations.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/job/builtin_pipelines.h"
#include "skelseg/job/estimate_job_memory.h"
#include "skelseg/job/write_outputs.h"
#include "skelseg/mesh/check_mesh_edges.h"
#include "skelseg/mesh/register_mesh_stages.h"
#include "skelseg/io/write_fbx.h"
#include "skelseg/io/write_gltf.h"
#include "skelseg/report/register_report_stages.h"
#include "skelseg/skin/register_skin_stages.h"
#include "skelseg/pipeline/cache.h"
#include "skelseg/pipeline/read_pipeline.h"
#include "skelseg/pipeline/resolve_stage_options.h"
#include "skelseg/pipeline/run_pipeline.h"
#include "skelseg/pipeline/stage_record.h"
#include "skelseg/pipeline/stage_registry.h"

namespace fs = std::filesystem;

namespace skelseg {

namespace {

const char* kConfigFormat = "skelseg-config/1";

nlohmann::json read_config(const std::optional<fs::path>& path) {
  if (!path) return nullptr;
  nlohmann::json config = read_json_file(*path);
  JsonRef root(config, path->string());
  if (!root.is_object()) root.fail("expected an object of option sections");
  if (root.has("format") && root["format"].string() != kConfigFormat) {
    root["format"].fail(std::string("expected \"") + kConfigFormat + "\", got \"" + root["format"].string() + "\"");
  }
  return config;
}

// Output kinds that become files; the others are sections of report.json.
std::string output_file_name(const std::string& kind, const std::string& name) {
  if (kind == "tsdf_vdb") return name + ".tsdf.vdb";
  if (kind == "glb") return name + ".glb";
  if (kind == "fbx") return name + ".fbx";
  if (kind == "html") return "report.html";
  return "";
}

// Adds the report section of an output kind that is not a file.
void add_report_section(nlohmann::json& report, const std::string& kind, const Artifact& artifact,
                        const PipelineResult& result, const Pipeline& pipeline) {
  if (kind == "ground") {
    const GroundPlane& g = value_of<GroundPlane>(artifact);
    report["ground"] = {{"plane_world", json_of(g.coefficients())},
                        {"rms_mm", g.rms * 1000.0},
                        {"points_used", g.inliers},
                        {"points_rejected", g.rejected}};
  } else if (kind == "model_frame") {
    const ModelFrame& f = value_of<ModelFrame>(artifact);
    report["world_to_model"] = json_of(f.world_to_model);
    report["volume"] = json_of(f.grid);
  } else if (kind == "cleanup") {
    const CleanVolume& c = value_of<CleanVolume>(artifact);
    report["cleanup"] = {{"voxels_removed_as_ground", c.counts.ground_removed},
                         {"voxels_removed_as_interior_artifacts", c.counts.interior_artifacts_removed},
                         {"voxels_filled", c.counts.filled},
                         {"voxels_filled_unobserved", c.counts.filled_unobserved},
                         {"bottom_cap_voxels", c.counts.bottom_cap},
                         {"solid_voxels", c.counts.solid},
                         {"ground_cut_height_m", c.cut_height}};
  } else if (kind == "segmentation") {
    const Segmentation& g = value_of<Segmentation>(artifact);
    nlohmann::json warnings = nlohmann::json::array();
    for (const std::string& bone : g.fallback_bones)
      warnings.push_back({{"bone", bone},
                          {"message", "the bone's shape holds no solid voxel (a node off the toy, or a "
                                      "radius too small); seeded at the solid voxel nearest its segment"}});
    report["segmentation"] = {{"voxels_per_bone", g.voxels_per_bone},
                              {"unreachable_voxels", g.unreachable},
                              {"adjacent_pairs", g.adjacent_pairs},
                              {"cut_pairs", g.cut_pairs},
                              {"warnings", warnings}};
  } else if (kind == "mesh") {
    const Mesh& m = value_of<Mesh>(artifact);
    const MeshEdgeCheck edges = check_mesh_edges(m);
    int parts = 0;
    for (int32_t p : m.part) parts = std::max(parts, p + 1);
    report["mesh"] = {{"vertices", m.positions.size()}, {"triangles", m.triangles.size()},
                      {"parts", parts}, {"open_edges", edges.open_edges}, {"watertight", edges.watertight()}};
  } else if (kind == "skeleton") {
    const Skeleton3d& s = value_of<Skeleton3d>(artifact);
    std::optional<Eigen::Isometry3d> w2m;
    if (auto it = pipeline.outputs.find("model_frame"); it != pipeline.outputs.end())
      w2m = value_of<ModelFrame>(*result.outputs.at(it->second)).world_to_model;
    nlohmann::json nodes = nlohmann::json::object();
    for (const SkeletonNode3d& n : s.nodes) {
      nlohmann::json node = {{"position_world", json_of(n.position)},
                             {"radius", n.radius ? nlohmann::json(*n.radius) : nlohmann::json(nullptr)},
                             {"reprojection_px", n.reprojection_px},
                             {"position_from", n.triangulated ? "clicks" : "given"},
                             {"radius_from", n.radius_estimated ? "estimated" : "given"}};
      if (w2m) node["position_model"] = json_of(Eigen::Vector3d(*w2m * n.position));
      nodes[n.name] = node;
    }
    report["nodes"] = nodes;
  } else {
    throw InternalError("the pipeline names an output kind skelseg cannot write: " + kind);
  }
}

}  // namespace

void check_config_file(const fs::path& config) {
  StageRegistry registry;
  register_builtin_stages(registry);
  resolve_stage_options(registry, read_config(config), config.string());
}

nlohmann::json default_config() {
  StageRegistry registry;
  register_builtin_stages(registry);
  nlohmann::json config = {{"format", kConfigFormat}};
  for (const auto& stage : registry.stages()) {
    if (stage->options_section.empty()) continue;
    nlohmann::json& section = config[stage->options_section];
    if (section.is_null()) section = nlohmann::json::object();
    section.update(stage->default_options, true);
  }
  return config;
}

JobResult run_job(const JobSpec& spec) {
  auto t0 = std::chrono::steady_clock::now();
  // 1. Read and check every input before any work.
  Scan scan = read_scan(spec.scan);
  Annotations annotations = read_annotations(spec.annotations);
  check_annotations_against_scan(annotations, scan);

  StageRegistry registry;
  register_builtin_stages(registry);
  const std::string config_name = spec.config ? spec.config->string() : "config";
  nlohmann::json config = read_config(spec.config);
  if (!spec.config_patch.is_null()) {
    if (config.is_null()) config = {{"format", kConfigFormat}};
    config.merge_patch(spec.config_patch);
  }
  StageOptions options = resolve_stage_options(registry, config, config_name);

  const std::map<std::string, std::string> sources = {{"scan", artifact_type<Scan>()},
                                                      {"annotations", artifact_type<Annotations>()}};
  Pipeline pipeline =
      spec.pipeline ? read_pipeline(*spec.pipeline, registry, sources)
                    : parse_pipeline(nlohmann::json::parse(builtin_pipeline_scan_to_rig()),
                                     "pipelines/scan_to_rig.json (built in)", registry, sources);

  const bool partial = !spec.until.empty();
  if (partial && !spec.cache)
    throw InputError("--until", "", "a partial run needs --cache: its results are kept only there");
  if (partial && !spec.out.empty())
    throw InputError("--until", "", "a partial run writes no outputs; leave out --out (" + spec.out.string() + ")");
  if (!partial && !spec.item.empty())
    throw InputError("--item", "", "an item is run only by a partial run (--until STAGE_ID)");
  if (!partial && spec.out.empty()) throw InputError("--out", "", "an output folder is required");
  // Refuse a job that would not fit before anything is allocated.
  const JobMemoryEstimate memory = estimate_job_memory(scan, annotations, pipeline, options, config_name);
  const MemoryBudget budget = spec.memory_budget ? *spec.memory_budget : default_memory_budget();
  {
    std::string file = spec.annotations.string(), field = "/skeleton";
    if (memory.volume_bytes >= std::max(memory.frame_bytes, memory.skeleton_bytes)) {
      file = memory.resolution_file;
      field = memory.resolution_field;
    } else if (memory.frame_bytes >= memory.skeleton_bytes) {
      file = scan.description.string();
      field = "/depth_intrinsics";
    }
    check_memory_budget(memory.total(), budget, file, field,
                        "this job (a " + (memory.resolution_text.empty() ? std::to_string(memory.resolution) : memory.resolution_text) + "^3 volume: " +
                            format_bytes(memory.volume_bytes) + "; " + std::to_string(scan.frames.size()) +
                            " frames: " + format_bytes(memory.frame_bytes) + "; " +
                            std::to_string(annotations.nodes.size()) + " nodes: " +
                            format_bytes(memory.skeleton_bytes) + "; the program: " +
                            format_bytes(memory.process_bytes) + ")");
  }
  std::optional<StageCache> cache;
  if (spec.cache) cache.emplace(*spec.cache);
  // Checks the folder can be made before the work starts.
  std::optional<OutputFolder> out_folder;
  if (!partial) out_folder.emplace(spec.out);

  // Every log line of this job carries the caller's fields (a daemon's job name).
  auto with_job = [&spec](nlohmann::json fields) {
    if (spec.log_fields.is_object()) fields.update(spec.log_fields);
    return fields;
  };
  log_info("job_started", "job started",
           with_job({{"scan", spec.scan.string()}, {"name", scan.name}, {"frames", scan.frames.size()},
                     {"pipeline", pipeline.name}, {"cache", spec.cache ? spec.cache->string() : ""},
                     {"memory_estimate_bytes", memory.total()}, {"memory_budget_bytes", budget.bytes}}));

  // 2. Run the pipeline.
  ArtifactMap inputs = {{"scan", make_artifact(scan)}, {"annotations", make_artifact(annotations)}};
  RunSettings settings;
  settings.only_nodes = spec.until;
  settings.only_item = spec.item;
  settings.cache = cache ? &*cache : nullptr;
  settings.cache_scope = scan.name;
  if (budget.bytes > 0)
    settings.memory_budget = {budget.bytes - memory.total(), "what is left of the budget of " + format_bytes(budget.bytes) +
                                                                 " (" + budget.source + ") after this job's estimate of " +
                                                                 format_bytes(memory.total())};
  if (!partial)  // a partial run reads nothing back: its results stay in the cache
    for (const auto& [kind, id] : pipeline.outputs)
      if (kind != "tsdf_vdb" || spec.write_volume) settings.read_before_return.push_back(id);
  // The rig exports are encoded and written as soon as the rig is ready, beside the
  // stages still running (the report's figures): each is a core's work for ~0.1 s.
  struct RigFile {
    std::string kind, file;
    double wall_s = 0;
  };
  std::map<std::string, std::vector<RigFile>> rig_files;  // pipeline node id -> its exports
  if (!partial)
    for (const auto& [kind, id] : pipeline.outputs)
      if (kind == "glb" || kind == "fbx") rig_files[id].push_back({kind, output_file_name(kind, scan.name)});
  settings.on_output = [&](const std::string& id, const ArtifactPtr& artifact) {
    auto it = rig_files.find(id);
    if (it == rig_files.end()) return;
    const Rig& rig = value_of<Rig>(*artifact);
    std::vector<RigFile>& files = it->second;
    tbb::parallel_for(size_t(0), files.size(), [&](size_t k) {
      RigFile& f = files[k];
      const auto write_start = std::chrono::steady_clock::now();
      const std::string path = (spec.out / f.file).string();  // named in errors
      out_folder->write_file(f.file, f.kind == "glb" ? glb_bytes(rig, path, scan.name) : fbx_bytes(rig, path, scan.name));
      f.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count();
    });
  };
  settings.on_event = [&spec, &with_job](const StageEvent& e) {
    if (e.kind == StageEvent::Kind::started) {
      log_event(LogLevel::kDebug, "stage_started", "stage " + e.id + (e.item.empty() ? "" : " [" + e.item + "]") + " started",
                with_job({{"stage", e.id}, {"item", e.item}}));
    } else {
      const StageRecord& r = *e.record;
      nlohmann::json fields = {{"stage", r.name}, {"wall_s", r.wall_s}, {"cache", r.hit ? "hit" : "miss"}};
      if (!r.item.empty()) fields["item"] = r.item;
      if (!r.hit) fields["why"] = r.why;
      log_info("stage_finished", "stage " + r.name + (r.item.empty() ? "" : " [" + r.item + "]") + " done",
               with_job(fields));
    }
    if (spec.on_stage_event) spec.on_stage_event(e);
  };
  PipelineResult result = with_config_file(config_name, [&] {
    try {
      return run_pipeline(pipeline, inputs, options, settings);
    } catch (const OverBudgetError& e) {  // stages name the annotations generically
      if (e.file() != "annotations") throw;
      throw OverBudgetError(spec.annotations.string(), e.field(), e.message());
    }
  });

  JobResult job;
  if (partial) {
    double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    job.report = {{"format", "skelseg-report/1"}, {"name", scan.name}, {"pipeline", pipeline.name},
                  {"partial", {{"until", spec.until}, {"item", spec.item}}},
                  {"stages", stage_records_json(result.records)}, {"wall_s", wall}};
    log_info("job_finished", "partial job finished", {{"until", spec.until}, {"item", spec.item}, {"wall_s", wall}});
    return job;
  }
  // 3. Outputs, then the report, into the temp folder; then swap it into place.
  OutputFolder& out = *out_folder;
  nlohmann::json outputs = nlohmann::json::object();
  nlohmann::json sections = nlohmann::json::object();
  const ReportFigures* html_figures = nullptr;
  nlohmann::json write_s = nlohmann::json::object();  // seconds spent writing each output file
  auto since = [](std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  for (const auto& [kind, id] : pipeline.outputs) {
    if (kind == "tsdf_vdb" && !spec.write_volume) continue;
    std::string file = output_file_name(kind, scan.name);
    const ArtifactPtr& artifact = result.outputs.at(id);
    if (file.empty()) {
      add_report_section(sections, kind, *artifact, result, pipeline);
      continue;
    }
    if (kind == "tsdf_vdb") {
      const auto write_start = std::chrono::steady_clock::now();
      write_tsdf_vdb(out.staging() / file, value_of<TsdfVolume>(*artifact));
      write_s[kind] = {{"wall_s", since(write_start)}};
    } else if (kind == "glb" || kind == "fbx") {
      // Written by settings.on_output while the pipeline ran.
      for (const RigFile& f : rig_files.at(id))
        if (f.kind == kind) write_s[kind] = {{"wall_s", f.wall_s}};
    } else if (kind == "html") {
      html_figures = &value_of<ReportFigures>(*artifact);  // written last: it shows the whole report
    }
    outputs[kind] = file;
    job.outputs[kind] = spec.out / file;
  }
  double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  job.report = {{"format", "skelseg-report/1"},
                {"name", scan.name},
                {"skelseg_version", SKELSEG_VERSION},
                {"scan", {{"path", spec.scan.string()}, {"format", scan.format}, {"frames", scan.frames.size()}}},
                {"annotations", {{"path", spec.annotations.string()}, {"skeleton", annotations.skeleton_template.empty() ? "inline" : annotations.skeleton_template}, {"nodes", annotations.tree.size()}}},
                {"pipeline", pipeline.name},
                {"stages", stage_records_json(result.records)},
                {"outputs", outputs},
                {"output_writes", write_s},
                {"memory", {{"estimated_bytes", memory.total()}}},
                {"wall_s", wall}};
  job.report.update(sections);
  out.write_text("report.json", job.report.dump(2) + "\n");
  if (html_figures) out.write_text("report.html", report_html(job.report, html_figures->sections));
  job.outputs["report"] = spec.out / "report.json";
  out.commit();
  log_info("job_finished", "job finished", with_job({{"out", spec.out.string()}, {"wall_s", wall}}));
  return job;
}

}  // namespace skelseg
