// Benchmark of the rig exports (issue 5 item 7: both formats under 100 ms for a 50k-vertex
// mesh with 17 bones). The rig: a closed cylinder of ~50k vertices, 18 joints in a
// chain (17 bones), four influences per vertex with uneven weights. Prints one JSON
// line: the first and the best of --repeat runs, in milliseconds, of encoding each
// format (glb_bytes, fbx_bytes) and of writing both files (encode + atomic write with
// fsync) into --out.
//
//   bench_export [--repeat R] [--out DIR]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "skelseg/io/write_fbx.h"
#include "skelseg/io/write_gltf.h"

using namespace skelseg;

namespace {

Rig make_rig(int segments, int rings, int joints) {
  Rig rig;
  rig.name = "bench";
  for (int j = 0; j < joints; ++j) {
    rig.joints.push_back({"joint_" + std::to_string(j), j - 1,
                          Eigen::Vector3d(0, 0.5 * j / (joints - 1), 0)});
  }
  Mesh& m = rig.mesh;
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * M_PI * s / segments;
      const Eigen::Vector3f n(static_cast<float>(std::cos(a)), 0, static_cast<float>(-std::sin(a)));
      m.positions.push_back(Eigen::Vector3f(0.1f * n.x(), 0.5f * r / (rings - 1), 0.1f * n.z()));
      m.normals.push_back(n);
      m.colors.push_back({static_cast<uint8_t>(r % 256), static_cast<uint8_t>(s % 256), 90});
    }
  }
  for (int r = 0; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const int a = r * segments + s, b = r * segments + (s + 1) % segments;
      m.triangles.push_back({a, b, b + segments});
      m.triangles.push_back({a, b + segments, a + segments});
    }
  }
  const size_t n = m.positions.size();
  m.bone.assign(n, 0);
  m.solid_voxel.assign(n, -1);
  m.part.assign(n, 0);
  for (size_t v = 0; v < n; ++v) {
    const int j = std::min(joints - 4, static_cast<int>(m.positions[v].y() / 0.5f * (joints - 1)));
    rig.skin.joints.push_back({static_cast<uint16_t>(j), static_cast<uint16_t>(j + 1),
                               static_cast<uint16_t>(j + 2), static_cast<uint16_t>(j + 3)});
    rig.skin.weights.push_back({0.55f, 0.25f, 0.15f, 0.05f});
  }
  return rig;
}

struct Times {
  double first_ms = 0;  // the first call: fresh pages, as in a job that exports once
  double best_ms = 1e30;
};

template <class F>
Times time_it(int repeat, F&& f) {
  Times t;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    if (i == 0) t.first_ms = ms;
    t.best_ms = std::min(t.best_ms, ms);
  }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5;
  std::string out = std::filesystem::temp_directory_path().string();
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--repeat") {
      repeat = std::atoi(argv[i + 1]);
    } else if (flag == "--out") {
      out = argv[i + 1];
    } else {
      std::fprintf(stderr, "usage: bench_export [--repeat R] [--out DIR]\n");
      return 2;
    }
  }
  const Rig rig = make_rig(200, 250, 18);
  size_t glb_size = 0, fbx_size = 0;
  const Times glb = time_it(repeat, [&] { glb_size = glb_bytes(rig).size(); });
  const Times fbx = time_it(repeat, [&] { fbx_size = fbx_bytes(rig).size(); });
  const std::string glb_path = out + "/bench_export.glb", fbx_path = out + "/bench_export.fbx";
  const Times write = time_it(repeat, [&] {
    write_gltf(rig, glb_path);
    write_fbx(rig, fbx_path);
  });
  std::filesystem::remove(glb_path);
  std::filesystem::remove(fbx_path);
  std::printf(
      "{\"bench\": \"export\", \"vertices\": %zu, \"triangles\": %zu, \"joints\": %zu, "
      "\"glb_encode_ms\": {\"first\": %.2f, \"best\": %.2f}, "
      "\"fbx_encode_ms\": {\"first\": %.2f, \"best\": %.2f}, "
      "\"write_both_ms\": {\"first\": %.2f, \"best\": %.2f}, "
      "\"glb_bytes\": %zu, \"fbx_bytes\": %zu}\n",
      rig.mesh.vertex_count(), rig.mesh.triangles.size(), rig.joints.size(), glb.first_ms,
      glb.best_ms, fbx.first_ms, fbx.best_ms, write.first_ms, write.best_ms, glb_size, fbx_size);
  return 0;
}
