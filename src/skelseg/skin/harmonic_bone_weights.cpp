#include "skelseg/skin/harmonic_bone_weights.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <array>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace skelseg {

namespace {

// The free voxels' Laplacian: per free voxel its free neighbours (free index, -1 none)
// with their edge conductances, and its diagonal (the sum over every reached, uncut
// neighbour, free or fixed).
struct FreeLaplacian {
  std::vector<int32_t> solid_of_free;
  std::vector<int32_t> free_of_solid;  // -1: fixed or unreached
  std::vector<std::array<int32_t, 6>> neighbour;
  std::vector<std::array<float, 6>> conductance;
  std::vector<double> diagonal;
};

double edge_conductance(const std::vector<float>& c, int32_t a, int32_t b) {
  if (c.empty()) return 1.0;
  const double x = c[size_t(a)], y = c[size_t(b)];
  return 2.0 * x * y / (x + y);
}

bool face_open(const std::vector<uint8_t>& cut_mask, int32_t s, int d) {
  return cut_mask.empty() || !(cut_mask[size_t(s)] & (1u << d));
}


// Per bone (column of the interleaved [f * B + b] vector) its 2-norm.
std::vector<double> column_norms(const std::vector<float>& v, size_t m, size_t B) {
  std::vector<double> norm(B, 0.0);
  for (size_t f = 0; f < m; ++f)
    for (size_t bone = 0; bone < B; ++bone) norm[bone] += double(v[f * B + bone]) * v[f * B + bone];
  for (double& x : norm) x = std::sqrt(x);
  return norm;
}

// The fine system's matrix: row f = diagonal * x_f - sum over free neighbours c * x_g.
struct FineMatrix {
  const FreeLaplacian& L;
  size_t size() const { return L.solid_of_free.size(); }
  double diagonal(size_t f) const { return L.diagonal[f]; }
  void multiply_row(size_t f, size_t B, const float* x, float* out) const {
    const float dg = float(L.diagonal[f]);
    const float* xf = x + f * B;
    for (size_t bone = 0; bone < B; ++bone) out[bone] = dg * xf[bone];
    for (int d = 0; d < 6; ++d) {
      const int32_t g = L.neighbour[f][size_t(d)];
      if (g < 0) continue;
      const float c = L.conductance[f][size_t(d)];
      const float* xg = x + size_t(g) * B;
      for (size_t bone = 0; bone < B; ++bone) out[bone] -= c * xg[bone];
    }
  }
};

// The coarse system P^T A P for the piecewise-constant P of the aggregates: rows in
// compressed form.
struct CoarseLevel {
  std::vector<int32_t> aggregate;  // per free voxel its aggregate
  std::vector<int64_t> offset;     // per aggregate, into column / value; size() + 1 entries
  std::vector<int32_t> column;
  std::vector<float> value;        // the off-diagonal entries, negated: row = diag x - sum value x_col
  std::vector<double> diag;
  size_t size() const { return diag.size(); }
  double diagonal(size_t f) const { return diag[f]; }
  void multiply_row(size_t f, size_t B, const float* x, float* out) const {
    const float dg = float(diag[f]);
    const float* xf = x + f * B;
    for (size_t bone = 0; bone < B; ++bone) out[bone] = dg * xf[bone];
    for (int64_t k = offset[f]; k < offset[f + 1]; ++k) {
      const float c = value[size_t(k)];
      const float* xg = x + size_t(column[size_t(k)]) * B;
      for (size_t bone = 0; bone < B; ++bone) out[bone] -= c * xg[bone];
    }
  }
};

// Aggregates: within each 2x2x2 block of the grid, the free voxels its open faces connect
// (union-find over the block's links), numbered in the order of their first voxel.
CoarseLevel coarse_level(const SolidIndex& index, const FreeLaplacian& L) {
  const size_t m = L.solid_of_free.size();
  std::vector<int32_t> root(m);
  for (size_t f = 0; f < m; ++f) root[f] = int32_t(f);
  auto find = [&](int32_t a) {
    while (root[size_t(a)] != a) a = root[size_t(a)] = root[size_t(root[size_t(a)])];
    return a;
  };
  // Each free voxel's 2x2x2 block, as one number.
  const Eigen::Vector3i blocks_across((index.grid.dims.x() + 1) / 2, (index.grid.dims.y() + 1) / 2, 1);
  std::vector<int64_t> block(m);
  tbb::parallel_for(size_t(0), m, [&](size_t f) {
    const Eigen::Vector3i v = index.voxel(L.solid_of_free[f]);
    block[f] = int64_t(v.x() / 2) + int64_t(blocks_across.x()) * (int64_t(v.y() / 2) + int64_t(blocks_across.y()) * int64_t(v.z() / 2));
  });
  for (size_t f = 0; f < m; ++f)
    for (int d = 1; d < 6; d += 2) {  // +x, +y, +z: each link once
      const int32_t g = L.neighbour[f][size_t(d)];
      if (g < 0 || block[size_t(g)] != block[f]) continue;
      const int32_t a = find(int32_t(f)), c = find(g);
      if (a != c) root[size_t(std::max(a, c))] = std::min(a, c);
    }
  CoarseLevel level;
  level.aggregate.assign(m, -1);
  std::vector<int32_t> id_of_root(m, -1);
  int32_t count = 0;
  for (size_t f = 0; f < m; ++f) {
    const int32_t r = find(int32_t(f));
    if (id_of_root[size_t(r)] < 0) id_of_root[size_t(r)] = count++;
    level.aggregate[f] = id_of_root[size_t(r)];
  }
  // P^T A P: diag_I = sum_{f in I} diag_f - sum over links inside I (both directions);
  // entry (I, J) = sum over links between I and J. Members listed per aggregate (counting
  // sort), then each row gathered in a short list (a block touches at most 26 others).
  const size_t n_agg = static_cast<size_t>(count);
  std::vector<int64_t> first(n_agg + 1, 0);
  for (size_t f = 0; f < m; ++f) ++first[size_t(level.aggregate[f]) + 1];
  for (size_t I = 0; I < n_agg; ++I) first[I + 1] += first[I];
  std::vector<int32_t> members(m);
  {
    std::vector<int64_t> at(first.begin(), first.end() - 1);
    for (size_t f = 0; f < m; ++f) members[size_t(at[size_t(level.aggregate[f])]++)] = int32_t(f);
  }
  level.diag.assign(n_agg, 0.0);
  level.offset.assign(n_agg + 1, 0);
  std::vector<std::pair<int32_t, double>> row;
  for (size_t I = 0; I < n_agg; ++I) {
    row.clear();
    for (int64_t k = first[I]; k < first[I + 1]; ++k) {
      const size_t f = size_t(members[size_t(k)]);
      level.diag[I] += L.diagonal[f];
      for (int d = 0; d < 6; ++d) {
        const int32_t g = L.neighbour[f][size_t(d)];
        if (g < 0) continue;
        const int32_t J = level.aggregate[size_t(g)];
        const double c = L.conductance[f][size_t(d)];
        if (size_t(J) == I) {
          level.diag[I] -= c;
          continue;
        }
        auto it = std::find_if(row.begin(), row.end(), [&](const auto& e) { return e.first == J; });
        if (it == row.end()) row.push_back({J, c});
        else it->second += c;
      }
    }
    std::sort(row.begin(), row.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [J, c] : row) level.column.push_back(J), level.value.push_back(float(c));
    level.offset[I + 1] = int64_t(level.column.size());
  }
  return level;
}

// Conjugate gradients with a Jacobi preconditioner for all B right-hand sides at once, in
// lockstep: x (start) and r = b - A x (its residual) in, interleaved [f * B + b]; each
// column stops once its residual 2-norm falls below tolerance x rhs_norm (the right-hand
// side's, so a good start stops sooner for the same result) or max_iterations pass.
template <class Matrix>
void conjugate_gradients(const Matrix& A, size_t B, std::vector<float>& x, std::vector<float>& r,
                         const std::vector<double>& rhs_norm, double tolerance, int max_iterations,
                         std::vector<int>& iterations, std::vector<double>& residual) {
  const size_t m = A.size();
  iterations.assign(B, 0);
  residual.assign(B, 0.0);
  std::vector<float> inverse_diagonal(m);
  for (size_t f = 0; f < m; ++f) inverse_diagonal[f] = float(1.0 / A.diagonal(f));

  // Deterministic sums: per fixed block of voxels a partial sum per bone, added in block order.
  constexpr size_t kBlock = 2048;
  const size_t blocks = (m + kBlock - 1) / kBlock;
  std::vector<double> partial(blocks * B);
  auto sum_blocks = [&](std::vector<double>& total) {
    total.assign(B, 0.0);
    for (size_t k = 0; k < blocks; ++k)
      for (size_t bone = 0; bone < B; ++bone) total[bone] += partial[k * B + bone];
  };
  auto for_blocks = [&](const auto& body) {
    tbb::parallel_for(size_t(0), blocks, [&](size_t k) {
      double* sums = &partial[k * B];
      std::fill(sums, sums + B, 0.0);
      body(k * kBlock, std::min(m, (k + 1) * kBlock), sums);
    });
  };

  std::vector<float> p(m * B), ap(m * B);
  std::vector<double> rz, pap, rr, rz_next;
  std::vector<uint8_t> active(B, 0);
  {
    std::vector<double> r_norm;
    for_blocks([&](size_t lo, size_t hi, double* sums) {
      for (size_t f = lo; f < hi; ++f)
        for (size_t bone = 0; bone < B; ++bone) sums[bone] += double(r[f * B + bone]) * r[f * B + bone];
    });
    sum_blocks(r_norm);
    for (size_t bone = 0; bone < B; ++bone) {
      residual[bone] = rhs_norm[bone] > 0 ? std::sqrt(r_norm[bone]) / rhs_norm[bone] : 0.0;
      active[bone] = rhs_norm[bone] > 0 && residual[bone] >= tolerance;
    }
  }
  for_blocks([&](size_t lo, size_t hi, double* sums) {
    for (size_t f = lo; f < hi; ++f)
      for (size_t bone = 0; bone < B; ++bone) {
        const float z = r[f * B + bone] * inverse_diagonal[f];
        p[f * B + bone] = z;
        sums[bone] += double(r[f * B + bone]) * z;
      }
  });
  sum_blocks(rz);
  std::vector<double> alpha(B, 0.0), beta(B, 0.0);
  for (int it = 0; it < max_iterations && std::count(active.begin(), active.end(), 1) > 0; ++it) {
    for_blocks([&](size_t lo, size_t hi, double* sums) {
      for (size_t f = lo; f < hi; ++f) {
        float* a = &ap[f * B];
        A.multiply_row(f, B, p.data(), a);
        const float* pf = &p[f * B];
        for (size_t bone = 0; bone < B; ++bone) sums[bone] += double(pf[bone]) * a[bone];
      }
    });
    sum_blocks(pap);
    for (size_t bone = 0; bone < B; ++bone) alpha[bone] = active[bone] && pap[bone] > 0 ? rz[bone] / pap[bone] : 0.0;
    // x and r step, and both of r's sums (|r|^2 for the stop, r.z for beta) in one pass.
    partial.resize(blocks * 2 * B);
    tbb::parallel_for(size_t(0), blocks, [&](size_t k) {
      double* sums = &partial[k * 2 * B];
      std::fill(sums, sums + 2 * B, 0.0);
      for (size_t f = k * kBlock; f < std::min(m, (k + 1) * kBlock); ++f)
        for (size_t bone = 0; bone < B; ++bone) {
          const size_t i = f * B + bone;
          x[i] += float(alpha[bone]) * p[i];
          r[i] -= float(alpha[bone]) * ap[i];
          const double ri = r[i];
          sums[bone] += ri * ri;
          sums[B + bone] += ri * ri * inverse_diagonal[f];
        }
    });
    rr.assign(B, 0.0);
    rz_next.assign(B, 0.0);
    for (size_t k = 0; k < blocks; ++k)
      for (size_t bone = 0; bone < B; ++bone) rr[bone] += partial[k * 2 * B + bone], rz_next[bone] += partial[k * 2 * B + B + bone];
    partial.resize(blocks * B);
    for (size_t bone = 0; bone < B; ++bone) {
      if (!active[bone]) continue;
      iterations[bone] = it + 1;
      residual[bone] = std::sqrt(rr[bone]) / rhs_norm[bone];
      if (residual[bone] < tolerance) active[bone] = 0;
    }
    for (size_t bone = 0; bone < B; ++bone) {
      beta[bone] = active[bone] && rz[bone] > 0 ? rz_next[bone] / rz[bone] : 0.0;
      if (active[bone]) rz[bone] = rz_next[bone];
    }
    for_blocks([&](size_t lo, size_t hi, double*) {
      for (size_t f = lo; f < hi; ++f)
        for (size_t bone = 0; bone < B; ++bone) {
          if (!active[bone]) continue;
          const size_t i = f * B + bone;
          p[i] = r[i] * inverse_diagonal[f] + float(beta[bone]) * p[i];
        }
    });
  }
}

}  // namespace

HarmonicWeights harmonic_bone_weights(const SolidIndex& index, const std::vector<std::vector<int32_t>>& seeds,
                                      const std::vector<float>& conductance, const std::vector<uint8_t>& cut_mask,
                                      const HarmonicOptions& options) {
  const size_t n = size_t(index.size());
  if (!conductance.empty() && conductance.size() != n)
    throw std::invalid_argument("harmonic_bone_weights: conductance not sized to the solid");
  if (!cut_mask.empty() && cut_mask.size() != n)
    throw std::invalid_argument("harmonic_bone_weights: cut mask not sized to the solid");
  if (options.max_iterations < 1 || !(options.tolerance > 0))
    throw std::invalid_argument("harmonic_bone_weights: max_iterations < 1 or tolerance <= 0");
  for (float c : conductance)
    if (!(c > 0) || !std::isfinite(c)) throw std::invalid_argument("harmonic_bone_weights: conductance must be > 0");
  const size_t bones = seeds.size();

  // How many bones seed each voxel.
  std::vector<uint16_t> seeded_by(n, 0);
  std::vector<std::vector<int32_t>> unique_seeds(bones);
  for (size_t b = 0; b < bones; ++b) {
    unique_seeds[b] = seeds[b];
    std::sort(unique_seeds[b].begin(), unique_seeds[b].end());
    unique_seeds[b].erase(std::unique(unique_seeds[b].begin(), unique_seeds[b].end()), unique_seeds[b].end());
    for (int32_t s : unique_seeds[b]) {
      if (s < 0 || size_t(s) >= n) throw std::invalid_argument("harmonic_bone_weights: seed out of range");
      ++seeded_by[size_t(s)];
    }
  }

  HarmonicWeights out;
  out.reached.assign(n, 0);
  {  // reached: a breadth-first pass from every seed through uncut faces
    std::vector<int32_t> queue;
    for (size_t s = 0; s < n; ++s)
      if (seeded_by[s]) out.reached[s] = 1, queue.push_back(int32_t(s));
    for (size_t q = 0; q < queue.size(); ++q) {
      const int32_t s = queue[q];
      for (int d = 0; d < 6; ++d) {
        const int32_t t = index.neighbours[size_t(s)][size_t(d)];
        if (t < 0 || out.reached[size_t(t)] || !face_open(cut_mask, s, d) || !face_open(cut_mask, t, d ^ 1)) continue;
        out.reached[size_t(t)] = 1;
        queue.push_back(t);
      }
    }
  }

  FreeLaplacian L;
  L.free_of_solid.assign(n, -1);
  for (size_t s = 0; s < n; ++s)
    if (out.reached[s] && !seeded_by[s]) {
      L.free_of_solid[s] = int32_t(L.solid_of_free.size());
      L.solid_of_free.push_back(int32_t(s));
    }
  const size_t m = L.solid_of_free.size();
  L.neighbour.resize(m);
  L.conductance.resize(m);
  L.diagonal.assign(m, 0.0);
  for (size_t f = 0; f < m; ++f) {
    const int32_t s = L.solid_of_free[f];
    for (int d = 0; d < 6; ++d) {
      L.neighbour[f][size_t(d)] = -1;
      L.conductance[f][size_t(d)] = 0.f;
      const int32_t t = index.neighbours[size_t(s)][size_t(d)];
      if (t < 0 || !face_open(cut_mask, s, d) || !face_open(cut_mask, t, d ^ 1)) continue;
      const double c = edge_conductance(conductance, s, t);
      L.diagonal[f] += c;
      if (L.free_of_solid[size_t(t)] >= 0) {
        L.neighbour[f][size_t(d)] = L.free_of_solid[size_t(t)];
        L.conductance[f][size_t(d)] = float(c);
      }
    }
  }

  out.weight.assign(bones, std::vector<float>(n, 0.f));
  out.iterations.assign(bones, 0);
  out.residual.assign(bones, 0.0);
  if (bones == 0) return out;

  // Every bone's system has the same matrix (the free voxels and their conductances):
  // the bones' conjugate gradients run in lockstep, interleaved per voxel ([f * B + b]),
  // so that one pass over the matrix serves them all (conjugate_gradients below).
  const size_t B = bones;
  std::vector<float> b(m * B, 0.f);  // the right-hand side: what the seeds push in
  for (size_t bone = 0; bone < B; ++bone)
    for (int32_t s : unique_seeds[bone]) {
      const double value = 1.0 / seeded_by[size_t(s)];
      out.weight[bone][size_t(s)] = float(value);
      for (int d = 0; d < 6; ++d) {
        const int32_t t = index.neighbours[size_t(s)][size_t(d)];
        if (t < 0 || L.free_of_solid[size_t(t)] < 0 || !face_open(cut_mask, s, d) || !face_open(cut_mask, t, d ^ 1))
          continue;
        b[size_t(L.free_of_solid[size_t(t)]) * B + bone] += float(edge_conductance(conductance, s, t) * value);
      }
    }
  const std::vector<double> rhs_norm = column_norms(b, m, B);
  std::vector<float> x(m * B, 0.f);
  if (options.coarse_start && m >= size_t(options.coarse_min_voxels)) {
    // The start: the Galerkin coarse system over 2x2x2 blocks (each block's free voxels
    // split into the pieces its open faces connect, so no aggregate spans a cut), solved,
    // and its values spread back over the pieces' voxels.
    const CoarseLevel coarse = coarse_level(index, L);
    std::vector<float> bc(coarse.size() * B, 0.f), xc(coarse.size() * B, 0.f);
    for (size_t f = 0; f < m; ++f)
      for (size_t bone = 0; bone < B; ++bone) bc[size_t(coarse.aggregate[f]) * B + bone] += b[f * B + bone];
    std::vector<int> coarse_iterations(B, 0);
    std::vector<double> coarse_residual(B, 0.0);
    conjugate_gradients(coarse, B, xc, bc, column_norms(bc, coarse.size(), B), options.coarse_tolerance,
                        options.max_iterations, coarse_iterations, coarse_residual);
    out.coarse_iterations = coarse_iterations;
    for (size_t f = 0; f < m; ++f)
      for (size_t bone = 0; bone < B; ++bone) x[f * B + bone] = xc[size_t(coarse.aggregate[f]) * B + bone];
  }
  // r = b - A x
  std::vector<float> r = b;
  {
    const FineMatrix A{L};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, m, 2048), [&](const tbb::blocked_range<size_t>& range) {
      std::vector<float> ax(B);
      for (size_t f = range.begin(); f < range.end(); ++f) {
        A.multiply_row(f, B, x.data(), ax.data());
        for (size_t bone = 0; bone < B; ++bone) r[f * B + bone] -= ax[bone];
      }
    });
  }
  conjugate_gradients(FineMatrix{L}, B, x, r, rhs_norm, options.tolerance, options.max_iterations, out.iterations,
                      out.residual);
  for (size_t f = 0; f < m; ++f)
    for (size_t bone = 0; bone < B; ++bone)
      out.weight[bone][size_t(L.solid_of_free[f])] = std::clamp(x[f * B + bone], 0.f, 1.f);
  return out;
}

}  // namespace skelseg
