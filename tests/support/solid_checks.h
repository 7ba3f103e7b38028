// Test helpers for cleaned solids: 6-connected components of a voxel label, and
// a closed-surface check of a signed field by marching tetrahedra.
//
// count_components(labels, dims, value): the number of 6-connected components of
//   the voxels whose label equals value.
// check_closed_surface(sdf, dims, voxel_size): extracts the zero level set of sdf
//   (negative inside; the grid is padded with one layer of +1 all round, so the
//   outside of the grid is exterior) by marching tetrahedra over the Kuhn
//   six-tetrahedra split of every cube (a triangulation consistent across cubes,
//   so the surface needs no case table and is closed whenever the field never
//   is exactly 0). Each triangle is oriented with its normal towards the outside
//   corners. Reports: triangles, directed edges whose reverse is missing or
//   repeated (0 for a closed, consistently oriented, manifold surface), edges not
//   shared by exactly two triangles, the enclosed volume (divergence theorem, m^3),
//   the lowest vertex (grid-local y, m), and the surface's connected components.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace skelseg::testing {

inline size_t count_components(const std::vector<uint8_t>& labels, const Eigen::Vector3i& dims,
                               uint8_t value) {
  const int nx = dims.x(), ny = dims.y(), nz = dims.z();
  std::vector<uint8_t> seen(labels.size(), 0);
  std::vector<size_t> stack;
  size_t components = 0;
  for (size_t start = 0; start < labels.size(); ++start) {
    if (labels[start] != value || seen[start]) continue;
    ++components;
    seen[start] = 1;
    stack.push_back(start);
    while (!stack.empty()) {
      const size_t v = stack.back();
      stack.pop_back();
      const int i = static_cast<int>(v % nx), j = static_cast<int>((v / nx) % ny), k = static_cast<int>(v / (size_t(nx) * ny));
      const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
      for (const auto& n : nb) {
        if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= nx || n[1] >= ny || n[2] >= nz) continue;
        const size_t w = (size_t(n[2]) * ny + n[1]) * nx + n[0];
        if (labels[w] == value && !seen[w]) {
          seen[w] = 1;
          stack.push_back(w);
        }
      }
    }
  }
  return components;
}

struct SurfaceReport {
  size_t triangles = 0;
  size_t unmatched_directed_edges = 0;  // a directed edge without exactly one reverse
  size_t non_manifold_edges = 0;        // an undirected edge not in exactly two triangles
  double volume = 0;                    // m^3, enclosed (positive: normals outwards)
  double min_y = 1e30;                  // grid-local y (m) of the lowest vertex
  size_t components = 0;                // connected pieces of the surface
};

inline SurfaceReport check_closed_surface(const std::vector<float>& sdf, const Eigen::Vector3i& dims,
                                          double voxel_size) {
  // Padded lattice: point (a, b, c) is voxel (a-1, b-1, c-1), +1 outside the grid.
  const int px = dims.x() + 2, py = dims.y() + 2, pz = dims.z() + 2;
  auto id = [&](int a, int b, int c) { return (uint64_t(c) * py + b) * px + a; };
  auto value = [&](int a, int b, int c) -> float {
    if (a < 1 || b < 1 || c < 1 || a > dims.x() || b > dims.y() || c > dims.z()) return 1.0f;
    return sdf[(size_t(c - 1) * dims.y() + (b - 1)) * dims.x() + (a - 1)];
  };
  auto position = [&](int a, int b, int c) -> Eigen::Vector3d {  // grid-local voxel centre (m)
    return Eigen::Vector3d(a - 0.5, b - 0.5, c - 0.5) * voxel_size;
  };

  std::unordered_map<uint64_t, int> vertex_of_edge;
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> tris;
  const uint64_t npoints = uint64_t(px) * py * pz;

  static const int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                  {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  for (int c = 0; c + 1 < pz; ++c) {
    for (int b = 0; b + 1 < py; ++b) {
      for (int a = 0; a + 1 < px; ++a) {
        std::array<float, 8> f;
        std::array<uint64_t, 8> pid;
        std::array<Eigen::Vector3d, 8> pos;
        int inside = 0;
        for (int q = 0; q < 8; ++q) {
          const int qa = a + (q & 1), qb = b + ((q >> 1) & 1), qc = c + ((q >> 2) & 1);
          f[q] = value(qa, qb, qc);
          pid[q] = id(qa, qb, qc);
          pos[q] = position(qa, qb, qc);
          inside += f[q] < 0 ? 1 : 0;
        }
        if (inside == 0 || inside == 8) continue;
        auto vertex = [&](int p, int q) {
          const uint64_t lo = std::min(pid[p], pid[q]), hi = std::max(pid[p], pid[q]);
          const auto [it, fresh] = vertex_of_edge.try_emplace(lo * npoints + hi, int(vertices.size()));
          if (fresh) {
            const double t = f[p] / double(f[p] - f[q]);
            vertices.push_back(pos[p] + t * (pos[q] - pos[p]));
          }
          return it->second;
        };
        for (const auto& tet : kTets) {
          std::vector<int> in, out;
          for (int q : tet) (f[q] < 0 ? in : out).push_back(q);
          if (in.empty() || out.empty()) continue;
          Eigen::Vector3d towards_out = Eigen::Vector3d::Zero();
          for (int q : out) towards_out += pos[q] / double(out.size());
          for (int q : in) towards_out -= pos[q] / double(in.size());
          auto emit = [&](int v0, int v1, int v2) {
            const Eigen::Vector3d n = (vertices[v1] - vertices[v0]).cross(vertices[v2] - vertices[v0]);
            if (n.dot(towards_out) < 0) std::swap(v1, v2);
            tris.push_back({v0, v1, v2});
          };
          if (in.size() == 1 || out.size() == 1) {
            const auto& lone = in.size() == 1 ? in : out;
            const auto& rest = in.size() == 1 ? out : in;
            emit(vertex(lone[0], rest[0]), vertex(lone[0], rest[1]), vertex(lone[0], rest[2]));
          } else {  // two in (p, q), two out (r, s): the quad pr, ps, qs, qr
            const int pr = vertex(in[0], out[0]), ps = vertex(in[0], out[1]), qs = vertex(in[1], out[1]),
                      qr = vertex(in[1], out[0]);
            emit(pr, ps, qs);
            emit(pr, qs, qr);
          }
        }
      }
    }
  }

  SurfaceReport r;
  r.triangles = tris.size();
  std::unordered_map<uint64_t, int> directed, undirected;
  const uint64_t nv = vertices.size();
  for (const auto& t : tris) {
    for (int e = 0; e < 3; ++e) {
      const uint64_t u = t[e], v = t[(e + 1) % 3];
      ++directed[u * nv + v];
      ++undirected[std::min(u, v) * nv + std::max(u, v)];
    }
    r.volume += vertices[t[0]].dot(vertices[t[1]].cross(vertices[t[2]])) / 6.0;
  }
  for (const auto& [key, n] : directed) {
    const uint64_t u = key / nv, v = key % nv;
    const auto rev = directed.find(v * nv + u);
    if (n != 1 || rev == directed.end() || rev->second != 1) ++r.unmatched_directed_edges;
  }
  for (const auto& [key, n] : undirected) r.non_manifold_edges += n != 2 ? 1 : 0;
  for (const auto& v : vertices) r.min_y = std::min(r.min_y, v.y());

  // Components: union-find over triangle vertices.
  std::vector<int> parent(vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& t : tris) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  for (size_t v = 0; v < vertices.size(); ++v) r.components += find(int(v)) == int(v) ? 1 : 0;
  return r;
}

}  // namespace skelseg::testing
