// `skelseg annotate`'s HTTP API (issue 25 items 1-4), in process on a small synthetic scan:
// the page and its files are served; the scan summary; frames and thumbnails as JPEG;
// a node triangulated from the generator's clicks lands on the generator's node and its
// projections fall on those clicks; the ground fit is the generator's plane; a save of the
// generator's annotations writes the same document, atomically, and a bad one is refused
// with the file and the field named, leaving the file as it was; a live run gives the
// report and a radius edit recomputes only what the radius touches; and bad requests
// (path escapes, huge bodies, bad JSON, wrong types and methods, no length, a foreign
// Host, a POST that is not JSON) get 4xx with
// a message, never a crash. Startup refusals: a non-loopback --listen, a broken
// annotations file to resume.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "skelseg/annotate/run_annotate_server.h"
#include "skelseg/core/error.h"
#include "skelseg/io/read_annotations.h"
#include "skelseg/io/read_scan.h"
#include "skelseg/skeleton/triangulate_node.h"
#include "support/annotate_server_thread.h"
#include "support/http_client.h"
#include "support/small_synth_scan.h"
#include "support/testing.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using skelseg::testing::read_text;
using skelseg::testing::ScratchDir;

// The shared client's answer, with its body as JSON.
struct Answer : skelseg::testing::HttpAnswer {
  json json_body() const { return json::parse(body, nullptr, false); }
};

Answer send_raw(int port, const std::string& raw) { return {skelseg::testing::http_send(port, raw)}; }

Answer request(int port, const std::string& method, const std::string& path, const std::string& body = "") {
  return {skelseg::testing::http_request(port, method, path, body)};
}

using Server = skelseg::testing::AnnotateServerThread;

struct Fixture {
  ScratchDir dir{"annotate-server"};
  skelseg::SynthResult synth;
  json generated;  // the generator's annotations
  skelseg::AnnotateServerOptions options;
  Fixture() {
    synth = skelseg::testing::small_synth_scan(dir / "scan");
    generated = json::parse(read_text(synth.annotations));
    fs::remove(synth.annotations);  // a new annotation session
    options.settings.scan = synth.scan_dir;
    options.settings.out = dir / "live";
    options.settings.cache = dir / "cache" / "created";  // a cache folder that does not exist yet
  }
};

TEST(AnnotateServer, ServesThePageTheScanAndItsFrames) {
  Fixture f;
  Server server(f.options);
  const Answer page = request(server.port(), "GET", "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  EXPECT_NE(page.body.find("/annotate.js"), std::string::npos);
  EXPECT_EQ(request(server.port(), "GET", "/annotate.js").content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(request(server.port(), "GET", "/annotate.css").status, 200);
  const json scan = request(server.port(), "GET", "/api/scan").json_body();
  const skelseg::Scan s = skelseg::read_scan(f.synth.scan_dir);
  EXPECT_EQ(scan["frames"], s.frames.size());
  EXPECT_EQ(scan["color"]["width"], s.color_intrinsics.width);
  EXPECT_TRUE(scan["annotations"].is_null());
  EXPECT_EQ(scan["templates"]["humanoid"].size(), 18u);
  EXPECT_EQ(scan["templates"]["quadruped"].size(), 20u);
  const Answer frame = request(server.port(), "GET", "/api/frame/3");
  EXPECT_EQ(frame.status, 200);
  EXPECT_EQ(frame.content_type, "image/jpeg");
  EXPECT_EQ(frame.body.substr(0, 2), "\xFF\xD8");
  const Answer again = request(server.port(), "GET", "/api/frame/3");
  EXPECT_EQ(again.body, frame.body);  // cached: the same bytes
  EXPECT_EQ(request(server.port(), "GET", "/api/thumb/0").status, 200);
  EXPECT_EQ(request(server.port(), "GET", "/api/frame/" + std::to_string(s.frames.size())).status, 404);
  EXPECT_TRUE(fs::is_directory(f.dir / "cache" / "created"));
}

TEST(AnnotateServer, NodesAndGroundAreSolvedAsTheRunSolvesThem) {
  Fixture f;
  Server server(f.options);
  const json truth = json::parse(read_text(f.synth.truth));
  const json& node = f.generated["skeleton"]["nodes"]["l_elbow"];
  const Answer a = request(server.port(), "POST", "/api/node", json{{"clicks", node["clicks"]}}.dump());
  ASSERT_EQ(a.status, 200) << a.body;
  const json r = a.json_body();
  // The same position as the pipeline's own triangulation of the same clicks.
  const fs::path copy = f.dir / "generated.json";
  std::ofstream(copy) << f.generated.dump();
  const skelseg::Annotations annotations = skelseg::read_annotations(copy);
  const skelseg::Scan scan = skelseg::read_scan(f.synth.scan_dir);
  const skelseg::TriangulatedNode want =
      skelseg::triangulate_node(annotations.nodes[size_t(annotations.tree.index_of("l_elbow"))], scan);
  const Eigen::Vector3d got(r["position"][0].get<double>(), r["position"][1].get<double>(), r["position"][2].get<double>());
  EXPECT_LT((got - want.position).norm(), 1e-9);
  Eigen::Vector3d truth_node = Eigen::Vector3d::Zero();
  for (const auto& n : truth["nodes"])
    if (n["name"] == "l_elbow")
      truth_node = Eigen::Vector3d(n["position_world"][0].get<double>(), n["position_world"][1].get<double>(),
                                   n["position_world"][2].get<double>());
  EXPECT_LT((got - truth_node).norm(), 0.02);  // near the generator's node (its clicks carry noise; 160x120 px)
  ASSERT_EQ(r["reprojection_px"].size(), node["clicks"].size());
  for (size_t i = 0; i < node["clicks"].size(); ++i) {
    const json& c = node["clicks"][i];
    const json& at = r["frames"][c["frame"].get<size_t>()];
    ASSERT_TRUE(at.is_object());
    const double dx = at["pixel"][0].get<double>() - c["pixel"][0].get<double>(),
                 dy = at["pixel"][1].get<double>() - c["pixel"][1].get<double>();
    EXPECT_NEAR(std::hypot(dx, dy), r["reprojection_px"][i].get<double>(), 1e-6);
    EXPECT_GT(at["px_per_m"].get<double>(), 100);
  }
  EXPECT_TRUE(r["flagged"].empty());
  // A click in a frame that shows another place is flagged, with its error.
  json bad = node["clicks"];
  bad.push_back({{"frame", 5}, {"pixel", {10.0, 10.0}}});
  const json flagged = request(server.port(), "POST", "/api/node", json{{"clicks", bad}}.dump()).json_body();
  EXPECT_FALSE(flagged["flagged"].empty()) << flagged.dump();

  const Answer g = request(server.port(), "POST", "/api/ground", json{{"clicks", f.generated["ground"]["clicks"]}}.dump());
  ASSERT_EQ(g.status, 200) << g.body;
  const json plane = g.json_body()["plane"], want_plane = truth["ground_plane_world"];
  double dot = 0;
  for (int k = 0; k < 3; ++k) dot += plane[k].get<double>() * want_plane[k].get<double>();
  EXPECT_GT(std::abs(dot), 0.999);
  EXPECT_LT(g.json_body()["rms_m"].get<double>(), 0.002);
  EXPECT_EQ(g.json_body()["grid"].size(), f.generated["ground"]["clicks"].size() > 0 ? skelseg::read_scan(f.synth.scan_dir).frames.size() : 0);
}

TEST(AnnotateServer, SaveWritesTheCheckedDocumentOrNothing) {
  Fixture f;
  Server server(f.options);
  const fs::path file = f.synth.scan_dir / "annotations.json";
  // Incomplete: refused, naming the file and the field; nothing written.
  json partial = f.generated;
  partial["skeleton"]["nodes"].erase("l_elbow");
  Answer a = request(server.port(), "POST", "/api/save", partial.dump());
  EXPECT_EQ(a.status, 400);
  EXPECT_NE(a.json_body()["error"]["text"].get<std::string>().find("l_elbow"), std::string::npos) << a.body;
  EXPECT_NE(a.json_body()["error"]["file"].get<std::string>().find("annotations.json (not saved)"), std::string::npos);
  EXPECT_FALSE(fs::exists(file));
  // Whole: written, the same document.
  a = request(server.port(), "POST", "/api/save", f.generated.dump());
  ASSERT_EQ(a.status, 200) << a.body;
  EXPECT_EQ(json::parse(read_text(file)), f.generated);
  // A later bad save (a click outside the image) leaves the saved file as it was.
  json outside = f.generated;
  outside["skeleton"]["nodes"]["head"]["clicks"][0]["pixel"] = {99999.0, 1.0};
  const std::string before = read_text(file);
  a = request(server.port(), "POST", "/api/save", outside.dump());
  EXPECT_EQ(a.status, 400);
  EXPECT_NE(a.json_body()["error"]["field"].get<std::string>().find("/skeleton/nodes/head/clicks/0"), std::string::npos) << a.body;
  EXPECT_EQ(read_text(file), before);
  for (const auto& e : fs::directory_iterator(f.synth.scan_dir))  // no probe or temp file left behind
    EXPECT_EQ(e.path().filename().string().rfind(".annotations.json", 0), std::string::npos) << e.path();
  // The saved file is resumed by the next server.
  Server next(f.options);
  EXPECT_EQ(request(next.port(), "GET", "/api/scan").json_body()["annotations"], f.generated);
}

json wait_for_run(int port, int run) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  for (;;) {
    const json s = request(port, "GET", "/api/status").json_body();
    if (s["finished"].get<int>() >= run && s["state"] != "running") return s;
    if (std::chrono::steady_clock::now() > deadline) return s;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

TEST(AnnotateServer, TheLiveRunShowsTheReportAndAnEditRecomputesLittle) {
  Fixture f;
  Server server(f.options);
  EXPECT_EQ(request(server.port(), "GET", "/api/result/report.html").status, 404);  // no run yet
  Answer a = request(server.port(), "POST", "/api/run", f.generated.dump());
  ASSERT_EQ(a.status, 202) << a.body;
  json s = wait_for_run(server.port(), 1);
  ASSERT_TRUE(s["last"]["ok"].get<bool>()) << s.dump();
  EXPECT_EQ(s["state"], "done");
  const Answer report = request(server.port(), "GET", s["last"]["report"]);
  EXPECT_EQ(report.status, 200);
  EXPECT_NE(report.body.find("Test poses"), std::string::npos);
  EXPECT_TRUE(s["last"]["nodes"].contains("l_elbow"));
  // A preview: no texture baked, the weights solved to 1e-3 (AnnotateSettings::preview_patch).
  const json run_report = request(server.port(), "GET", "/api/result/report.json").json_body();
  ASSERT_TRUE(run_report.is_object());
  for (const auto& st : run_report["stages"]) {
    if (st["name"] == "texture") {
      EXPECT_EQ(st["counts"]["textured"], 0) << st.dump();
    }
    if (st["name"] == "weights") {  // stopped just under 1e-3, not under 1e-4
      EXPECT_LT(st["counts"]["worst_residual"].get<double>(), 1e-3) << st.dump();
      EXPECT_GT(st["counts"]["worst_residual"].get<double>(), 1e-4) << st.dump();
    }
  }
  // One node's radius changed: fusion and clean-up are cache hits; other bones' fields too.
  json edit = f.generated;
  edit["skeleton"]["nodes"]["l_elbow"]["radius"] = s["last"]["nodes"]["l_elbow"]["radius"].get<double>() * 1.25;
  ASSERT_EQ(request(server.port(), "POST", "/api/run", edit.dump()).status, 202);
  s = wait_for_run(server.port(), 2);
  ASSERT_TRUE(s["last"]["ok"].get<bool>()) << s.dump();
  const json& recomputed = s["last"]["recomputed"];
  auto has = [&](const std::string& name) {
    for (const auto& r : recomputed)
      if (r == name) return true;
    return false;
  };
  EXPECT_FALSE(has("fuse")) << recomputed.dump();
  EXPECT_FALSE(has("clean")) << recomputed.dump();
  EXPECT_TRUE(has("segment")) << recomputed.dump();
  int fields = 0;
  for (const auto& r : recomputed) fields += r.get<std::string>().rfind("distance ", 0) == 0;
  EXPECT_LE(fields, 3) << recomputed.dump();  // the bones at l_elbow (and no other)
  // A node outside the solid: the run's error names it, in skelseg run's words.
  json off = f.generated;
  off["skeleton"]["nodes"]["l_hand"].erase("clicks");
  off["skeleton"]["nodes"]["l_hand"]["position"] = {50.0, 50.0, 50.0};
  ASSERT_EQ(request(server.port(), "POST", "/api/run", off.dump()).status, 202);
  s = wait_for_run(server.port(), 3);
  EXPECT_FALSE(s["last"]["ok"].get<bool>()) << s.dump();
  EXPECT_EQ(s["state"], "failed");
  EXPECT_NE(s["last"]["error"]["text"].get<std::string>().find("l_hand"), std::string::npos) << s.dump();
}

TEST(AnnotateServer, BadRequestsAreRefusedWithAMessage) {
  Fixture f;
  Server server(f.options);
  const int port = server.port();
  for (const char* path : {"/api/frame/../../etc/passwd", "/../scan.json", "/api/frame/-1", "/api/frame/1x",
                           "/api/frame/99999999999", "/etc/passwd", "/api/thumb/", "//api/scan"}) {
    const Answer a = request(port, "GET", path);
    EXPECT_EQ(a.status, 404) << path;
    EXPECT_FALSE(a.json_body()["error"]["message"].get<std::string>().empty()) << path;
  }
  EXPECT_EQ(request(port, "POST", "/api/scan", "{}").status, 405);
  EXPECT_EQ(request(port, "GET", "/api/save").status, 405);
  EXPECT_EQ(request(port, "DELETE", "/").status, 405);
  const Answer huge = request(port, "POST", "/api/save", std::string(2 << 20, ' '));
  EXPECT_EQ(huge.status, 413);
  EXPECT_EQ(request(port, "POST", "/api/node", "{\"clicks\": [").status, 400);
  EXPECT_EQ(request(port, "POST", "/api/node", "{\"clicks\": \"two\"}").status, 400);
  EXPECT_EQ(request(port, "POST", "/api/node", "{\"clicks\": [{\"frame\": \"0\", \"pixel\": [1, 2]}]}").status, 400);
  EXPECT_EQ(request(port, "POST", "/api/node", "{\"clicks\": [], \"extra\": 1}").status, 400);
  EXPECT_EQ(request(port, "POST", "/api/ground", "[1, 2, 3]").status, 400);
  EXPECT_EQ(request(port, "POST", "/api/run", "17").status, 400);
  EXPECT_EQ(send_raw(port, "POST /api/save HTTP/1.0\r\n\r\n{}").status, 411);  // no length
  EXPECT_EQ(send_raw(port, "POST /api/save HTTP/1.0\r\nContent-Length: 100\r\n\r\n{}").status, 400);  // short body
  EXPECT_EQ(send_raw(port, "NONSENSE\r\n\r\n").status, 400);
  EXPECT_EQ(send_raw(port, "GET / HTTP/1.0\r\nX: " + std::string(20000, 'a') + "\r\n\r\n").status, 431);
  // Another site cannot drive it: a foreign Host (DNS rebinding), a POST that is not JSON
  // (what a cross-site form or a "simple" request can send).
  EXPECT_EQ(send_raw(port, "GET /api/scan HTTP/1.0\r\nHost: evil.example:8765\r\n\r\n").status, 403);
  EXPECT_EQ(send_raw(port, "GET /api/scan HTTP/1.0\r\nHost: localhost:8765\r\n\r\n").status, 200);
  const std::string form = f.generated.dump();
  EXPECT_EQ(send_raw(port, "POST /api/save HTTP/1.0\r\nHost: 127.0.0.1\r\nContent-Type: text/plain\r\nContent-Length: " +
                               std::to_string(form.size()) + "\r\n\r\n" + form).status,
            415);
  EXPECT_EQ(send_raw(port, "POST /api/save HTTP/1.0\r\nContent-Length: 2\r\n\r\n{}").status, 415);
  // Still serving after all that.
  EXPECT_EQ(request(port, "GET", "/api/status").status, 200);
  EXPECT_FALSE(fs::exists(f.synth.scan_dir / "annotations.json"));
}

TEST(AnnotateServer, StartupRefusesWhatItCannotServe) {
  Fixture f;
  std::atomic<bool> stop{true};
  skelseg::AnnotateServerOptions o = f.options;
  o.listen = "0.0.0.0:0";
  try {
    skelseg::run_annotate_server(o, stop);
    ADD_FAILURE() << "a non-loopback address was served";
  } catch (const skelseg::InputError& e) {
    EXPECT_EQ(e.file(), "--listen");
    EXPECT_NE(std::string(e.what()).find("--allow-remote"), std::string::npos);
  }
  o.allow_remote = true;
  EXPECT_EQ(skelseg::run_annotate_server(o, stop), 0);  // stops at once: stop is set
  // A broken annotations file to resume: refused, naming it.
  std::ofstream(f.synth.scan_dir / "annotations.json") << "{\"format\": \"skelseg-annotations/1\"}";
  o = f.options;
  try {
    skelseg::run_annotate_server(o, stop);
    ADD_FAILURE() << "a broken annotations file was resumed";
  } catch (const skelseg::InputError& e) {
    EXPECT_NE(e.file().find("annotations.json"), std::string::npos) << e.what();
  }
}

TEST(AnnotateCommand, BadInputExitsTwoNamingTheFileOrOption) {
  // Through the binary, as a user runs it: each refusal before serving is exit 2 with the
  // file or option named, and nothing is served (the command returns).
  Fixture f;
  const std::string scan = f.synth.scan_dir.string();
  const fs::path config = f.dir / "bad-config.json";
  skelseg::testing::write_text(config, R"({"format": "skelseg-config/1", "skin": {"harmonic_tolerans": 0.001}})");
  const fs::path broken = f.dir / "broken-annotations.json";
  skelseg::testing::write_text(broken, R"({"format": "skelseg-annotations/1", "ground": {}})");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"annotate", "--scan", (f.dir / "no-such-scan").string(), "--listen", "127.0.0.1:0"}, "no-such-scan"},
      {{"annotate", "--scan", scan, "--listen", "0.0.0.0:0"}, "--listen"},
      {{"annotate", "--scan", scan, "--listen", "127.0.0.1:99999"}, "--listen"},
      {{"annotate", "--scan", scan, "--listen", "127.0.0.1:0", "--config", config.string()},
       config.string() + ":/skin/harmonic_tolerans"},
      {{"annotate", "--scan", scan, "--listen", "127.0.0.1:0", "--annotations", broken.string()}, broken.string() + ":/ground"},
      {{"annotate", "--scan", scan, "--listen", "127.0.0.1:0", "--annotations", (f.dir / "no-folder" / "a.json").string()},
       "--annotations"},
      {{"annotate", "--scan", scan, "--listen", "127.0.0.1:0", "--out", config.string()}, "--out"}};
  for (const auto& [args, named] : cases) {
    const auto r = skelseg::testing::run_skelseg(args);
    EXPECT_EQ(r.exit_code, 2) << args.back() << "\n" << r.output;
    EXPECT_NE(r.output.find(named), std::string::npos) << named << "\n" << r.output;
  }
}

}  // namespace
