#include "skelseg/mesh/mesh_with_cuts.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <unordered_map>

#include "skelseg/core/error.h"
#include "skelseg/mesh/connected_parts.h"
#include "skelseg/segment/bones_cut_apart.h"

namespace skelseg {

void MeshWithCutsOptions::check() const {
  if (cut_threshold < 1) throw InputError("mesh options", "cut_threshold", "must be at least 1");
  if (!(cut_gap_voxels >= 0 && cut_gap_voxels < 0.9))
    throw InputError("mesh options", "cut_gap_voxels", "must be in [0, 0.9)");
  if (!(min_part_voxels >= 0)) throw InputError("mesh options", "min_part_voxels", "must be at least 0");
  if (!(min_edge_fraction > 0 && min_edge_fraction < 0.25))
    throw InputError("mesh options", "min_edge_fraction", "must be in (0, 0.25)");
}

namespace {

constexpr int16_t kExterior = -2;

// The six Kuhn tetrahedra of a cube, as chains of corner bit sets (x = 1, y = 2, z = 4)
// from corner 0 to corner 7: each tetrahedron's corners are nested sets, so every edge and
// face is named by its smallest corner and the bits it adds, the same from every cube.
constexpr int kKuhn[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                             {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};

// Points of a tetrahedron's corner-cell subdivision: E0..E5 on its edges, F0..F3 on its
// faces (face q omits corner q), T at its centre.
constexpr int kEdgeCorners[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
constexpr int kFaceCorners[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
constexpr int kPointF = 6, kPointT = 10, kPoints = 11;

int edge_of(int a, int b) {
  if (a > b) std::swap(a, b);
  static constexpr int table[4][4] = {{-1, 0, 1, 2}, {0, -1, 3, 4}, {1, 3, -1, 5}, {2, 4, 5, -1}};
  return table[a][b];
}

struct VertexRecord {
  uint64_t key;
  Eigen::Vector3d voxel_position;  // continuous voxel coordinates (centres at integers)
  Eigen::Vector3d element_centre;  // the centre of its edge, face or tetrahedron (same coordinates)
  int32_t bone;
  int32_t solid_voxel;  // the solid id of the voxel the bone comes from
};

struct SlabOutput {
  std::vector<VertexRecord> vertices;              // unique keys within the slab
  std::vector<std::array<int32_t, 3>> triangles;  // indices into vertices
  int64_t surface_triangles = 0, cut_triangles = 0;
};

// Key -> slab vertex index: open addressing with linear probing (keys are never 0: the
// type bits are 1..3), several times faster than std::unordered_map here.
class VertexTable {
 public:
  // Returns the index stored for key, or stores `next` and returns -1.
  int32_t find_or_add(uint64_t key, int32_t next) {
    if (2 * (size_ + 1) > keys_.size()) grow();
    size_t h = slot(key);
    while (keys_[h] != 0) {
      if (keys_[h] == key) return values_[h];
      h = (h + 1) & (keys_.size() - 1);
    }
    keys_[h] = key;
    values_[h] = next;
    ++size_;
    return -1;
  }

 private:
  size_t slot(uint64_t key) const {
    return size_t((key * 0x9E3779B97F4A7C15ull) >> 20) & (keys_.size() - 1);
  }
  void grow() {
    std::vector<uint64_t> keys = std::move(keys_);
    std::vector<int32_t> values = std::move(values_);
    keys_.assign(std::max<size_t>(1024, 2 * keys.size()), 0);
    values_.assign(keys_.size(), -1);
    size_ = 0;
    for (size_t i = 0; i < keys.size(); ++i)
      if (keys[i] != 0) find_or_add(keys[i], values[i]);
  }
  std::vector<uint64_t> keys_;
  std::vector<int32_t> values_;
  size_t size_ = 0;
};

class Mesher {
 public:
  Mesher(const CleanVolume& clean, const SolidIndex& index, const std::vector<int16_t>& material,
         const std::vector<std::vector<int>>& graph, const MeshWithCutsOptions& options)
      : clean_(clean), index_(index), material_(material), graph_(graph), options_(options), dims_(clean.grid.dims) {}

  void run_slab(int k0, int k1, SlabOutput& out) const {
    Slab slab{out, {}};
    for (int k = k0; k < k1; ++k)
      for (int j = -1; j < dims_.y(); ++j)
        for (int i = -1; i < dims_.x(); ++i) cube(slab, i, j, k);
  }

 private:
  struct Slab {
    SlabOutput& out;
    VertexTable seen;  // key -> index in out.vertices
  };

  int16_t material(int i, int j, int k) const {
    if (i < 0 || j < 0 || k < 0 || i >= dims_.x() || j >= dims_.y() || k >= dims_.z()) return kExterior;
    return material_[clean_.grid.index(i, j, k)];
  }
  float sdf(const Eigen::Vector3i& v) const {
    if ((v.array() < 0).any() || (v.array() >= dims_.array()).any()) return float(clean_.grid.voxel_size);
    return clean_.sdf[clean_.grid.index(v.x(), v.y(), v.z())];
  }
  // Linear index in the grid padded by one voxel on every side (keys of outside corners).
  uint64_t padded(const Eigen::Vector3i& v) const {
    return (uint64_t(v.z() + 1) * uint64_t(dims_.y() + 2) + uint64_t(v.y() + 1)) * uint64_t(dims_.x() + 2) +
           uint64_t(v.x() + 1);
  }
  // Two solid materials are one region unless a cut separates them. Unreached voxels
  // (-1) join everything: they have no bone to disagree with.
  bool joined(int16_t a, int16_t b) const {
    return a == b || a < 0 || b < 0 || !bones_cut_apart(graph_, a, b, options_.cut_threshold);
  }
  bool kept(int16_t a, int16_t b) const {
    if (a == b) return false;
    if (a == kExterior || b == kExterior) return true;
    return !joined(a, b);
  }

  // The representative (smallest material) of f's group among the solid materials given.
  int16_t side_of(int16_t f, const int16_t* mats, int n) const {
    int16_t list[4];
    int count = 0;
    for (int a = 0; a < n; ++a) {
      if (mats[a] == kExterior) continue;
      bool dup = false;
      for (int b = 0; b < count; ++b) dup |= list[b] == mats[a];
      if (!dup) list[count++] = mats[a];
    }
    // Flood from f (at most four materials).
    bool in[4] = {false, false, false, false};
    for (int a = 0; a < count; ++a) in[a] = list[a] == f;
    for (bool grew = true; grew;) {
      grew = false;
      for (int a = 0; a < count; ++a) {
        if (in[a]) continue;
        for (int b = 0; b < count; ++b)
          if (in[b] && joined(list[a], list[b])) {
            in[a] = grew = true;
            break;
          }
      }
    }
    int16_t rep = f;
    for (int a = 0; a < count; ++a)
      if (in[a]) rep = std::min(rep, list[a]);
    return rep;
  }

  struct TetCorners {
    int bits[4];
    Eigen::Vector3i voxel[4];
    int16_t mat[4];
  };

  // Continuous voxel position of edge (a, b)'s vertex on material f's side.
  Eigen::Vector3d edge_point(const TetCorners& t, int a, int b, int16_t f) const {
    if (t.mat[a] != f) std::swap(a, b);
    const Eigen::Vector3d pa = t.voxel[a].cast<double>(), pb = t.voxel[b].cast<double>();
    double s;
    if (t.mat[b] == kExterior) {
      const double fa = sdf(t.voxel[a]), fb = sdf(t.voxel[b]);
      s = (fa < 0 && fb > 0) ? fa / (fa - fb) : 0.5;
      s = std::clamp(s, options_.min_edge_fraction, 1.0 - options_.min_edge_fraction);
    } else {
      // The same fraction on every edge, so a cut across a flat contact gives flat sheets.
      s = 0.5 - 0.5 * options_.cut_gap_voxels;
    }
    return pa + s * (pb - pa);
  }

  // Mean of the edge vertices, on the given corners' edges, that belong to side rep.
  Eigen::Vector3d junction_point(const TetCorners& t, const int* corners, int n, int16_t rep) const {
    int16_t mats[4];
    for (int x = 0; x < n; ++x) mats[x] = t.mat[corners[x]];
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (int x = 0; x < n; ++x)
      for (int y = x + 1; y < n; ++y) {
        const int a = corners[x], b = corners[y];
        if (!kept(t.mat[a], t.mat[b])) continue;
        for (int end : {a, b}) {
          const int16_t e = t.mat[end];
          if (e != kExterior && side_of(e, mats, n) == rep) {
            sum += edge_point(t, a, b, e);
            ++count;
          }
        }
      }
    if (count == 0) throw InternalError("mesh_with_cuts: a junction vertex without edge vertices");
    return sum / count;
  }

  // The vertex of point p (E, F or T) for the side of material f; added once per slab.
  int32_t vertex(Slab& slab, const TetCorners& t, uint64_t cube_key, int tet, int p, int16_t f) const {
    int corners[4];
    int n;
    uint64_t element;
    uint64_t type;
    if (p < kPointF) {
      corners[0] = kEdgeCorners[p][0];
      corners[1] = kEdgeCorners[p][1];
      n = 2;
      element = padded(t.voxel[corners[0]]) * 8 + uint64_t(t.bits[corners[1]] ^ t.bits[corners[0]]);
      type = 1;
    } else if (p < kPointT) {
      const int q = p - kPointF;
      for (int x = 0; x < 3; ++x) corners[x] = kFaceCorners[q][x];
      n = 3;
      element = padded(t.voxel[corners[0]]) * 64 +
                uint64_t(t.bits[corners[1]] ^ t.bits[corners[0]]) * 8 +
                uint64_t(t.bits[corners[2]] ^ t.bits[corners[0]]);
      type = 2;
    } else {
      for (int x = 0; x < 4; ++x) corners[x] = x;
      n = 4;
      element = cube_key * 6 + uint64_t(tet);
      type = 3;
    }
    int16_t mats[4];
    for (int x = 0; x < n; ++x) mats[x] = t.mat[corners[x]];
    const int16_t rep = (p < kPointF) ? f : side_of(f, mats, n);
    const uint64_t key = (type << 62) | (element << 16) | uint64_t(uint16_t(rep + 2));
    const int32_t next = int32_t(slab.out.vertices.size());
    const int32_t known = slab.seen.find_or_add(key, next);
    if (known >= 0) return known;
    VertexRecord r;
    r.key = key;
    int source;
    r.element_centre = Eigen::Vector3d::Zero();
    for (int x = 0; x < n; ++x) r.element_centre += t.voxel[corners[x]].cast<double>() / n;
    if (p < kPointF) {
      r.voxel_position = edge_point(t, corners[0], corners[1], f);
      source = t.mat[corners[0]] == f ? corners[0] : corners[1];
    } else {
      r.voxel_position = junction_point(t, corners, n, rep);
      // The vertex is shared by the sheets of every material of its group, which may
      // include bones a cut separates (the tip of a slit): take the group's most central
      // bone (least greatest graph distance to the others), then the nearest such corner,
      // so no triangle spans a cut.
      int spread[4];
      int least = 1 << 30;
      for (int x = 0; x < n; ++x) {
        const int16_t mx = t.mat[corners[x]];
        spread[x] = 1 << 30;
        if (mx == kExterior || side_of(mx, mats, n) != rep) continue;
        spread[x] = 0;
        for (int y = 0; y < n; ++y) {
          const int16_t my = t.mat[corners[y]];
          if (my == kExterior || side_of(my, mats, n) != rep) continue;
          spread[x] = std::max(spread[x], (mx < 0 || my < 0) ? (mx == my ? 0 : 1 << 20) : graph_[mx][my]);
        }
        least = std::min(least, spread[x]);
      }
      source = -1;
      double best = 0;
      for (int x = 0; x < n; ++x) {
        if (spread[x] != least) continue;
        const int c = corners[x];
        const double d = (t.voxel[c].cast<double>() - r.voxel_position).squaredNorm();
        if (source < 0 || d < best) source = c, best = d;
      }
    }
    r.bone = t.mat[source];
    r.solid_voxel = index_.find(t.voxel[source].x(), t.voxel[source].y(), t.voxel[source].z());
    slab.out.vertices.push_back(r);
    return next;
  }

  // Reference position of a point in the barycentric subdivision (unit-cube corners), for
  // orienting triangles: never degenerate, whatever the sdf does to the real positions.
  static Eigen::Vector3d reference(const TetCorners& t, int p) {
    auto corner = [&](int c) {
      return Eigen::Vector3d(t.bits[c] & 1, (t.bits[c] >> 1) & 1, (t.bits[c] >> 2) & 1);
    };
    if (p < kPointF) return 0.5 * (corner(kEdgeCorners[p][0]) + corner(kEdgeCorners[p][1]));
    if (p < kPointT) {
      const int q = p - kPointF;
      return (corner(kFaceCorners[q][0]) + corner(kFaceCorners[q][1]) + corner(kFaceCorners[q][2])) / 3.0;
    }
    return (corner(0) + corner(1) + corner(2) + corner(3)) / 4.0;
  }

  void cube(Slab& slab, int i, int j, int k) const {
    int16_t m[8];
    bool uniform = true;
    if (i >= 0 && j >= 0 && k >= 0 && i + 1 < dims_.x() && j + 1 < dims_.y() && k + 1 < dims_.z()) {
      // Inside the grid (nearly every cube): direct reads, most cubes are all one material.
      const size_t sx = 1, sy = size_t(dims_.x()), sz = sy * size_t(dims_.y());
      const int16_t* p = material_.data() + clean_.grid.index(i, j, k);
      const size_t offset[8] = {0, sx, sy, sx + sy, sz, sz + sx, sz + sy, sz + sy + sx};
      for (int c = 0; c < 8; ++c) {
        m[c] = p[offset[c]];
        uniform &= m[c] == m[0];
      }
    } else {
      for (int c = 0; c < 8; ++c) {
        m[c] = material(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
        uniform &= m[c] == m[0];
      }
    }
    if (uniform) return;
    const uint64_t cube_key = padded(Eigen::Vector3i(i, j, k));
    for (int tet = 0; tet < 6; ++tet) {
      TetCorners t;
      for (int a = 0; a < 4; ++a) {
        const int b = kKuhn[tet][a];
        t.bits[a] = b;
        t.voxel[a] = Eigen::Vector3i(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1));
        t.mat[a] = m[b];
      }
      tetrahedron(slab, t, cube_key, tet);
    }
  }

  void tetrahedron(Slab& slab, const TetCorners& t, uint64_t cube_key, int tet) const {
    int16_t distinct[4];
    int nd = 0;
    for (int a = 0; a < 4; ++a) {
      bool dup = false;
      for (int b = 0; b < nd; ++b) dup |= distinct[b] == t.mat[a];
      if (!dup) distinct[nd++] = t.mat[a];
    }
    if (nd < 2) return;
    for (int x = 0; x < nd; ++x)
      for (int y = x + 1; y < nd; ++y) {
        const int16_t mx = distinct[x], my = distinct[y];
        if (!kept(mx, my)) continue;
        interface(slab, t, cube_key, tet, nd, mx, my);
      }
  }

  // The interface between materials mx and my inside one tetrahedron: its boundary on the
  // tetrahedron's faces, closed (two materials: 3 or 4 edge points) or ending on face points
  // (three or four materials: closed through the centre T).
  void interface(Slab& slab, const TetCorners& t, uint64_t cube_key, int tet, int nd, int16_t mx,
                 int16_t my) const {
    std::array<int, 3> tris[kPoints];
    int count = 0;
    if (nd == 2) {
      // Two materials (nearly every tetrahedron): the plain marching-tetrahedra cases, a
      // triangle around a lone corner or a quad between two pairs.
      int side_x[4], side_y[4], nx = 0, ny = 0;
      for (int c = 0; c < 4; ++c) {
        if (t.mat[c] == mx) side_x[nx++] = c;
        else side_y[ny++] = c;
      }
      if (nx == 1 || ny == 1) {
        const int lone = nx == 1 ? side_x[0] : side_y[0];
        const int* others = nx == 1 ? side_y : side_x;
        tris[count++] = {edge_of(lone, others[0]), edge_of(lone, others[1]), edge_of(lone, others[2])};
      } else {
        const int e0 = edge_of(side_x[0], side_y[0]), e1 = edge_of(side_x[0], side_y[1]),
                  e2 = edge_of(side_x[1], side_y[1]), e3 = edge_of(side_x[1], side_y[0]);
        tris[count++] = {e0, e1, e2};
        tris[count++] = {e0, e2, e3};
      }
    } else {
      int neighbours[kPoints][2];
      int degree[kPoints] = {0};
      auto link = [&](int p, int q) {
        if (degree[p] >= 2 || degree[q] >= 2) throw InternalError("mesh_with_cuts: interface is not a path");
        neighbours[p][degree[p]++] = q;
        neighbours[q][degree[q]++] = p;
      };
      auto pair_edge = [&](int a, int b) {
        return (t.mat[a] == mx && t.mat[b] == my) || (t.mat[a] == my && t.mat[b] == mx);
      };
      for (int q = 0; q < 4; ++q) {
        const int* fc = kFaceCorners[q];
        const int16_t a = t.mat[fc[0]], b = t.mat[fc[1]], c = t.mat[fc[2]];
        const int nf = 1 + (b != a) + (c != a && c != b);
        if (nf == 2) {
          int crossing[2], count = 0;
          for (int x = 0; x < 3; ++x)
            for (int y = x + 1; y < 3; ++y)
              if (pair_edge(fc[x], fc[y])) crossing[count++] = edge_of(fc[x], fc[y]);
          if (count == 2) link(crossing[0], crossing[1]);
        } else if (nf == 3) {
          for (int x = 0; x < 3; ++x)
            for (int y = x + 1; y < 3; ++y)
              if (pair_edge(fc[x], fc[y])) link(edge_of(fc[x], fc[y]), kPointF + q);
        }
      }
      // Walk the path (or cycle).
      int start = -1;
      for (int p = 0; p < kPoints; ++p)
        if (degree[p] == 1) {
          start = p;
          break;
        }
      const bool closed = start < 0;
      if (closed)
        for (int p = 0; p < kPointF; ++p)
          if (degree[p] == 2) {
            start = p;
            break;
          }
      if (start < 0) throw InternalError("mesh_with_cuts: empty interface");
      int path[kPoints];
      int length = 0;
      for (int prev = -1, p = start;;) {
        path[length++] = p;
        int next = -1;
        for (int d = 0; d < degree[p]; ++d)
          if (neighbours[p][d] != prev) next = neighbours[p][d];
        if (next < 0 || next == start || length >= kPoints) break;
        prev = p;
        p = next;
      }
      int links = 0;
      for (int p = 0; p < kPoints; ++p) links += degree[p];
      if (links / 2 != (closed ? length : length - 1) || closed != (nd == 2)) throw InternalError("mesh_with_cuts: interface of unexpected shape");

      if (closed) {
        for (int x = 1; x + 1 < length; ++x) tris[count++] = {path[0], path[x], path[x + 1]};
      } else {
        for (int x = 0; x + 1 < length; ++x) tris[count++] = {kPointT, path[x], path[x + 1]};
      }
    }
    const bool surface = mx == kExterior || my == kExterior;
    for (int side = 0; side < 2; ++side) {
      const int16_t f = side == 0 ? mx : my;
      if (f == kExterior) continue;
      for (int x = 0; x < count; ++x) {
        // Wind so the normal points from f's corners towards o's.
        Eigen::Vector3d dir = Eigen::Vector3d::Zero();
        for (int p : tris[x]) {
          if (p >= kPointF) continue;
          const int a = kEdgeCorners[p][0], b = kEdgeCorners[p][1];
          const int from = t.mat[a] == f ? a : b, to = from == a ? b : a;
          dir += Eigen::Vector3d(t.bits[to] & 1, (t.bits[to] >> 1) & 1, (t.bits[to] >> 2) & 1) -
                 Eigen::Vector3d(t.bits[from] & 1, (t.bits[from] >> 1) & 1, (t.bits[from] >> 2) & 1);
        }
        const Eigen::Vector3d r0 = reference(t, tris[x][0]), r1 = reference(t, tris[x][1]),
                              r2 = reference(t, tris[x][2]);
        const bool flip = (r1 - r0).cross(r2 - r0).dot(dir) < 0;
        std::array<int32_t, 3> tri;
        for (int c = 0; c < 3; ++c) tri[c] = vertex(slab, t, cube_key, tet, tris[x][c], f);
        if (flip) std::swap(tri[1], tri[2]);
        slab.out.triangles.push_back(tri);
        (surface ? slab.out.surface_triangles : slab.out.cut_triangles) += 1;
      }
    }
  }

  const CleanVolume& clean_;
  const SolidIndex& index_;
  const std::vector<int16_t>& material_;
  const std::vector<std::vector<int>>& graph_;
  const MeshWithCutsOptions& options_;
  Eigen::Vector3i dims_;
};

// A cut whose contact lies wholly inside the solid (two far bones meeting deep inside,
// the bones between them all around) closes into a crack: a part of its own that encloses
// no material (signed volume <= 0: a void, or zero with no gap). It separates nothing and
// would only put hidden sheets inside the character, so it goes. So do specks: parts
// enclosing less than min_part_voxels (floating crumbs the clean-up keeps).
void remove_cracks_and_specks(Mesh& mesh, double voxel_size, double min_part_voxels, MeshCutCounts& counts) {
  const int parts = connected_parts(mesh);
  std::vector<double> volume(size_t(parts), 0.0);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>(), b = mesh.positions[t[1]].cast<double>(),
                          c = mesh.positions[t[2]].cast<double>();
    volume[size_t(mesh.part[t[0]])] += a.dot(b.cross(c)) / 6.0;
  }
  // A real part holds at least a fraction of a voxel; a crack, zero or less.
  const double voxel3 = voxel_size * voxel_size * voxel_size;
  const double crack = 1e-3 * voxel3, speck = std::max(crack, min_part_voxels * voxel3);
  std::vector<int32_t> remap(mesh.positions.size(), -1);
  int32_t kept = 0;
  for (size_t v = 0; v < mesh.positions.size(); ++v)
    if (volume[size_t(mesh.part[v])] > speck) remap[v] = kept++;
  if (size_t(kept) == mesh.positions.size()) return;
  for (int p = 0; p < parts; ++p) {
    counts.cracks_removed += volume[size_t(p)] <= crack;
    counts.specks_removed += volume[size_t(p)] > crack && volume[size_t(p)] <= speck;
  }
  auto compact = [&](auto& values) {
    for (size_t v = 0; v < remap.size(); ++v)
      if (remap[v] >= 0) values[size_t(remap[v])] = values[v];
    values.resize(size_t(kept));
  };
  compact(mesh.positions);
  compact(mesh.bone);
  compact(mesh.solid_voxel);
  size_t out = 0;
  for (const auto& t : mesh.triangles) {
    if (remap[t[0]] < 0) {
      ++counts.triangles_removed;
      continue;
    }
    mesh.triangles[out++] = {remap[t[0]], remap[t[1]], remap[t[2]]};
  }
  mesh.triangles.resize(out);
  connected_parts(mesh);
}

}  // namespace

Mesh mesh_with_cuts(const CleanVolume& clean, const SolidIndex& index, const std::vector<int32_t>& bone_of_solid,
                    const std::vector<std::vector<int>>& bone_graph_distance, const Eigen::Isometry3d& world_to_model,
                    const MeshWithCutsOptions& options, MeshCutCounts* counts) {
  options.check();
  const VolumeGrid& grid = clean.grid;
  if (!(index.grid == grid) || clean.sdf.size() != grid.count() || clean.solid.size() != grid.count())
    throw InternalError("mesh_with_cuts: the solid index and the cleaned volume disagree");
  if (bone_of_solid.size() != size_t(index.size()))
    throw InternalError("mesh_with_cuts: one bone per solid voxel expected");
  const int bones = int(bone_graph_distance.size());
  if (bones > 32000) throw InputError("skeleton", "", "too many bones for the mesher (at most 32000)");

  std::vector<int16_t> material(grid.count(), kExterior);
  for (int32_t s = 0; s < index.size(); ++s) {
    const int32_t b = bone_of_solid[s];
    if (b < -1 || b >= bones) throw InternalError("mesh_with_cuts: bone index out of range");
    // A voxel no bone reached is cut off from the toy in the 6-connected sense the
    // distances use (a speck touching it only along an edge or a corner): it is left out,
    // as outside, so every vertex has a bone.
    if (b >= 0) material[size_t(index.dense[s])] = int16_t(b);
  }

  // Slabs of cube layers in z, each with its own vertex table; merged by key below so the
  // result does not depend on the thread count.
  const int layers = grid.dims.z() + 1;  // cube layers k = -1 .. nz-1
  const int slab_layers = 8;
  const int slabs = (layers + slab_layers - 1) / slab_layers;
  std::vector<SlabOutput> outputs(static_cast<size_t>(slabs));
  Mesher mesher(clean, index, material, bone_graph_distance, options);
  tbb::parallel_for(0, slabs, [&](int s) {
    const int k0 = -1 + s * slab_layers;
    mesher.run_slab(k0, std::min(k0 + slab_layers, grid.dims.z()), outputs[size_t(s)]);
  });

  // Merge: every distinct key once, in key order (independent of the slabs' order and
  // the thread count); each slab's local indices mapped through it.
  std::vector<std::pair<uint64_t, int64_t>> keyed;  // key, slab << 32 | local index
  size_t triangle_count = 0;
  for (size_t o = 0; o < outputs.size(); ++o) {
    for (size_t v = 0; v < outputs[o].vertices.size(); ++v)
      keyed.push_back({outputs[o].vertices[v].key, int64_t(o) << 32 | int64_t(v)});
    triangle_count += outputs[o].triangles.size();
  }
  tbb::parallel_sort(keyed.begin(), keyed.end());
  std::vector<std::vector<int32_t>> global(outputs.size());
  for (size_t o = 0; o < outputs.size(); ++o) global[o].resize(outputs[o].vertices.size());
  std::vector<const VertexRecord*> records;
  records.reserve(keyed.size());
  for (size_t i = 0; i < keyed.size(); ++i) {
    if (i == 0 || keyed[i].first != keyed[i - 1].first)
      records.push_back(&outputs[size_t(keyed[i].second >> 32)].vertices[size_t(keyed[i].second & 0xffffffff)]);
    global[size_t(keyed[i].second >> 32)][size_t(keyed[i].second & 0xffffffff)] = int32_t(records.size() - 1);
  }

  // Junction points of one side are means of that side's edge points, and where a cut
  // ends inside a part (a slit's tip) the faces and the tetrahedron around one cut edge
  // take the same edge points: several vertices at one position, joined by zero-area
  // triangles (Blender's Automatic Weights fails on them: "failed to find solution").
  // Each such vertex moves 2% of the way to its own face's or tetrahedron's centre,
  // which differ, so the twins part (a few um) and the topology stays.
  std::vector<Eigen::Vector3d> position(records.size());
  for (size_t v = 0; v < records.size(); ++v) position[v] = records[v]->voxel_position;
  {
    std::vector<uint32_t> order(records.size());
    for (uint32_t v = 0; v < order.size(); ++v) order[v] = v;
    auto less = [&](uint32_t a, uint32_t b) {
      const Eigen::Vector3d &pa = position[a], &pb = position[b];
      return pa.x() != pb.x() ? pa.x() < pb.x() : pa.y() != pb.y() ? pa.y() < pb.y() : pa.z() != pb.z() ? pa.z() < pb.z() : a < b;
    };
    tbb::parallel_sort(order.begin(), order.end(), less);
    for (size_t i = 0; i < order.size();) {
      size_t j = i + 1;
      while (j < order.size() && position[order[j]] == position[order[i]]) ++j;
      if (j - i > 1)
        for (size_t k = i; k < j; ++k) {
          const VertexRecord& r = *records[order[k]];
          position[order[k]] = r.voxel_position + 0.02 * (r.element_centre - r.voxel_position);
        }
      i = j;
    }
  }

  Mesh mesh;
  const size_t n = records.size();
  mesh.positions.resize(n);
  mesh.bone.resize(n);
  mesh.solid_voxel.resize(n);
  const Eigen::Affine3d voxel_to_model =
      world_to_model * grid.grid_to_world * Eigen::Scaling(grid.voxel_size) * Eigen::Translation3d(0.5, 0.5, 0.5);
  tbb::parallel_for(size_t(0), n, [&](size_t v) {
    const VertexRecord& r = *records[v];
    mesh.positions[v] = (voxel_to_model * position[v]).cast<float>();
    mesh.bone[v] = r.bone;
    mesh.solid_voxel[v] = r.solid_voxel;
  });
  mesh.triangles.reserve(triangle_count);
  MeshCutCounts c;
  for (size_t o = 0; o < outputs.size(); ++o) {
    for (const auto& tri : outputs[o].triangles)
      mesh.triangles.push_back({global[o][size_t(tri[0])], global[o][size_t(tri[1])], global[o][size_t(tri[2])]});
    c.surface_triangles += outputs[o].surface_triangles;
    c.cut_triangles += outputs[o].cut_triangles;
  }
  remove_cracks_and_specks(mesh, grid.voxel_size, options.min_part_voxels, c);
  if (counts) *counts = c;
  return mesh;
}

}  // namespace skelseg
