#include "skelseg/skin/harmonic_bone_weights.h"

#include <tbb/parallel_for.h>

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
  // so that one pass over the matrix serves them all (the solve is bound by memory
  // traffic, and one bone at a time read the matrix B times per iteration). Each bone
  // keeps its own step sizes and stops on its own residual.
  const size_t B = bones;
  std::vector<float> r(m * B, 0.f);  // the residual, from x = 0: the right-hand side
  for (size_t bone = 0; bone < B; ++bone)
    for (int32_t s : unique_seeds[bone]) {
      const double value = 1.0 / seeded_by[size_t(s)];
      out.weight[bone][size_t(s)] = float(value);
      for (int d = 0; d < 6; ++d) {
        const int32_t t = index.neighbours[size_t(s)][size_t(d)];
        if (t < 0 || L.free_of_solid[size_t(t)] < 0 || !face_open(cut_mask, s, d) || !face_open(cut_mask, t, d ^ 1))
          continue;
        r[size_t(L.free_of_solid[size_t(t)]) * B + bone] += float(edge_conductance(conductance, s, t) * value);
      }
    }
  std::vector<float> inverse_diagonal(m);
  for (size_t f = 0; f < m; ++f) inverse_diagonal[f] = float(1.0 / L.diagonal[f]);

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

  std::vector<float> x(m * B, 0.f), p(m * B), ap(m * B);
  std::vector<double> rhs_norm, rz, pap, rr, rz_next;
  for_blocks([&](size_t lo, size_t hi, double* sums) {
    for (size_t f = lo; f < hi; ++f)
      for (size_t bone = 0; bone < B; ++bone) {
        const double v = r[f * B + bone];
        sums[bone] += v * v;
      }
  });
  sum_blocks(rhs_norm);
  std::vector<uint8_t> active(B, 0);
  for (size_t bone = 0; bone < B; ++bone) {
    rhs_norm[bone] = std::sqrt(rhs_norm[bone]);
    active[bone] = rhs_norm[bone] > 0;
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
  for (int it = 0; it < options.max_iterations && std::count(active.begin(), active.end(), 1) > 0; ++it) {
    for_blocks([&](size_t lo, size_t hi, double* sums) {
      for (size_t f = lo; f < hi; ++f) {
        float* a = &ap[f * B];
        const float* pf = &p[f * B];
        const float dg = float(L.diagonal[f]);
        for (size_t bone = 0; bone < B; ++bone) a[bone] = dg * pf[bone];
        for (int d = 0; d < 6; ++d) {
          const int32_t g = L.neighbour[f][size_t(d)];
          if (g < 0) continue;
          const float c = L.conductance[f][size_t(d)];
          const float* pg = &p[size_t(g) * B];
          for (size_t bone = 0; bone < B; ++bone) a[bone] -= c * pg[bone];
        }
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
      out.iterations[bone] = it + 1;
      out.residual[bone] = std::sqrt(rr[bone]) / rhs_norm[bone];
      if (out.residual[bone] < options.tolerance) active[bone] = 0;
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
  for (size_t f = 0; f < m; ++f)
    for (size_t bone = 0; bone < B; ++bone)
      out.weight[bone][size_t(L.solid_of_free[f])] = std::clamp(x[f * B + bone], 0.f, 1.f);
  return out;
}

}  // namespace skelseg
