// skelseg: the command-line entry point. Argument parsing and wiring only; the work
// is done by the library. Exit codes: 0 success, 2 bad input (the message names the
// file and the field), 3 internal failure, 4 over the memory budget.
#include <signal.h>
#include <tbb/global_control.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "skelseg/capture/capture_scan.h"
#include "skelseg/capture/read_marker_board.h"
#include "add_annotate_command.h"
#include "add_farm_commands.h"
#include "add_regress_command.h"
#include "unknown_words.h"
#include "skelseg/core/error.h"
#include "skelseg/core/log.h"
#include "skelseg/core/json_reader.h"
#include "skelseg/fusion/fuse_tsdf.h"
#include "skelseg/fusion/register_fusion_stages.h"
#include "skelseg/fusion/tsdf_vdb.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/job/run_job.h"
#include "skelseg/job/write_outputs.h"
#include "skelseg/pipeline/resolve_stage_options.h"
#include "skelseg/pipeline/stage_registry.h"
#include "skelseg/synth/synth_scan.h"

namespace fs = std::filesystem;
using namespace skelseg;

namespace {

struct GlobalOptions {
  std::string log_format = "human";
  std::string log_level = "info";
  int threads = 0;
};

// Runs a subcommand body, turning errors into exit codes and one log line.
int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const OverBudgetError& e) {
    log_error("over_memory_budget", e.what(), {{"file", e.file()}, {"field", e.field()}, {"exit_code", 4}});
    return kExitOverBudget;
  } catch (const InputError& e) {
    log_error("bad_input", e.what(), {{"file", e.file()}, {"field", e.field()}, {"exit_code", 2}});
    return kExitBadInput;
  } catch (const InternalError& e) {
    log_error("internal_error", e.what(), {{"exit_code", 3}});
    return kExitInternal;
  } catch (const std::exception& e) {
    log_error("internal_error", e.what(), {{"exit_code", 3}});
    return kExitInternal;
  }
}

// Refuses to write a scan over a non-empty folder: stale frames would mix in.
void require_empty_or_absent(const fs::path& dir, bool overwrite) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "", "exists and is not a folder");
  if (fs::is_empty(dir, ec)) return;
  if (!overwrite) throw InputError(dir.string(), "", "folder is not empty (pass --overwrite to replace it)");
  fs::remove_all(dir);
}

void add_synth(CLI::App& app, int* result) {
  auto opts = std::make_shared<SynthOptions>();
  auto out = std::make_shared<std::string>();
  auto overwrite = std::make_shared<bool>(false);
  auto no_noise = std::make_shared<bool>(false);
  auto board = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "synth",
      "Write a synthetic RGB-D scan of a procedural plush toy, or of an artist's rigged character "
      "(--model, --pose) (skelseg-scan/1), its annotations and its ground truth (labelled surface, "
      "nodes, ground plane; for a character also its posed mesh and artist weights). Deterministic by seed.");
  sub->add_option("--out", *out, "Output folder (scan.json, depth/, color/, annotations.json, truth.json)")
      ->required();
  sub->add_option("--toy", opts->toy, "humanoid (bear) or quadruped (dog)")
      ->check(CLI::IsMember({"humanoid", "quadruped"}))
      ->capture_default_str();
  sub->add_option("--model", opts->model_file,
                  "A rigged character (.glb with a skin) to pose and scan instead of a procedural toy")
      ->check(CLI::ExistingFile);
  sub->add_option("--pose", opts->pose_file,
                  "With --model: the pose file (skelseg-pose/1): joint rotations, size, the template and "
                  "how the model's joints map onto its nodes")
      ->check(CLI::ExistingFile);
  sub->get_option("--model")->needs(sub->get_option("--pose"));
  sub->get_option("--pose")->needs(sub->get_option("--model"));
  sub->get_option("--toy")->excludes(sub->get_option("--model"));
  sub->add_option("--seed", opts->seed, "Random seed")->capture_default_str();
  sub->add_option("--cameras", opts->cameras, "Number of cameras, 24..48")->capture_default_str();
  sub->add_option("--rings", opts->rings, "Camera rings, 2..3")->capture_default_str();
  sub->add_option("--width", opts->width, "Image width (px)")->capture_default_str();
  sub->add_option("--height", opts->height, "Image height (px)")->capture_default_str();
  sub->add_option("--tilt-deg", opts->tilt_deg, "Tilt of the world frame against the model frame (degrees)")
      ->capture_default_str();
  sub->add_option("--girth", opts->girth, "Humanoid only: body and limb thickness factor, (0.5, 2]")
      ->capture_default_str();
  sub->add_option("--click-noise-px", opts->click_noise_px, "Annotation click noise (px, std dev)")
      ->capture_default_str();
  sub->add_flag("--no-noise", *no_noise, "Exact depth (only the 1 mm quantisation)");
  sub->add_option("--board", *board,
                  "Marker board file (skelseg-board/1) to print on the ground slab; writes board.json with this "
                  "scan's board_to_world, for testing capture");
  sub->add_flag("--overwrite", *overwrite, "Replace a non-empty output folder");
  sub->callback([=] {
    *result = guarded([=] {
      opts->noise = !*no_noise;
      if (!board->empty()) opts->board = read_marker_board(*board);
      require_empty_or_absent(*out, *overwrite);
      // Written into a sibling staging folder and renamed into place: a killed run
      // leaves no half-written scan behind.
      OutputFolder folder(*out);
      synth_scan(*opts, folder.staging());
      folder.commit();
      const fs::path dir = folder.final_dir();
      log_info("synth_done", "wrote synthetic scan",
               {{"scan", dir.string()}, {"annotations", (dir / "annotations.json").string()},
                {"truth", (dir / "truth.json").string()}});
      std::cout << dir.string() << "\n";
      return kExitOk;
    });
  });
}

// The capture options shared by `capture` and `run --capture`.
void add_capture_options(CLI::App* sub, const std::shared_ptr<CaptureOptions>& opts,
                         const std::shared_ptr<std::string>& board, const std::shared_ptr<std::string>& calibration) {
  sub->add_option("--board", *board, "Marker board definition (skelseg-board/1 JSON)");
  sub->add_option("--calibration", *calibration,
                  "Camera calibration (skelseg-calibration/1 JSON); default: intrinsics from the device");
  sub->add_option("--frames", opts->max_frames, "Depth/colour frame pairs to read, at most")->capture_default_str();
  sub->add_option("--min-frames", opts->min_frames, "Frames with the board needed, at least")->capture_default_str();
  sub->add_option("--stream-timeout", opts->end_of_stream_s, "Seconds without a frame that end the capture")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

void add_capture(CLI::App& app, int* result) {
  auto opts = std::make_shared<CaptureOptions>();
  auto board = std::make_shared<std::string>();
  auto calibration = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "capture",
      "Record a scan (skelseg-scan/1) from an OpenNI2 RGB-D camera or an .oni recording, with camera poses "
      "from a marker board seen in the colour frames; frames without the board are dropped and counted.");
  sub->add_option("--device", opts->device, "OpenNI2 device URI or .oni file (default: the first device found)")
      ->expected(0, 1);
  sub->add_option("--out", *out, "Scan folder to write (must be empty or absent)")->required();
  add_capture_options(sub, opts, board, calibration);
  sub->get_option("--board")->required();
  sub->add_option("--name", opts->name, "Scan name (default: the folder's name)");
  sub->add_flag("--overwrite", opts->overwrite, "Replace a non-empty output folder");
  auto record = std::make_shared<std::string>();
  sub->add_option("--record-oni", *record, "Also record the raw depth and colour streams to this .oni file");
  sub->callback([=] {
    *result = guarded([=] {
      if (!record->empty()) opts->record_oni = fs::path(*record);
      opts->out = *out;
      opts->board = *board;
      if (!calibration->empty()) opts->calibration = fs::path(*calibration);
      CaptureResult r = capture_scan(*opts);
      std::cout << r.scan_dir.string() << "\n";
      return kExitOk;
    });
  });
}

void add_run(CLI::App& app, int* result) {
  auto spec = std::make_shared<JobSpec>();
  auto config = std::make_shared<std::string>();
  auto cache = std::make_shared<std::string>();
  auto pipeline = std::make_shared<std::string>();
  auto scan = std::make_shared<std::string>();
  auto annotations = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "run",
      "Run one job: a scan and its annotations through the pipeline (default: the built-in "
      "pipelines/scan_to_rig.json). Writes the pipeline's outputs and report.json into --out, which is "
      "replaced as a whole (a killed job leaves the previous outputs or none). With --cache, every stage's "
      "output is cached by content, so a rerun recomputes only what changed.");
  auto capture = std::make_shared<CaptureOptions>();
  auto capture_out = std::make_shared<std::string>();
  auto board = std::make_shared<std::string>();
  auto calibration = std::make_shared<std::string>();
  CLI::Option* scan_opt =
      sub->add_option("--scan", *scan, "Scan folder: skelseg-scan/1 (scan.json), TUM RGB-D or 7-Scenes layout");
  CLI::Option* capture_opt =
      sub->add_option("--capture", capture->device,
                      "Instead of --scan: record a scan first from this OpenNI2 device URI or .oni file (no value: "
                      "the first device found) into --capture-out, then run on it")
          ->expected(0, 1)
          ->excludes(scan_opt);
  sub->add_option("--capture-out", *capture_out, "With --capture: where the recorded scan is kept")->needs(capture_opt);
  add_capture_options(sub, capture, board, calibration);
  for (const char* name : {"--board", "--calibration", "--frames", "--min-frames", "--stream-timeout"})
    sub->get_option(name)->needs(capture_opt);  // never silently ignored
  sub->add_option("--annotations", *annotations, "annotations.json (skelseg-annotations/1)")->required();
  sub->add_option("--out", *out, "Output folder (required, except for a partial run)");
  sub->add_option("--config", *config, "Options JSON (see configs/default.json; unknown keys are errors)");
  sub->add_option("--cache", *cache, "Stage cache folder (made with its parents if missing; may be shared by many jobs and hosts)");
  sub->add_option("--pipeline", *pipeline, "Pipeline JSON (default: the built-in scan_to_rig)");
  auto write_volume = std::make_shared<bool>(false);
  sub->add_flag("--write-volume", *write_volume, "Also write <name>.tsdf.vdb, the fused TSDF (OpenVDB)");
  auto memory_budget = std::make_shared<std::string>();
  sub->add_option("--memory-budget", *memory_budget,
                  "Memory the job may use, e.g. 8G or 512M (0 = unlimited; default: the memory available, "
                  "within this process's cgroup limit). A job estimated to need more is refused (exit code 4)");
  sub->add_option("--until", spec->until,
                  "Partial run (farm steps sharing --cache): only these stage ids (comma-separated) and what "
                  "they need; results go to the cache only, no --out")
      ->delimiter(',');
  sub->add_option("--item", spec->item,
                  "With --until: a per-item stage named there runs only this item (a bone, \"parent->child\")");
  sub->callback([=] {
    *result = guarded([=] {
      if (capture_opt->count() > 0) {
        if (capture_out->empty()) throw InputError("--capture-out", "", "--capture needs --capture-out DIR");
        if (board->empty()) throw InputError("--board", "", "--capture needs --board FILE");
        capture->out = *capture_out;
        capture->board = *board;
        if (!calibration->empty()) capture->calibration = fs::path(*calibration);
        *scan = capture_scan(*capture).scan_dir.string();
      } else if (scan->empty()) {
        throw InputError("--scan", "", "give --scan DIR (a recorded scan) or --capture [URI] (record one first)");
      }
      spec->scan = *scan;
      spec->annotations = *annotations;
      spec->out = *out;
      if (!config->empty()) spec->config = fs::path(*config);
      if (!cache->empty()) spec->cache = fs::path(*cache);
      if (!pipeline->empty()) spec->pipeline = fs::path(*pipeline);
      spec->write_volume = *write_volume;
      if (!memory_budget->empty())
        spec->memory_budget = MemoryBudget{parse_byte_size(*memory_budget, "--memory-budget"), "--memory-budget"};
      JobResult r = run_job(*spec);
      if (!spec->until.empty()) std::cout << r.report.dump() << "\n";  // a partial run: its stage records
      for (const auto& [kind, path] : r.outputs) std::cout << kind << "\t" << path.string() << "\n";
      return kExitOk;
    });
  });
}

void add_fuse(CLI::App& app, int* result) {
  auto scan = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto config = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "fuse",
      "Fuse a scan's depth and colour frames into a TSDF volume and write it as OpenVDB grids "
      "(tsdf, weight, color, color_weight) that OpenVDB's own tools (vdb_print, vdb_view) read.");
  sub->add_option("--scan", *scan, "Scan folder: skelseg-scan/1, TUM RGB-D or 7-Scenes layout")->required();
  sub->add_option("--out", *out, "Output .vdb file (written to a temp file, then renamed)")->required();
  sub->add_option("--config", *config, "Options JSON; its \"fusion\" section is used");
  sub->callback([=] {
    *result = guarded([=] {
      Scan s = read_scan(*scan);
      StageRegistry registry;
      register_builtin_stages(registry);
      std::string config_name = config->empty() ? "config" : *config;
      nlohmann::json config_json = config->empty() ? nlohmann::json(nullptr) : read_json_file(*config);
      StageOptions options = resolve_stage_options(registry, config_json, config_name);
      const nlohmann::json& fusion = options_for(options, *registry.find("fuse_tsdf"));
      FuseOptions fuse = with_config_file(config_name, [&] { return fuse_options_from_json(fusion); });
      VolumeGrid grid = with_config_file(config_name, [&] { return volume_grid_from_json(fusion, s); });
      FuseStats stats;
      TsdfVolume volume = fuse_tsdf(s, grid, fuse, &stats);
      write_tsdf_vdb(*out, volume);
      log_info("fuse_done", "fused scan",
               {{"frames", stats.frames}, {"observed_voxels", stats.observed_voxels},
                {"surface_voxels", stats.surface_voxels}, {"resolution", grid.dims.x()},
                {"decode_s", stats.decode_s}, {"integrate_s", stats.integrate_s}, {"out", *out}});
      std::cout << *out << "\n";
      return kExitOk;
    });
  });
}

void add_config(CLI::App& app, int* result) {
  CLI::App* sub = app.add_subcommand(
      "config", "Print every option with its default, as a config file holds them (configs/default.json).");
  sub->callback([=] {
    *result = guarded([] {
      std::cout << default_config().dump(2) << "\n";
      return kExitOk;
    });
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skelseg: RGB-D scans of plush toys to rigged, skinned meshes (Noh et al., SkelSeg)"};
  app.set_version_flag("--version", std::string("skelseg ") + SKELSEG_VERSION);
  app.require_subcommand(1);
  GlobalOptions global;
  app.add_option("--log-format", global.log_format, "human (default) or json (one object per line, on stderr)")
      ->check(CLI::IsMember({"human", "json"}));
  app.add_option("--log-level", global.log_level, "debug, info, warn or error")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}));
  app.add_option("--threads", global.threads, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  app.fallthrough();

  // Past a file-size limit (ulimit -f, a farm's quota) a write must fail with EFBIG and
  // be reported, not kill the process with SIGXFSZ halfway through a file.
  signal(SIGXFSZ, SIG_IGN);
  int result = kExitOk;
  std::unique_ptr<tbb::global_control> thread_limit;
  app.parse_complete_callback([&] {
    LogFormat format = LogFormat::kHuman;
    LogLevel level = LogLevel::kInfo;
    parse_log_format(global.log_format, &format);
    parse_log_level(global.log_level, &level);
    setup_logging(format, level);
    if (global.threads > 0)
      thread_limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                           global.threads);
  });
  add_run(app, &result);
  add_capture(app, &result);
  add_fuse(app, &result);
  add_synth(app, &result);
  add_config(app, &result);
  add_farm_commands(app, &result, guarded);
  add_regress_command(app, &result, guarded);
  add_annotate_command(app, &result, guarded);

  if (const std::string unknown = unknown_words(app, argc, argv, "skelseg"); !unknown.empty()) {
    std::cerr << unknown << "\nRun with --help for more information.\n";
    return kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message
    return kExitBadInput;
  }
  return result;
}
