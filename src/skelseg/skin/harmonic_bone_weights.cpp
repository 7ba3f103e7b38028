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

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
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
  tbb::parallel_for(size_t(0), bones, [&](size_t b) {
    std::vector<float>& w = out.weight[b];
    // Dirichlet values, and the right-hand side they put on their free neighbours.
    std::vector<double> rhs(m, 0.0);
    for (int32_t s : unique_seeds[b]) {
      const double value = 1.0 / seeded_by[size_t(s)];
      w[size_t(s)] = float(value);
      for (int d = 0; d < 6; ++d) {
        const int32_t t = index.neighbours[size_t(s)][size_t(d)];
        if (t < 0 || L.free_of_solid[size_t(t)] < 0 || !face_open(cut_mask, s, d) || !face_open(cut_mask, t, d ^ 1))
          continue;
        rhs[size_t(L.free_of_solid[size_t(t)])] += edge_conductance(conductance, s, t) * value;
      }
    }
    const double rhs_norm = std::sqrt(dot(rhs, rhs));
    if (!(rhs_norm > 0)) return;
    std::vector<double> x(m, 0.0), r = rhs, z(m), p(m), ap(m);
    for (size_t f = 0; f < m; ++f) z[f] = r[f] / L.diagonal[f];
    p = z;
    double rz = dot(r, z);
    int it = 0;
    double rel = 1.0;
    for (; it < options.max_iterations; ++it) {
      double pap = 0;
      for (size_t f = 0; f < m; ++f) {
        double a = L.diagonal[f] * p[f];
        for (int d = 0; d < 6; ++d) {
          const int32_t g = L.neighbour[f][size_t(d)];
          if (g >= 0) a -= double(L.conductance[f][size_t(d)]) * p[size_t(g)];
        }
        ap[f] = a;
        pap += p[f] * a;
      }
      const double alpha = rz / pap;
      double rr = 0;
      for (size_t f = 0; f < m; ++f) {
        x[f] += alpha * p[f];
        r[f] -= alpha * ap[f];
        rr += r[f] * r[f];
      }
      rel = std::sqrt(rr) / rhs_norm;
      if (rel < options.tolerance) {
        ++it;
        break;
      }
      double rz_next = 0;
      for (size_t f = 0; f < m; ++f) {
        z[f] = r[f] / L.diagonal[f];
        rz_next += r[f] * z[f];
      }
      const double beta = rz_next / rz;
      rz = rz_next;
      for (size_t f = 0; f < m; ++f) p[f] = z[f] + beta * p[f];
    }
    out.iterations[b] = it;
    out.residual[b] = rel;
    for (size_t f = 0; f < m; ++f) w[size_t(L.solid_of_free[f])] = float(std::clamp(x[f], 0.0, 1.0));
  });
  return out;
}

}  // namespace skelseg
