// The farm: `skelseg farm slurm scans|dag` and `skelseg farm opencue`, and the partial
// runs (`run --until ... --item ...`) their steps are made of.
//
//  - the scripts' content without Slurm: the dependency chain, array sizes (one task per
//    bone, one per scan), the bone list, the partial-run command lines;
//  - the DAG's steps run by hand (bash, the per-bone tasks all at once on one cache)
//    give the same outputs as one local run: same report sections, identical .glb/.fbx;
//  - a real single-node Slurm (Debian's slurm-wlm + munge, started here with their own
//    config, state and munge socket, stopped by pid) runs both kinds with the same result;
//    skipped, with the reason, when Slurm is not installed or does not come up;
//  - the OpenCue job spec parses as XML with a layer per step and a frame per bone;
//  - two processes storing one cache key at once both succeed and the entry reads back.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

#include "skelseg/pipeline/cache.h"
#include "skelseg/synth/synth_scan.h"
#include "support/testing.h"

namespace fs = std::filesystem;
using namespace skelseg;
using namespace skelseg::testing;

namespace {

std::string sq(const fs::path& p) { return "'" + p.string() + "'"; }

// Lines of `text` that match `pattern`.
std::vector<std::string> lines_matching(const std::string& text, const std::string& pattern) {
  std::vector<std::string> out;
  std::regex re(pattern);
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, re)) out.push_back(line);
  return out;
}

// The number of words in a one-line bash array "NAME=(a 'b c' ...)" (quotes honoured by bash).
int bash_array_size(const fs::path& script, const std::string& name) {
  std::string line = lines_matching(read_text(script), "^" + name + "=\\(").at(0);
  const fs::path probe = script.string() + ".count.sh";
  write_text(probe, line + "\necho ${#" + name + "[@]}\n");
  auto r = run_shell("bash " + sq(probe));
  fs::remove(probe);
  return std::stoi(r.output);
}

class Farm : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<ScratchDir>("farm");
    SynthOptions o;
    o.cameras = 24;
    o.rings = 2;
    o.width = 160;
    o.height = 120;
    SynthResult r = synth_scan(o, dir_->path() / "scans" / "bear");
    scan_ = r.scan_dir;
    annotations_ = r.annotations;
    nlohmann::json scan_json = nlohmann::json::parse(read_text(scan_ / "scan.json"));
    name_ = scan_json["name"].get<std::string>();
    // 64^3 instead of the paper's 128^3 keeps every run here well under a second.
    nlohmann::json config = {{"fusion",
                              {{"volume",
                                {{"use_scan_hint", false},
                                 {"origin", scan_json["volume"]["origin"]},
                                 {"size_m", scan_json["volume"]["size"]},
                                 {"resolution", 64}}}}}};
    config_ = dir_->path() / "small.json";
    write_text(config_, config.dump(2));
    local_ = dir_->path() / "local";
    CommandResult run = run_skelseg({"run", "--scan", scan_.string(), "--annotations", annotations_.string(),
                                     "--out", local_.string(), "--config", config_.string()});
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const nlohmann::json local_report = report(local_);  // kept: the loop reads into it
    for (const auto& s : local_report["stages"])
      if (s["name"] == "distance") bones_.push_back(s["item"].get<std::string>());
    ASSERT_GE(bones_.size(), 5u);
  }
  static void TearDownTestSuite() { dir_.reset(); }

  static fs::path scratch(const std::string& child) { return dir_->path() / child; }
  static nlohmann::json report(const fs::path& out) { return nlohmann::json::parse(read_text(out / "report.json")); }
  static fs::path make_dir(const std::string& child) {
    fs::create_directories(scratch(child));
    return scratch(child);
  }

  // `skelseg farm slurm dag` for the suite's scan; returns the farm folder.
  static fs::path write_dag(const std::string& name, const fs::path& cache, const fs::path& out,
                            std::vector<std::string> extra = {}) {
    fs::path farm = scratch(name);
    std::vector<std::string> args = {"farm", "slurm", "dag", "--scan", scan_.string(), "--annotations",
                                     annotations_.string(), "--out", out.string(), "--cache", cache.string(),
                                     "--config", config_.string(), "--farm-dir", farm.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    CommandResult r = run_skelseg(args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find((farm / "submit.sh").string()), std::string::npos) << r.output;
    return farm;
  }

  // The outputs that must not depend on how the job was spread: report sections, model files.
  static void expect_same_outputs(const fs::path& out) {
    ASSERT_TRUE(fs::exists(out / "report.json")) << out;
    nlohmann::json a = report(local_), b = report(out);
    for (const char* section : {"segmentation", "mesh", "cleanup", "nodes", "ground", "world_to_model"})
      EXPECT_EQ(a[section], b[section]) << section << " differs in " << out;
    for (const std::string ext : {".glb", ".fbx"})
      EXPECT_TRUE(read_text(local_ / (name_ + ext)) == read_text(out / (name_ + ext))) << name_ + ext << " differs in " << out;
  }

  static std::unique_ptr<ScratchDir> dir_;
  static fs::path scan_, annotations_, config_, local_;
  static std::string name_;
  static std::vector<std::string> bones_;
};

std::unique_ptr<ScratchDir> Farm::dir_;
fs::path Farm::scan_, Farm::annotations_, Farm::config_, Farm::local_;
std::string Farm::name_;
std::vector<std::string> Farm::bones_;

TEST_F(Farm, DagScriptsChainThreeStepsWithOneTaskPerBone) {
  fs::path cache = make_dir("cache-content");
  fs::path farm = write_dag("farm-content", cache, scratch("out-content"), {"--cpus-per-task", "2", "--partition", "debug", "--time", "00:10:00"});
  const std::string n = std::to_string(bones_.size());
  EXPECT_TRUE(fs::is_directory(farm / "logs"));

  const std::string prepare = read_text(farm / "1-prepare.sbatch");
  EXPECT_EQ(lines_matching(prepare, "^#SBATCH --array").size(), 0u);
  EXPECT_EQ(lines_matching(prepare, "^#SBATCH --cpus-per-task=2$").size(), 1u);
  EXPECT_EQ(lines_matching(prepare, "^#SBATCH --partition=debug$").size(), 1u);
  EXPECT_EQ(lines_matching(prepare, "^#SBATCH --time=00:10:00$").size(), 1u);
  EXPECT_EQ(lines_matching(prepare, " run .*--cache " + cache.string() + " .*--until index,radii$").size(), 1u) << prepare;
  EXPECT_EQ(prepare.find(" --out "), std::string::npos);

  const std::string distance = read_text(farm / "2-distance.sbatch");
  EXPECT_EQ(lines_matching(distance, "^#SBATCH --array=1-" + n + "$").size(), 1u) << distance;
  EXPECT_EQ(bash_array_size(farm / "2-distance.sbatch", "BONES"), static_cast<int>(bones_.size()));
  for (const std::string& bone : bones_) EXPECT_NE(distance.find("'" + bone + "'"), std::string::npos) << bone;
  EXPECT_EQ(lines_matching(distance, "--until distance --item \"\\$bone\"$").size(), 1u) << distance;

  const std::string finish = read_text(farm / "3-finish.sbatch");
  EXPECT_EQ(lines_matching(finish, " run .*--cache .*--out " + scratch("out-content").string() + "$").size(), 1u) << finish;
  EXPECT_EQ(finish.find("--until"), std::string::npos);

  // submit.sh: prepare, then distance after it, then finish after distance, in that order.
  const std::string submit = read_text(farm / "submit.sh");
  auto sb = lines_matching(submit, "sbatch\" --parsable");
  ASSERT_EQ(sb.size(), 3u) << submit;
  EXPECT_NE(sb[0].find("1-prepare.sbatch"), std::string::npos);
  EXPECT_EQ(sb[0].find("--dependency"), std::string::npos);
  EXPECT_NE(sb[1].find("--dependency=afterok:$prepare"), std::string::npos) << sb[1];
  EXPECT_NE(sb[1].find("2-distance.sbatch"), std::string::npos);
  EXPECT_NE(sb[2].find("--dependency=afterok:$distance"), std::string::npos) << sb[2];
  EXPECT_NE(sb[2].find("3-finish.sbatch"), std::string::npos);
  EXPECT_EQ(fs::status(farm / "submit.sh").permissions() & fs::perms::owner_exec, fs::perms::owner_exec);

  // Every script is valid bash.
  for (const char* f : {"1-prepare.sbatch", "2-distance.sbatch", "3-finish.sbatch", "submit.sh"}) {
    auto r = run_shell("bash -n " + sq(farm / f));
    EXPECT_EQ(r.exit_code, 0) << f << ": " << r.output;
  }
  // A DAG without a cache cannot share its steps.
  auto r = run_skelseg({"farm", "slurm", "dag", "--scan", scan_.string(), "--annotations", annotations_.string(),
                        "--out", scratch("x").string(), "--cache", scratch("no-such-cache").string(), "--farm-dir",
                        scratch("farm-x").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no-such-cache"), std::string::npos) << r.output;
}

TEST_F(Farm, ScanArrayHasOneTaskPerScan) {
  // A folder of scans: every subfolder holding scan.json and annotations.json, in name order.
  fs::path scans = scratch("scan-folder");
  for (const char* s : {"b_dog", "a_bear", "c_cat"}) {
    write_text(scans / s / "scan.json", "{}");
    write_text(scans / s / "annotations.json", "{}");
  }
  write_text(scans / "not_a_scan" / "scan.json", "{}");  // no annotations: not a job
  fs::path farm = scratch("farm-folder");
  auto r = run_skelseg({"farm", "slurm", "scans", "--scans", scans.string(), "--out-root", scratch("outs").string(),
                        "--farm-dir", farm.string(), "--config", config_.string(), "--max-parallel", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string script = read_text(farm / "scans.sbatch");
  EXPECT_EQ(lines_matching(script, "^#SBATCH --array=1-3%2$").size(), 1u) << script;
  EXPECT_EQ(bash_array_size(farm / "scans.sbatch", "SCANS"), 3);
  EXPECT_EQ(bash_array_size(farm / "scans.sbatch", "OUTS"), 3);
  EXPECT_EQ(lines_matching(script, "^SCANS=\\(" + (scans / "a_bear").string() + " " + (scans / "b_dog").string()).size(), 1u)
      << script;
  EXPECT_EQ(lines_matching(script, "^OUTS=\\(" + (scratch("outs") / "a_bear").string()).size(), 1u) << script;
  EXPECT_EQ(lines_matching(script, "^CONFIGS=\\(" + config_.string() + " ").size(), 1u) << script;
  EXPECT_EQ(run_shell("bash -n " + sq(farm / "scans.sbatch")).exit_code, 0);
  for (const char* task : {"0", "4", "x"})  // tasks are 1..3
    EXPECT_EQ(run_shell("SLURM_ARRAY_TASK_ID=" + std::string(task) + " bash " + sq(farm / "scans.sbatch")).exit_code, 2) << task;

  // A manifest: paths relative to it; a typo in a field is an error naming it.
  fs::path manifest = scratch("manifests") / "jobs.json";
  write_text(manifest, R"([{"scan": "../scans/bear", "annotations": "../scans/bear/annotations.json", "out": "o1"},
                          {"scan": "../scans/bear", "annotations": "../scans/bear/annotations.json", "out": "o2",
                           "config": "../small.json"}])");
  r = run_skelseg({"farm", "slurm", "scans", "--manifest", manifest.string(), "--farm-dir", scratch("farm-m").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string m = read_text(scratch("farm-m") / "scans.sbatch");
  EXPECT_EQ(lines_matching(m, "^#SBATCH --array=1-2$").size(), 1u) << m;
  EXPECT_EQ(lines_matching(m, "^OUTS=\\(" + (scratch("manifests") / "o1").string() + " ").size(), 1u) << m;
  EXPECT_EQ(lines_matching(m, "^CONFIGS=\\('' " + config_.string() + "\\)$").size(), 1u) << m;

  write_text(manifest, R"([{"scan": "s", "annotation": "a.json", "out": "o"}])");
  r = run_skelseg({"farm", "slurm", "scans", "--manifest", manifest.string(), "--farm-dir", scratch("farm-m2").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("jobs.json:/0/annotation: unknown field"), std::string::npos) << r.output;
  write_text(manifest, R"([{"scan": "s", "annotations": "a.json", "out": "o"}, {"scan": "t", "annotations": "a.json", "out": "./o"}])");
  r = run_skelseg({"farm", "slurm", "scans", "--manifest", manifest.string(), "--farm-dir", scratch("farm-m2").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("jobs.json:/1/out"), std::string::npos) << r.output;
}

TEST_F(Farm, PartialRunsNeedACacheAndKnownNames) {
  fs::path cache = make_dir("cache-partial");
  const std::vector<std::string> base = {"run", "--scan", scan_.string(), "--annotations", annotations_.string(),
                                         "--config", config_.string()};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return run_skelseg(a);
  };
  auto r = with({"--until", "clean"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("needs --cache"), std::string::npos) << r.output;
  r = with({"--until", "clean", "--cache", cache.string(), "--out", scratch("o").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = with({"--until", "cleen", "--cache", cache.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no stage id 'cleen'"), std::string::npos) << r.output;
  r = with({"--until", "distance", "--item", "head->tail", "--cache", cache.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("no item 'head->tail'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(bones_[0]), std::string::npos) << r.output;  // the message lists the bones
  r = with({"--until", "clean", "--item", bones_[0], "--cache", cache.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = with({"--item", bones_[0], "--out", scratch("o").string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // One bone: its upstream and that bone's field only, the report on stdout.
  {
    std::string cmd = "(" + sq(skelseg_binary());
    for (const auto& a : base) cmd += " " + sq(a);
    cmd += " --cache " + sq(cache) + " --until distance --item " + sq(bones_[1]) + " 2>/dev/null)";
    r = run_shell(cmd);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    nlohmann::json partial = nlohmann::json::parse(r.output);
    std::vector<std::string> ran;
    for (const auto& s : partial["stages"])
      ran.push_back(s["name"].get<std::string>() + (s["item"].is_null() ? "" : "[" + s["item"].get<std::string>() + "]"));
    EXPECT_EQ(ran, (std::vector<std::string>{"ground", "skeleton", "frame", "fuse", "clean", "index", "radii",
                                             "distance[" + bones_[1] + "]"}));
  }
  r = with({});  // a whole run still needs --out
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(scratch("o")));
}

// What runs a farm step: the script, by bash, with the array task's number.
CommandResult run_step(const fs::path& script, const std::string& task = "") {
  return run_shell((task.empty() ? std::string() : "SLURM_ARRAY_TASK_ID=" + task + " ") + "bash " + sq(script));
}

TEST_F(Farm, DagStepsByHandEqualALocalRun) {
  fs::path cache = make_dir("cache-by-hand");
  fs::path out = scratch("out-by-hand");
  fs::path farm = write_dag("farm-by-hand", cache, out);
  auto r = run_step(farm / "1-prepare.sbatch");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out));  // a partial run writes no outputs
  // Every bone's task at once, all on the one cache (each also re-reads the upstream entries).
  std::string all = "fail=0; ";
  for (size_t k = 1; k <= bones_.size(); ++k)
    all += "SLURM_ARRAY_TASK_ID=" + std::to_string(k) + " bash " + sq(farm / "2-distance.sbatch") + " > " +
           sq(farm / "logs" / ("bone-" + std::to_string(k) + ".log")) + " 2>&1 & ";
  all += "for p in $(jobs -p); do wait $p || fail=1; done; exit $fail";
  write_text(farm / "all-bones.sh", all);
  r = run_shell("bash " + sq(farm / "all-bones.sh"));
  ASSERT_EQ(r.exit_code, 0) << r.output << read_text(farm / "logs" / "bone-1.log");
  EXPECT_EQ(run_step(farm / "2-distance.sbatch", std::to_string(bones_.size() + 1)).exit_code, 2);  // no such bone
  r = run_step(farm / "3-finish.sbatch");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_outputs(out);
  // The last step computed only what follows the per-bone stage: the rest came from the cache.
  const nlohmann::json finished = report(out);
  for (const auto& s : finished["stages"]) {
    const std::string stage = s["name"];
    const bool upstream = stage == "ground" || stage == "skeleton" || stage == "frame" || stage == "fuse" ||
                          stage == "clean" || stage == "index" || stage == "radii" || stage == "distance";
    EXPECT_EQ(s["cache"], upstream ? "hit" : "miss") << s.dump();
  }
}

TEST_F(Farm, OpenCueSpecHasALayerPerStepAndAFramePerBone) {
  fs::path cache = make_dir("cache-cue");
  fs::path farm = scratch("farm-cue");
  auto r = run_skelseg({"farm", "opencue", "--scan", scan_.string(), "--annotations", annotations_.string(), "--out",
                        scratch("out-cue").string(), "--cache", cache.string(), "--config", config_.string(),
                        "--farm-dir", farm.string(), "--show", "plush", "--cores", "2"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find((farm / "opencue-job.xml").string()), std::string::npos) << r.output;
  // Python's XML parser as the judge: well-formed, the DTD's element order, the counts.
  const std::string check = R"PY(
import sys, xml.etree.ElementTree as ET
spec = ET.parse(sys.argv[1]).getroot()
assert spec.tag == 'spec', spec.tag
print('head', [c.tag for c in spec])
job = spec.find('job')
print('job', job.get('name'), [c.tag for c in job])
for layer in job.find('layers'):
    print('layer', layer.get('name'), layer.get('type'), layer.find('range').text, layer.find('chunk').text,
          layer.find('cores').text, '|' + layer.find('cmd').text)
for d in spec.find('depends'):
    print('depend', d.get('type'), d.find('deplayer').text, d.find('onlayer').text, d.find('depjob').text == job.get('name'))
)PY";
  write_text(scratch("check_cue.py"), check);
  r = run_shell("/usr/bin/python3 " + sq(scratch("check_cue.py")) + " " + sq(farm / "opencue-job.xml"));
  ASSERT_EQ(r.exit_code, 0) << r.output << read_text(farm / "opencue-job.xml");
  const std::string n = std::to_string(bones_.size());
  EXPECT_NE(r.output.find("head ['facility', 'show', 'shot', 'user', 'job', 'depends']"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("job skelseg-bear ['paused', 'maxretries', 'autoeat', 'layers']"), std::string::npos) << r.output;
  auto layers = lines_matching(r.output, "^layer ");
  ASSERT_EQ(layers.size(), 3u) << r.output;
  EXPECT_EQ(layers[0].rfind("layer prepare Render 1 1 2 |", 0), 0u) << layers[0];
  EXPECT_NE(layers[0].find("--until index,radii"), std::string::npos) << layers[0];
  EXPECT_EQ(layers[1].rfind("layer distance Render 1-" + n + " 1 2 |/bin/bash " + (farm / "bone-task.sh").string() + " #IFRAME#", 0), 0u)
      << layers[1];
  EXPECT_EQ(layers[2].rfind("layer finish Render 1 1 2 |", 0), 0u) << layers[2];
  EXPECT_NE(layers[2].find("--out " + scratch("out-cue").string()), std::string::npos) << layers[2];
  EXPECT_EQ(lines_matching(r.output, "^depend LAYER_ON_LAYER distance prepare True$").size(), 1u) << r.output;
  EXPECT_EQ(lines_matching(r.output, "^depend LAYER_ON_LAYER finish distance True$").size(), 1u) << r.output;
  EXPECT_EQ(bash_array_size(farm / "bone-task.sh", "BONES"), static_cast<int>(bones_.size()));
  EXPECT_EQ(run_shell("bash -n " + sq(farm / "bone-task.sh")).exit_code, 0);
  EXPECT_EQ(run_shell("bash " + sq(farm / "bone-task.sh") + " 0").exit_code, 2);  // frames are 1-based
}

// ---------------------------------------------------------------------------------------
// A real single-node Slurm.

std::string find_program(const std::string& name) {
  for (const char* dir : {"/usr/sbin", "/usr/bin", "/sbin", "/bin", "/usr/local/sbin", "/usr/local/bin"})
    if (::access((std::string(dir) + "/" + name).c_str(), X_OK) == 0) return std::string(dir) + "/" + name;
  return "";
}

int free_port() {
  int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  int port = -1;
  if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) == 0)
    port = ntohs(a.sin_port);
  ::close(s);
  return port;
}

// munged, slurmctld -D and slurmd -D in a folder of their own; stopped by pid on destruction.
class LocalSlurm {
 public:
  explicit LocalSlurm(fs::path dir) : dir_(std::move(dir)) {}
  ~LocalSlurm() { stop(); }

  // "" once the node is idle; otherwise why Slurm could not be started.
  std::string start() {
    const std::string munged = find_program("munged"), ctld = find_program("slurmctld"), slurmd = find_program("slurmd");
    for (const auto& [name, path] : {std::pair{"munged", munged}, {"slurmctld", ctld}, {"slurmd", slurmd},
                                     {"sbatch", find_program("sbatch")}, {"scontrol", find_program("scontrol")}})
      if (path.empty()) return std::string(name) + " is not installed (Debian: slurm-wlm, munge; scripts/install_deps.sh)";
    // A unix socket path must stay under 108 bytes: the munge folder lives in /tmp.
    char munge_template[] = "/tmp/skelseg-munge-XXXXXX";
    if (!::mkdtemp(munge_template)) return "cannot make a munge folder";
    munge_dir_ = munge_template;
    const fs::path socket = munge_dir_ / "socket";
    {
      std::string key(1024, '\0');
      std::random_device rd;
      for (char& c : key) c = static_cast<char>(rd());
      write_text(munge_dir_ / "munge.key", key);
      fs::permissions(munge_dir_ / "munge.key", fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::replace);
    }
    pids_.push_back(spawn({munged, "-F", "-f", "--socket=" + socket.string(), "--key-file=" + (munge_dir_ / "munge.key").string(),
                           "--log-file=" + (dir_ / "munged.log").string(), "--pid-file=" + (munge_dir_ / "munged.pid").string(),
                           "--seed-file=" + (munge_dir_ / "munged.seed").string()},
                          dir_ / "munged.out"));
    if (!wait_until([&] { return fs::exists(socket); }, 10)) return "munged did not start: " + tail(dir_ / "munged.out");

    std::string user = run_shell("id -un").output;
    user = user.substr(0, user.find('\n'));
    fs::create_directories(dir_ / "state");
    fs::create_directories(dir_ / "spool");
    conf_ = dir_ / "slurm.conf";
    const int ctld_port = free_port(), d_port = free_port();
    std::ostringstream c;
    c << "ClusterName=skelsegtest\nSlurmctldHost=localhost\n"
      << "SlurmctldPort=" << ctld_port << "\nSlurmdPort=" << d_port << "\n"
      << "SlurmUser=" << user << "\nSlurmdUser=" << user << "\n"
      << "AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket=" << socket.string() << "\n"
      << "StateSaveLocation=" << (dir_ / "state").string() << "\nSlurmdSpoolDir=" << (dir_ / "spool").string() << "\n"
      << "SlurmctldPidFile=" << (dir_ / "slurmctld.pid").string() << "\nSlurmdPidFile=" << (dir_ / "slurmd.pid").string() << "\n"
      << "SlurmctldLogFile=" << (dir_ / "slurmctld.log").string() << "\nSlurmdLogFile=" << (dir_ / "slurmd.log").string() << "\n"
      << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\nJobAcctGatherType=jobacct_gather/none\n"
      << "AccountingStorageType=accounting_storage/none\nJobCompType=jobcomp/none\nMpiDefault=none\n"
      << "SelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\nReturnToService=2\n"
      << "SlurmdParameters=config_overrides\n"
      // Start ready array tasks at once rather than on the default 3 s batch cadence.
      << "SchedulerParameters=batch_sched_delay=0,sched_min_interval=0\n"
      << "NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN\n"
      << "PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP\n";
    write_text(conf_, c.str());
    pids_.push_back(spawn({ctld, "-D", "-f", conf_.string()}, dir_ / "slurmctld.out"));
    pids_.push_back(spawn({slurmd, "-D", "-N", "localhost", "-f", conf_.string()}, dir_ / "slurmd.out"));
    std::string state;
    if (!wait_until([&] { return (state = run_shell(env() + "sinfo -h -o %T").output) == "idle\n"; }, 30))
      return "the node did not become idle (sinfo: " + state + "); slurmctld: " + tail(dir_ / "slurmctld.log") +
             " slurmd: " + tail(dir_ / "slurmd.log") + tail(dir_ / "slurmd.out");
    return "";
  }

  // Prefix for client commands.
  std::string env() const { return "SLURM_CONF=" + sq(conf_) + " "; }

  // Waits until every job (or array task) of `id` is in a final state; returns the states.
  std::vector<std::string> wait_for(const std::string& id, double seconds) {
    std::vector<std::string> states;
    auto final_state = [](const std::string& s) {
      return s == "COMPLETED" || s == "FAILED" || s == "CANCELLED" || s == "TIMEOUT" || s == "NODE_FAIL" ||
             s == "OUT_OF_MEMORY" || s == "BOOT_FAIL" || s == "DEADLINE" || s == "PREEMPTED";
    };
    wait_until(
        [&] {
          states.clear();
          std::string out = run_shell(env() + "scontrol -o show job " + id).output;
          std::smatch m;
          std::regex re("JobState=([A-Z_]+)");
          for (auto it = std::sregex_iterator(out.begin(), out.end(), re); it != std::sregex_iterator(); ++it)
            states.push_back((*it)[1]);
          if (states.empty()) return false;
          for (const auto& s : states)
            if (!final_state(s)) return false;
          return true;
        },
        seconds);
    return states;
  }

  void stop() {
    // slurmd, slurmctld, then munged: the reverse of their start.
    for (auto it = pids_.rbegin(); it != pids_.rend(); ++it) {
      ::kill(*it, SIGTERM);
      bool gone = wait_until([&] { return ::waitpid(*it, nullptr, WNOHANG) == *it; }, 10);
      if (!gone) {
        ::kill(*it, SIGKILL);
        ::waitpid(*it, nullptr, 0);
      }
    }
    pids_.clear();
    if (!munge_dir_.empty()) {
      std::error_code ec;
      fs::remove_all(munge_dir_, ec);
      munge_dir_.clear();
    }
  }

  const fs::path& dir() const { return dir_; }

 private:
  static bool wait_until(const std::function<bool()>& ready, double seconds) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (ready()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return ready();
  }
  static std::string tail(const fs::path& log) {
    std::error_code ec;
    if (!fs::exists(log, ec)) return "(no " + log.filename().string() + ")";
    std::string t = read_text(log);
    return t.size() > 1500 ? t.substr(t.size() - 1500) : t;
  }
  static pid_t spawn(const std::vector<std::string>& argv, const fs::path& log) {
    // Everything the child needs is made before fork: after it, only async-signal-safe calls.
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    pid_t pid = ::fork();
    if (pid == 0) {
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    if (fd >= 0) ::close(fd);
    return pid;
  }

  fs::path dir_, munge_dir_, conf_;
  std::vector<pid_t> pids_;
};

TEST_F(Farm, RealSlurmRunsTheDagAndTheScanArray) {
  LocalSlurm slurm(make_dir("slurm"));
  const std::string why = slurm.start();
  if (!why.empty()) GTEST_SKIP() << "Slurm could not be started here: " << why;

  // (b) the DAG, on its own cache.
  fs::path cache = make_dir("cache-slurm");
  fs::path dag_out = scratch("out-slurm-dag");
  fs::path farm = write_dag("farm-slurm-dag", cache, dag_out);
  auto r = run_shell("(" + slurm.env() + "bash " + sq(farm / "submit.sh") + " 2>/dev/null)");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string finish_id = r.output.substr(0, r.output.find('\n'));

  // (a) an array of two jobs (the same scan to two folders), without a cache.
  fs::path manifest = scratch("slurm-jobs.json");
  write_text(manifest, nlohmann::json::array({{{"scan", scan_.string()}, {"annotations", annotations_.string()},
                                               {"out", scratch("out-slurm-a").string()}},
                                              {{"scan", scan_.string()}, {"annotations", annotations_.string()},
                                               {"out", scratch("out-slurm-b").string()}}})
                           .dump());
  r = run_skelseg({"farm", "slurm", "scans", "--manifest", manifest.string(), "--config", config_.string(),
                   "--farm-dir", scratch("farm-slurm-scans").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_shell("(" + slurm.env() + "bash " + sq(scratch("farm-slurm-scans") / "submit.sh") + " 2>/dev/null)");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string array_id = r.output.substr(0, r.output.find('\n'));

  auto logs = [&](const fs::path& farm_dir) {
    std::string all;
    for (const auto& e : fs::directory_iterator(farm_dir / "logs")) all += e.path().filename().string() + ":\n" + read_text(e.path()) + "\n";
    return all;
  };
  std::vector<std::string> finish = slurm.wait_for(finish_id, 180);
  EXPECT_EQ(finish, std::vector<std::string>{"COMPLETED"}) << logs(farm);
  std::vector<std::string> array = slurm.wait_for(array_id, 180);
  EXPECT_EQ(array, (std::vector<std::string>{"COMPLETED", "COMPLETED"})) << logs(scratch("farm-slurm-scans"));
  // One log per step, one per bone task.
  EXPECT_EQ(lines_matching(run_shell("ls " + sq(farm / "logs")).output, "-distance-").size(), bones_.size());

  expect_same_outputs(dag_out);
  expect_same_outputs(scratch("out-slurm-a"));
  expect_same_outputs(scratch("out-slurm-b"));
  const nlohmann::json dag_report = report(dag_out);
  for (const auto& s : dag_report["stages"])
    if (s["name"] == "distance" || s["name"] == "fuse") {
      EXPECT_EQ(s["cache"], "hit") << s.dump();
    }
}

// ---------------------------------------------------------------------------------------

TEST(CacheConcurrentWriters, TwoProcessesStoringOneKeyBothSucceed) {
  ScratchDir dir("cache-writers");
  StageCache cache(dir.path());
  CacheEntry entry;
  entry.type = "blob";
  entry.output_digest = "d";
  entry.stage = "s";
  entry.data = std::string(1 << 20, 'x');  // big enough that the writes overlap
  const std::string key = "0123456789abcdef0123456789abcdef";
  std::vector<pid_t> children;
  for (int p = 0; p < 2; ++p) {
    pid_t pid = ::fork();
    if (pid == 0) {
      bool ok = true;
      for (int i = 0; i < 20; ++i) {
        ok = cache.store(key, entry) && ok;
        ok = cache.load(key).status == CacheLookup::Status::hit && ok;  // never a torn entry
      }
      ::_exit(ok ? 0 : 1);
    }
    children.push_back(pid);
  }
  for (pid_t pid : children) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "a writer failed";
  }
  CacheLookup found = cache.load(key);
  ASSERT_EQ(found.status, CacheLookup::Status::hit) << found.problem;
  EXPECT_TRUE(found.entry.data == entry.data);
  EXPECT_TRUE(fs::is_empty(dir.path() / "tmp"));  // no temp file left behind
}

}  // namespace
