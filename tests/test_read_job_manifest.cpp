// Spool job manifests (skelseg-job/1) in process: a recorded scan or a capture source,
// paths relative to the folder the manifest was dropped into, and every bad manifest an
// InputError naming the file and the field.
#include <gtest/gtest.h>

#include "skelseg/service/read_job_manifest.h"
#include "support/testing.h"

namespace {

using namespace skelseg;
namespace fs = std::filesystem;

struct Manifests {
  skelseg::testing::ScratchDir dir{"job-manifests"};
  fs::path write(const std::string& text) {
    const fs::path p = dir / "job.json";
    skelseg::testing::write_text(p, text);
    return p;
  }
};

// The InputError's field, or "no error".
std::string field_of_error(const fs::path& file, std::optional<CaptureOptions>* capture) {
  try {
    read_job_manifest(file, "incoming/job.json", "/spool/incoming", capture);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "incoming/job.json");
    return e.field();
  }
  return "no error";
}

TEST(ReadJobManifest, CaptureSourceInsteadOfAScan) {
  Manifests m;
  std::optional<CaptureOptions> capture;
  const JobSpec spec = read_job_manifest(
      m.write(R"({"format": "skelseg-job/1", "annotations": "a.json", "out": "/out/bear",
                  "capture": {"device": "rec/bear.oni", "board": "../board.json", "out": "scans/bear",
                              "frames": 40, "min_frames": 12}})"),
      "incoming/job.json", "/spool/incoming", &capture);
  ASSERT_TRUE(capture);
  EXPECT_EQ(capture->device, "/spool/incoming/rec/bear.oni");  // a recording is a file
  EXPECT_EQ(capture->board, fs::path("/spool/board.json"));
  EXPECT_EQ(capture->out, fs::path("/spool/incoming/scans/bear"));
  EXPECT_EQ(capture->max_frames, 40);
  EXPECT_EQ(capture->min_frames, 12);
  EXPECT_EQ(spec.scan, capture->out);  // the job runs on the recording
  EXPECT_EQ(spec.annotations, fs::path("/spool/incoming/a.json"));

  // A device URI stays as it is; null means the first device found.
  std::optional<CaptureOptions> uri, first;
  read_job_manifest(m.write(R"({"format": "skelseg-job/1", "annotations": "a.json", "out": "o",
                                "capture": {"device": "skelseg-synth:/x", "board": "b.json", "out": "s"}})"),
                    "incoming/job.json", "/spool/incoming", &uri);
  EXPECT_EQ(uri->device, "skelseg-synth:/x");
  read_job_manifest(m.write(R"({"format": "skelseg-job/1", "annotations": "a.json", "out": "o",
                                "capture": {"device": null, "board": "b.json", "out": "s"}})"),
                    "incoming/job.json", "/spool/incoming", &first);
  EXPECT_EQ(first->device, "");
}

TEST(ReadJobManifest, BadCaptureSourcesAreNamed) {
  Manifests m;
  std::optional<CaptureOptions> c;
  const std::string head = R"({"format": "skelseg-job/1", "annotations": "a.json", "out": "o", )";
  EXPECT_EQ(field_of_error(m.write(head + R"("scan": "s", "capture": {"board": "b", "out": "x"}})"), &c), "/capture");
  EXPECT_EQ(field_of_error(m.write(head + R"("capture": {"board": "b", "out": "x", "fps": 30}})"), &c), "/capture/fps");
  EXPECT_EQ(field_of_error(m.write(head + R"("capture": {"out": "x"}})"), &c), "/capture/board");
  EXPECT_EQ(field_of_error(m.write(head + R"("capture": {"board": "b"}})"), &c), "/capture/out");
  EXPECT_EQ(field_of_error(m.write(head + R"("capture": {"board": "b", "out": "x", "frames": 0}})"), &c),
            "/capture/frames");
  EXPECT_EQ(field_of_error(m.write(head + R"("capture": "camera"})"), &c), "/capture");
  EXPECT_EQ(field_of_error(m.write(head + R"("capture": {"board": "b", "out": "x"}})"), nullptr), "/capture");
  EXPECT_EQ(field_of_error(m.write(head + R"("scan": "s", "annotation": "a"})"), &c), "/annotation");
  EXPECT_EQ(field_of_error(m.write(R"({"format": "skelseg-job/1", "annotations": "a.json", "out": "o"})"), &c),
            "/scan");  // neither a scan nor a capture
}

}  // namespace
