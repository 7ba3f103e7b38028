// End to end: `skelseg run` on a small synthetic scan, through the real binary.
// Checks the report (FORMATS.md section 3), the cache's hit / miss / corrupt / options
// changed / input changed behaviour, byte-identical reruns, bad-input exit codes and
// messages, JSON log lines, the whole-folder output swap, and configs/default.json.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skelseg/core/error.h"
#include "skelseg/fusion/tsdf_vdb.h"
#include "skelseg/job/run_job.h"
#include "skelseg/io/read_image_file.h"
#include "skelseg/io/write_png_file.h"
#include "skelseg/synth/synth_scan.h"
#include "support/small_synth_scan.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using namespace skelseg;
using namespace skelseg::testing;

namespace {

// One small synthetic scan for the whole suite (made once: synthesis dominates runtime).
class RunJob : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<ScratchDir>("run-job");
    SynthResult r = small_synth_scan(dir_->path() / "scan");
    scan_ = r.scan_dir;
    annotations_ = r.annotations;
    nlohmann::json scan_json = nlohmann::json::parse(read_text(scan_ / "scan.json"));
    name_ = scan_json["name"].get<std::string>();
    // The scan's own volume at 64^3 rather than 128^3: an eighth of the bytes to write,
    // hash and cache per run, and the same code paths.
    small_volume_ = {{"use_scan_hint", false},
                     {"origin", scan_json["volume"]["origin"]},
                     {"size_m", scan_json["volume"]["size"]},
                     {"resolution", 64}};
    small_config_ = dir_->path() / "small.json";
    write_text(small_config_, config_with({}).dump(2));
  }
  // A config: the small volume plus the given fusion options.
  static nlohmann::json config_with(nlohmann::json fusion) {
    fusion["volume"] = small_volume_;
    return {{"fusion", fusion}};
  }
  static void TearDownTestSuite() { dir_.reset(); }

  static fs::path scratch(const std::string& child) { return dir_->path() / child; }

  // `skelseg run` on the suite's scan, plus extra arguments.
  static CommandResult run(const fs::path& out, std::vector<std::string> extra = {},
                           const fs::path& scan = scan_, const fs::path& annotations = annotations_) {
    std::vector<std::string> args = {"run", "--scan", scan.string(), "--annotations", annotations.string(),
                                     "--out", out.string(), "--write-volume"};
    args.insert(args.end(), extra.begin(), extra.end());
    if (std::find(extra.begin(), extra.end(), "--config") == extra.end()) {
      args.insert(args.end(), {"--config", small_config_.string()});
    }
    return run_skelseg(args);
  }
  static CommandResult run_cached(const fs::path& out, const fs::path& cache, std::vector<std::string> extra = {},
                                  const fs::path& scan = scan_) {
    extra.insert(extra.begin(), {"--cache", cache.string()});
    return run(out, extra, scan);
  }

  static nlohmann::json report(const fs::path& out) { return nlohmann::json::parse(read_text(out / "report.json")); }
  static nlohmann::json fuse_record(const fs::path& out) {
    nlohmann::json r = report(out);
    for (const auto& s : r["stages"])
      if (s["name"] == "fuse") return s;
    ADD_FAILURE() << "no fuse stage in " << r.dump();
    return nullptr;
  }
  static fs::path vdb(const fs::path& out) { return out / (name_ + ".tsdf.vdb"); }
  static fs::path make_cache(const std::string& name) {
    fs::path c = scratch(name);
    fs::create_directories(c);
    return c;
  }

  static std::unique_ptr<ScratchDir> dir_;
  static fs::path scan_, annotations_, small_config_;
  static std::string name_;
  static nlohmann::json small_volume_;
};

std::unique_ptr<ScratchDir> RunJob::dir_;
fs::path RunJob::scan_, RunJob::annotations_, RunJob::small_config_;
std::string RunJob::name_;
nlohmann::json RunJob::small_volume_;

// The report without its timings, which are the only fields allowed to differ between runs.
nlohmann::json without_wall_s(nlohmann::json j) {
  if (j.is_object()) {
    j.erase("wall_s");
    for (auto& [k, v] : j.items()) v = without_wall_s(v);
  } else if (j.is_array()) {
    for (auto& v : j) v = without_wall_s(v);
  }
  return j;
}

// Files under a cache's objects/ ending in `suffix`.
std::vector<fs::path> cache_objects(const fs::path& cache, const std::string& suffix) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(cache / "objects")) {
    std::string p = e.path().string();
    if (e.is_regular_file() && p.size() >= suffix.size() && p.compare(p.size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(e.path());
  }
  return out;
}

// Siblings left by the output folder swap (".NAME.tmp-*", ".NAME.old-*").
std::vector<std::string> swap_leftovers(const fs::path& out) {
  std::vector<std::string> left;
  const std::string tmp = "." + out.filename().string() + ".tmp-", old = "." + out.filename().string() + ".old-";
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    std::string n = e.path().filename().string();
    if (n.rfind(tmp, 0) == 0 || n.rfind(old, 0) == 0) left.push_back(n);
  }
  return left;
}

std::vector<std::string> file_names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

void copy_scan(const fs::path& from, const fs::path& to) {
  fs::copy(from, to, fs::copy_options::recursive);
}

// A depth frame file of the scan (from scan.json), by index.
fs::path depth_frame(const fs::path& scan, int index) {
  nlohmann::json j = nlohmann::json::parse(read_text(scan / "scan.json"));
  return scan / j["frames"][index]["depth"].get<std::string>();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_F(RunJob, ReportFollowsFormatsAndOutputsExist) {
  fs::path out = scratch("out-report");
  fs::path cache = make_cache("cache-report");
  auto r = run_cached(out, cache);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json rep = report(out);
  EXPECT_EQ(rep["format"], "skelseg-report/1");
  EXPECT_EQ(rep["name"], name_);
  ASSERT_TRUE(rep["stages"].is_array());
  ASSERT_GE(rep["stages"].size(), 1u);
  for (const auto& s : rep["stages"]) {
    for (const char* key : {"name", "item", "wall_s", "cache", "counts"}) EXPECT_TRUE(s.contains(key)) << key << " in " << s;
    EXPECT_TRUE(s["name"].is_string());
    EXPECT_TRUE(s["item"].is_null() || s["item"].is_string());
    EXPECT_TRUE(s["wall_s"].is_number());
    EXPECT_GE(s["wall_s"].get<double>(), 0.0);
    EXPECT_TRUE(s["cache"] == "hit" || s["cache"] == "miss") << s;
    if (s["cache"] == "miss") {
      EXPECT_TRUE(s["why"].is_string()) << s;
    }
    EXPECT_TRUE(s["counts"].is_object());
  }
  nlohmann::json fuse = fuse_record(out);
  EXPECT_EQ(fuse["item"], nullptr);
  EXPECT_EQ(fuse["cache"], "miss");
  EXPECT_EQ(fuse["why"], "new");
  EXPECT_EQ(fuse["counts"]["frames"], 24);

  ASSERT_TRUE(rep["outputs"].is_object());
  ASSERT_TRUE(rep["outputs"].contains("tsdf_vdb"));
  for (const auto& [kind, file] : rep["outputs"].items()) {
    EXPECT_TRUE(fs::is_regular_file(out / file.get<std::string>())) << kind << ": " << file;
  }
  EXPECT_EQ(out / rep["outputs"]["tsdf_vdb"].get<std::string>(), vdb(out));

  // The volume reads back and agrees with the counts the report gives.
  TsdfVolume v = read_tsdf_vdb(vdb(out));
  size_t observed = 0, surface = 0;
  for (size_t i = 0; i < v.tsdf.size(); ++i) {
    if (v.weight[i] <= 0) continue;
    ++observed;
    if (std::abs(v.tsdf[i]) < v.truncation) ++surface;
  }
  EXPECT_EQ(v.grid.dims.x(), 64);
  EXPECT_EQ(v.grid.dims.x(), fuse["counts"]["resolution"].get<int>());
  EXPECT_EQ(observed, fuse["counts"]["observed_voxels"].get<size_t>());
  EXPECT_EQ(surface, fuse["counts"]["surface_voxels"].get<size_t>());
  EXPECT_GT(surface, 1000u);

  // stdout lists the outputs, report included.
  EXPECT_TRUE(contains(r.output, (out / "report.json").string())) << r.output;
}

TEST_F(RunJob, SecondRunIsAllHitsAndByteIdentical) {
  fs::path cache = make_cache("cache-rerun");
  fs::path out1 = scratch("out-rerun-1"), out2 = scratch("out-rerun-2");
  auto r1 = run_cached(out1, cache);
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  auto r2 = run_cached(out2, cache);
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  const nlohmann::json second = report(out2);  // named: a range-for over a temporary's member dangles
  for (const auto& s : second["stages"]) {
    EXPECT_EQ(s["cache"], "hit") << s;
    EXPECT_FALSE(s.contains("why")) << s;
  }
  EXPECT_EQ(fuse_record(out1)["counts"], fuse_record(out2)["counts"]);
  EXPECT_TRUE(read_text(vdb(out1)) == read_text(vdb(out2))) << "the .vdb outputs differ";
  // Apart from timings, only the cache column may differ.
  nlohmann::json a = without_wall_s(report(out1)), b = without_wall_s(report(out2));
  for (auto& s : a["stages"]) { s.erase("cache"); s.erase("why"); }
  for (auto& s : b["stages"]) { s.erase("cache"); s.erase("why"); }
  EXPECT_EQ(a, b);
  // Same out folder, same cache: report.json is byte-identical apart from wall_s.
  auto r3 = run_cached(out1, cache);
  ASSERT_EQ(r3.exit_code, 0) << r3.output;
  EXPECT_EQ(without_wall_s(report(out1)), without_wall_s(report(out2)));
}

TEST_F(RunJob, CorruptCacheEntryIsAMissThenAHitAgain) {
  fs::path cache = make_cache("cache-corrupt");
  fs::path first = scratch("out-corrupt-first");
  auto r = run_cached(first, cache);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string expected = read_text(vdb(first));

  struct Damage {
    const char* what;
    std::function<void(const fs::path& cache)> apply;
  };
  // The fuse stage's entry (the pipeline has other stages; their entries stay intact).
  auto fuse_entries = [](const fs::path& c) {
    std::vector<fs::path> out;
    for (const fs::path& m : cache_objects(c, ".manifest.json"))
      if (nlohmann::json::parse(read_text(m)).value("type", "") == "tsdf_volume") out.push_back(m);
    return out;
  };
  auto fuse_entry = [&](const fs::path& c, const std::string& suffix) {
    std::vector<fs::path> manifests = fuse_entries(c);
    EXPECT_EQ(manifests.size(), 1u);
    std::string m = manifests.at(0).string();
    return fs::path(m.substr(0, m.size() - std::string(".manifest.json").size()) + suffix);
  };
  const std::vector<Damage> damages = {
      {"flipped data byte",
       [&](const fs::path& c) {
         fs::path data = fuse_entry(c, ".data");
         std::string bytes = read_text(data);
         bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
         write_text(data, bytes);
       }},
      {"truncated data",
       [&](const fs::path& c) {
         fs::path data = fuse_entry(c, ".data");
         fs::resize_file(data, fs::file_size(data) / 3);
       }},
      {"garbled manifest", [&](const fs::path& c) { write_text(fuse_entry(c, ".manifest.json"), "{\"key\": 12,"); }},
      {"deleted manifest", [&](const fs::path& c) { fs::remove(fuse_entry(c, ".manifest.json")); }},
  };
  for (const auto& d : damages) {
    SCOPED_TRACE(d.what);
    d.apply(cache);
    fs::path out = scratch(std::string("out-corrupt-") + d.what);
    auto miss = run_cached(out, cache);
    ASSERT_EQ(miss.exit_code, 0) << miss.output;
    nlohmann::json fuse = fuse_record(out);
    EXPECT_EQ(fuse["cache"], "miss");
    EXPECT_EQ(fuse["why"], "corrupt") << fuse;
    EXPECT_TRUE(read_text(vdb(out)) == expected) << "recomputed output differs from the first run's";
    // The recomputation re-stored the entry whole (the next damage starts from it).
    EXPECT_EQ(fuse_entries(cache).size(), 1u);
    EXPECT_TRUE(fs::exists(fuse_entry(cache, ".data")));
  }
  // And after the last repair a further run is a hit again (one run, for time's sake).
  fs::path out = scratch("out-corrupt-repaired");
  auto hit = run_cached(out, cache);
  ASSERT_EQ(hit.exit_code, 0) << hit.output;
  EXPECT_EQ(fuse_record(out)["cache"], "hit");
  EXPECT_TRUE(read_text(vdb(out)) == expected);
}

TEST_F(RunJob, OptionsChangedAndInputChangedAreExplained) {
  fs::path cache = make_cache("cache-changes");
  fs::path scan = scratch("scan-copy-changes");
  copy_scan(scan_, scan);
  fs::path out = scratch("out-changes");
  auto r = run_cached(out, cache, {}, scan);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(fuse_record(out)["why"], "new");

  // A fusion option.
  fs::path config = scratch("config-trunc.json");
  write_text(config, config_with({{"truncation_voxels", 3}}).dump());
  r = run_cached(out, cache, {"--config", config.string()}, scan);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(fuse_record(out)["cache"], "miss");
  EXPECT_EQ(fuse_record(out)["why"], "options changed");
  EXPECT_NEAR(read_tsdf_vdb(vdb(out)).truncation, 3 * read_tsdf_vdb(vdb(out)).grid.voxel_size, 1e-6);
  r = run_cached(out, cache, {"--config", config.string()}, scan);
  EXPECT_EQ(fuse_record(out)["cache"], "hit");

  // One pixel of one depth frame.
  fs::path frame = depth_frame(scan, 5);
  cv::Mat depth = skelseg::read_image_file(frame);
  ASSERT_EQ(depth.type(), CV_16UC1);
  depth.at<uint16_t>(depth.rows / 2, depth.cols / 2) += 7;
  skelseg::write_png_file(frame, depth);
  r = run_cached(out, cache, {"--config", config.string()}, scan);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(fuse_record(out)["cache"], "miss");
  EXPECT_EQ(fuse_record(out)["why"], "input changed");
}

TEST_F(RunJob, BadInputExitsWithTwoAndNamesFileAndField) {
  fs::path out = scratch("out-bad");
  auto expect_bad = [&](const CommandResult& r, std::vector<std::string> parts) {
    EXPECT_EQ(r.exit_code, 2) << r.output;
    for (const auto& p : parts) EXPECT_TRUE(contains(r.output, p)) << "'" << p << "' missing from: " << r.output;
    EXPECT_FALSE(fs::exists(out)) << "a failed run made the output folder";
  };
  {
    SCOPED_TRACE("unknown option key");
    fs::path config = scratch("config-unknown.json");
    write_text(config, R"({"fusion": {"truncation_voxel": 4}})");
    expect_bad(run(out, {"--config", config.string()}), {config.string(), "/fusion/truncation_voxel"});
  }
  {
    SCOPED_TRACE("bad value kind");
    fs::path config = scratch("config-kind.json");
    write_text(config, R"({"fusion": {"volume": {"resolution": "many"}}})");
    expect_bad(run(out, {"--config", config.string()}), {config.string(), "/fusion/volume/resolution"});
  }
  {
    SCOPED_TRACE("harmonic weights' options out of range");
    for (const char* bad : {R"({"skin": {"seed_scale": 2.0}})", R"({"skin": {"seed_trim": 0.5}})",
                            R"({"skin": {"depth_exponent": -1.0}})", R"({"skin": {"radius_falloff": -0.5}})",
                            R"({"skin": {"method": "heat"}})"}) {
      fs::path config = scratch("config-skin.json");
      write_text(config, bad);
      const std::string key = nlohmann::json::parse(bad)["skin"].begin().key();
      expect_bad(run(out, {"--config", config.string()}), {config.string(), "/skin/" + key});
    }
  }
  {
    SCOPED_TRACE("a cache path that is a file (a missing one is made: test_cli.cpp)");
    fs::path cache = scratch("cache-is-a-file");
    write_text(cache, "x");
    expect_bad(run(out, {"--cache", cache.string()}), {cache.string(), "cache path is not a directory"});
  }
  {
    SCOPED_TRACE("annotations missing a node");
    nlohmann::json a = nlohmann::json::parse(read_text(annotations_));
    ASSERT_TRUE(a["skeleton"]["nodes"].contains("l_elbow")) << a["skeleton"]["nodes"];
    a["skeleton"]["nodes"].erase("l_elbow");
    fs::path bad = scratch("annotations-missing-node.json");
    write_text(bad, a.dump(2));
    expect_bad(run(out, {}, scan_, bad), {bad.string(), "l_elbow"});
  }
  {
    SCOPED_TRACE("scan missing a frame file");
    fs::path scan = scratch("scan-missing-frame");
    copy_scan(scan_, scan);
    fs::path frame = depth_frame(scan, 3);
    fs::remove(frame);
    expect_bad(run(out, {}, scan), {frame.filename().string()});
  }
  {
    SCOPED_TRACE("pipeline with an unknown stage");
    fs::path pipeline = scratch("pipeline-unknown.json");
    write_text(pipeline, R"({"pipeline": "p", "stages": [{"id": "fuse", "stage": "fuse_tsfd", "inputs": ["scan"]}],
                             "outputs": {"tsdf_vdb": "fuse"}})");
    expect_bad(run(out, {"--pipeline", pipeline.string()}), {pipeline.string(), "/stages/0/stage", "fuse_tsfd"});
  }
  {
    SCOPED_TRACE("--out is a regular file");
    fs::path file = scratch("out-is-a-file");
    write_text(file, "not a folder");
    auto r = run(file);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_TRUE(contains(r.output, file.string())) << r.output;
    EXPECT_EQ(read_text(file), "not a folder");
  }
}

TEST_F(RunJob, AConfigPatchIsMergedBeforeTheOptionsAreCheckedAndNamesTheConfig) {
  // JobSpec::config_patch (skelseg annotate's previews): merged over the config file's
  // content before its options are resolved, so a value of the wrong kind in it is refused
  // as one in the file would be, naming the file; with no file, named "config". Checked
  // before any work: no output folder appears.
  const fs::path config = scratch("config-patched.json");
  write_text(config, R"({"format": "skelseg-config/1", "report": {"image_size": 320}})");
  skelseg::JobSpec spec;
  spec.scan = scan_;
  spec.annotations = annotations_;
  spec.out = scratch("out-patched");
  spec.config = config;
  spec.config_patch = {{"skin", {{"method", 3}}}};
  try {
    skelseg::run_job(spec);
    ADD_FAILURE() << "the patch's bad value was not refused";
  } catch (const skelseg::InputError& e) {
    EXPECT_EQ(e.file(), config.string());
    EXPECT_EQ(e.field(), "/skin/method");
  }
  spec.config.reset();
  try {
    skelseg::run_job(spec);
    ADD_FAILURE() << "the patch's bad value was not refused without a config file";
  } catch (const skelseg::InputError& e) {
    EXPECT_EQ(e.file(), "config");
    EXPECT_EQ(e.field(), "/skin/method");
  }
  EXPECT_FALSE(fs::exists(spec.out));
  // check_config_file: what run_job checks of a file before any work.
  write_text(config, R"({"format": "skelseg-config/1", "report": {"image_sise": 320}})");
  try {
    skelseg::check_config_file(config);
    ADD_FAILURE() << "an unknown key was not refused";
  } catch (const skelseg::InputError& e) {
    EXPECT_EQ(e.file(), config.string());
    EXPECT_EQ(e.field(), "/report/image_sise");
  }
  write_text(config, R"({"format": "skelseg-config/1", "report": {"image_size": 320}})");
  EXPECT_NO_THROW(skelseg::check_config_file(config));
}

TEST_F(RunJob, JsonLogLinesOnly) {
  fs::path out = scratch("out-json-log");
  fs::path err = scratch("json-log-stderr.txt");
  auto stderr_events = [&](const std::string& args) {
    run_shell("('" + skelseg_binary().string() + "' --log-format json " + args + " 2>'" + err.string() + "' >/dev/null)");
    std::vector<std::string> events;
    std::istringstream in(read_text(err));
    std::string line;
    while (std::getline(in, line)) {
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(line);
      } catch (const std::exception& e) {
        ADD_FAILURE() << "not a JSON line: '" << line << "'";
        continue;
      }
      EXPECT_TRUE(j.is_object()) << line;
      EXPECT_TRUE(j["event"].is_string()) << line;
      EXPECT_TRUE(j["level"].is_string()) << line;
      EXPECT_TRUE(j["msg"].is_string()) << line;
      if (j["event"].is_string()) events.push_back(j["event"]);
    }
    return events;
  };
  fs::path cache = make_cache("cache-json-log");
  const std::string ok = "run --scan '" + scan_.string() + "' --annotations '" + annotations_.string() + "' --out '" +
                         out.string() + "' --cache '" + cache.string() + "' --config '" + small_config_.string() + "'";
  auto events = stderr_events(ok);
  for (const char* e : {"job_started", "stage_finished", "job_finished"})
    EXPECT_NE(std::find(events.begin(), events.end(), e), events.end()) << e;
  // A corrupt cache entry's warning is a JSON line too.
  for (const auto& data : cache_objects(cache, ".data")) write_text(data, "garbage");
  events = stderr_events(ok);
  EXPECT_NE(std::find(events.begin(), events.end(), "job_finished"), events.end());
  // And a failure.
  events = stderr_events("run --scan '" + scan_.string() + "' --annotations /no/such.json --out '" + out.string() + "'");
  EXPECT_NE(std::find(events.begin(), events.end(), "bad_input"), events.end());
}

TEST_F(RunJob, OutputFolderIsReplacedWholeAndKeptOnFailure) {
  fs::path out = scratch("out-swap");
  write_text(out / "stale.txt", "from an older run");
  auto r = run(out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  EXPECT_TRUE(fs::exists(out / "report.json"));
  EXPECT_TRUE(swap_leftovers(out).empty()) << swap_leftovers(out).front();

  const auto names = file_names(out);
  const std::string report_bytes = read_text(out / "report.json"), vdb_bytes = read_text(vdb(out));
  fs::path config = scratch("config-bad-for-swap.json");
  write_text(config, config_with({{"max_weight", -1}}).dump());
  r = run(out, {"--config", config.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(file_names(out), names);
  EXPECT_EQ(read_text(out / "report.json"), report_bytes);
  EXPECT_TRUE(read_text(vdb(out)) == vdb_bytes);
  EXPECT_TRUE(swap_leftovers(out).empty()) << swap_leftovers(out).front();

  // "out/" (a trailing slash) names the same folder.
  r = run(out.string() + "/");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(swap_leftovers(out).empty()) << swap_leftovers(out).front();
  EXPECT_EQ(file_names(out), names);
}

TEST(DefaultConfig, FileEqualsPrintedDefaults) {
  auto r = run_shell("'" + skelseg_binary().string() + "' config 2>/dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json printed = nlohmann::json::parse(r.output);
  nlohmann::json file = nlohmann::json::parse(read_text(repo_dir() / "configs" / "default.json"));
  EXPECT_EQ(printed, file) << "configs/default.json is stale; regenerate it with `skelseg config`";
  EXPECT_EQ(printed["format"], "skelseg-config/1");
  EXPECT_TRUE(printed["fusion"].is_object());
}

TEST_F(RunJob, DefaultConfigFileMeansTheDefaults) {
  // Running with configs/default.json is the same job as running without a config: same key.
  fs::path cache = make_cache("cache-default-config");
  fs::path out = scratch("out-default-config");
  const std::vector<std::string> base = {"run", "--scan", scan_.string(), "--annotations", annotations_.string(),
                                         "--out", out.string(), "--cache", cache.string()};
  auto r = run_skelseg(base);  // no --config at all
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(fuse_record(out)["counts"]["resolution"], 128);
  std::vector<std::string> with_file = base;
  with_file.insert(with_file.end(), {"--config", (repo_dir() / "configs" / "default.json").string()});
  r = run_skelseg(with_file);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(fuse_record(out)["cache"], "hit") << fuse_record(out);
}
