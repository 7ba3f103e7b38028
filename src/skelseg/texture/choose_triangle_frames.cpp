#include "skelseg/texture/choose_triangle_frames.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "skelseg/render/render_camera_view.h"

namespace skelseg {

std::vector<std::array<int32_t, 3>> triangle_neighbours(const std::vector<std::array<int32_t, 3>>& triangles) {
  std::unordered_map<uint64_t, int32_t> half_edge;  // (from, to) -> triangle
  half_edge.reserve(triangles.size() * 3);
  auto key = [](int32_t a, int32_t b) { return (uint64_t(uint32_t(a)) << 32) | uint32_t(b); };
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) half_edge.emplace(key(triangles[t][size_t(k)], triangles[t][size_t((k + 1) % 3)]), int32_t(t));
  std::vector<std::array<int32_t, 3>> out(triangles.size(), {-1, -1, -1});
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      auto it = half_edge.find(key(triangles[t][size_t((k + 1) % 3)], triangles[t][size_t(k)]));
      if (it != half_edge.end()) out[t][size_t(k)] = it->second;
    }
  return out;
}

namespace {

struct Candidate {
  int32_t frame;
  float quality;
};

// Visible triangles of one frame with their quality (projected area x sharpness).
std::vector<std::pair<int32_t, float>> visible_in(const Mesh& mesh, const TextureView& view,
                                                   const TriangleFrameOptions& options) {
  std::vector<std::pair<int32_t, float>> out;
  const CameraView zbuffer = render_camera_view(mesh.positions, mesh.triangles, view.color_camera, view.mesh_to_color);
  const Intrinsics& cam = view.color_camera;
  const double tol = options.depth_tolerance_m;
  const Eigen::Vector3d eye = view.mesh_to_color.inverse().translation();
  auto hidden_by_mesh = [&](const Eigen::Vector2d& px, double z) {
    const int x = int(std::lround(px.x())), y = int(std::lround(px.y()));
    if (x < 0 || y < 0 || x >= cam.width || y >= cam.height) return true;
    return double(zbuffer.depth.at<float>(y, x)) < z - tol;
  };
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d a = mesh.positions[size_t(tri[0])].cast<double>(), b = mesh.positions[size_t(tri[1])].cast<double>(),
                          c = mesh.positions[size_t(tri[2])].cast<double>();
    const Eigen::Vector3d centre = (a + b + c) / 3;
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    const Eigen::Vector3d ray = eye - centre;
    const double nn = normal.norm(), rn = ray.norm();
    if (nn == 0 || rn == 0 || normal.dot(ray) < options.min_facing * nn * rn) continue;
    Eigen::Vector2d px[4];
    double z[4];
    bool inside = true;
    const Eigen::Vector3d corners[4] = {a, b, c, centre};
    for (int k = 0; k < 4 && inside; ++k) {
      const Eigen::Vector3d p = view.mesh_to_color * corners[k];
      z[k] = p.z();
      inside = p.z() > 0.01 && cam.project(p, &px[k]) && px[k].x() >= 0.5 && px[k].y() >= 0.5 &&
               px[k].x() <= cam.width - 1.5 && px[k].y() <= cam.height - 1.5;
    }
    if (!inside) continue;
    bool hidden = false;
    for (int k = 0; k < 4 && !hidden; ++k) hidden = hidden_by_mesh(px[k], z[k]);
    if (hidden) continue;
    // The sensor's word: a measured depth at the centre, close to the triangle's.
    const Eigen::Vector3d pd = view.mesh_to_depth * centre;
    Eigen::Vector2d dpx;
    if (!(pd.z() > 0.01 && view.depth_camera.project(pd, &dpx))) continue;
    const int dx = int(std::lround(dpx.x())), dy = int(std::lround(dpx.y()));
    if (dx < 0 || dy < 0 || dx >= view.depth.cols || dy >= view.depth.rows) continue;
    const uint16_t raw = view.depth.at<uint16_t>(dy, dx);
    if (raw == 0 || std::abs(double(raw) / view.depth_scale - pd.z()) > tol) continue;
    const double area = 0.5 * std::abs((px[1] - px[0]).x() * (px[2] - px[0]).y() - (px[1] - px[0]).y() * (px[2] - px[0]).x());
    if (area <= 0) continue;
    out.emplace_back(int32_t(t), float(area * view.sharpness));
  }
  return out;
}

}  // namespace

TriangleFrames choose_triangle_frames(const Mesh& mesh, const std::vector<TextureView>& views,
                                      const TriangleFrameOptions& options) {
  const size_t T = mesh.triangles.size();
  std::vector<std::vector<std::pair<int32_t, float>>> per_view(views.size());
  tbb::parallel_for(size_t(0), views.size(), [&](size_t f) { per_view[f] = visible_in(mesh, views[f], options); });
  // Candidates of each triangle, contiguous (CSR).
  std::vector<uint32_t> start(T + 1, 0);
  for (const auto& list : per_view)
    for (const auto& [t, q] : list) ++start[size_t(t) + 1];
  for (size_t t = 0; t < T; ++t) start[t + 1] += start[t];
  std::vector<Candidate> cand(start[T]);
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (size_t f = 0; f < per_view.size(); ++f)
    for (const auto& [t, q] : per_view[f]) cand[fill[size_t(t)]++] = {int32_t(f), q};
  // Data cost 1 - q / best, stored in place of the quality.
  TriangleFrames out;
  out.frame.assign(T, -1);
  for (size_t t = 0; t < T; ++t) {
    if (start[t] == start[t + 1]) continue;
    ++out.seen_triangles;
    float best = 0;
    for (uint32_t i = start[t]; i < start[t + 1]; ++i) best = std::max(best, cand[i].quality);
    for (uint32_t i = start[t]; i < start[t + 1]; ++i) cand[i].quality = 1 - cand[i].quality / best;
  }
  // Start: a greedy cover. The frame that is near-best (data cost at most near_best) for
  // the most unlabelled triangles takes all of them, then the next: each frame takes a
  // whole region facing it. Labelling each triangle by its best frame instead gives
  // thousands of small charts that the local moves below cannot merge (a straight
  // boundary between two labels is a local minimum of the Potts energy).
  {
    std::vector<size_t> count(views.size());
    for (;;) {
      std::fill(count.begin(), count.end(), 0);
      for (size_t t = 0; t < T; ++t)
        if (out.frame[t] < 0)
          for (uint32_t i = start[t]; i < start[t + 1]; ++i)
            if (cand[i].quality <= options.near_best) ++count[size_t(cand[i].frame)];
      const size_t pick = size_t(std::max_element(count.begin(), count.end()) - count.begin());
      if (count.empty() || count[pick] == 0) break;
      for (size_t t = 0; t < T; ++t)
        if (out.frame[t] < 0)
          for (uint32_t i = start[t]; i < start[t + 1]; ++i)
            if (cand[i].frame == int32_t(pick) && cand[i].quality <= options.near_best) out.frame[t] = int32_t(pick);
    }
  }
  const auto neighbours = triangle_neighbours(mesh.triangles);
  const double lambda = options.smoothness;
  auto local_cost = [&](size_t t, int32_t label, float data) {
    double e = data;
    for (int32_t n : neighbours[t])
      if (n >= 0 && out.frame[size_t(n)] != label) e += lambda;
    return e;
  };
  auto energy = [&] {
    double e = 0;
    for (size_t t = 0; t < T; ++t) {
      for (uint32_t i = start[t]; i < start[t + 1]; ++i)
        if (cand[i].frame == out.frame[t]) e += cand[i].quality;
      for (int32_t n : neighbours[t])
        if (n > int32_t(t) && out.frame[size_t(n)] != out.frame[t]) e += lambda;
    }
    return e;
  };
  out.energy_before = energy();
  for (int sweep = 0; sweep < options.max_sweeps && lambda > 0; ++sweep) {
    size_t changes = 0;
    for (size_t t = 0; t < T; ++t) {
      if (start[t] == start[t + 1]) continue;
      int32_t best_label = out.frame[t];
      double best_cost = 0;
      for (uint32_t i = start[t]; i < start[t + 1]; ++i)
        if (cand[i].frame == best_label) best_cost = local_cost(t, best_label, cand[i].quality);
      for (uint32_t i = start[t]; i < start[t + 1]; ++i) {
        const double c = local_cost(t, cand[i].frame, cand[i].quality);
        if (c < best_cost - 1e-9) {
          best_cost = c;
          best_label = cand[i].frame;
        }
      }
      if (best_label != out.frame[t]) {
        out.frame[t] = best_label;
        ++changes;
      }
    }
    out.label_changes += changes;
    if (changes == 0) break;
  }
  // Small charts: ICM cannot move a patch of two or more triangles that agree among
  // themselves, and each costs seam vertices (split in the files) and atlas padding. A
  // chart under min_chart_triangles takes the frame of the neighbour it shares the most
  // edges with (then the next) when that frame sees every one of its triangles.
  if (options.min_chart_triangles > 1) {
    auto sees = [&](size_t t, int32_t frame) {
      for (uint32_t i = start[t]; i < start[t + 1]; ++i)
        if (cand[i].frame == frame) return true;
      return false;
    };
    std::vector<int32_t> chart(T, -1);
    std::vector<int32_t> members;
    for (size_t seed = 0; seed < T; ++seed) {
      if (chart[seed] >= 0 || out.frame[seed] < 0) continue;
      members.assign(1, int32_t(seed));
      chart[seed] = int32_t(seed);
      for (size_t i = 0; i < members.size(); ++i)
        for (int32_t n : neighbours[size_t(members[i])])
          if (n >= 0 && chart[size_t(n)] < 0 && out.frame[size_t(n)] == out.frame[seed]) {
            chart[size_t(n)] = int32_t(seed);
            members.push_back(n);
          }
      if (members.size() >= size_t(options.min_chart_triangles)) continue;
      std::vector<std::pair<int, int32_t>> around;  // (shared edges, frame)
      for (int32_t m : members)
        for (int32_t n : neighbours[size_t(m)]) {
          if (n < 0 || out.frame[size_t(n)] < 0 || out.frame[size_t(n)] == out.frame[seed]) continue;
          auto it = std::find_if(around.begin(), around.end(), [&](const auto& a) { return a.second == out.frame[size_t(n)]; });
          if (it == around.end()) around.emplace_back(1, out.frame[size_t(n)]);
          else ++it->first;
        }
      std::sort(around.begin(), around.end(), [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
      for (const auto& [edges, frame] : around) {
        bool all = true;
        for (int32_t m : members) all = all && sees(size_t(m), frame);
        if (!all) continue;
        for (int32_t m : members) out.frame[size_t(m)] = frame;
        out.merged_triangles += members.size();
        break;
      }
    }
  }
  out.energy_after = energy();
  return out;
}

}  // namespace skelseg
