#include "skelseg/synth/render_depth.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "skelseg/synth/rigged_toy.h"

namespace skelseg {

namespace {

using V3 = Eigen::Vector3d;

// Ray against an axis-aligned box (slab method); returns the entry t and the
// axis of the entry face (sign says which side).
bool intersect_box(const V3& lo, const V3& hi, const V3& o, const V3& d, double* t_hit,
                   int* face_axis, int* face_sign) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  int axis = -1, sign = 0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    double ta = (lo[k] - o[k]) / d[k], tb = (hi[k] - o[k]) / d[k];
    int s = -1;  // entering through the low face
    if (ta > tb) {
      std::swap(ta, tb);
      s = +1;
    }
    if (ta > t0) {
      t0 = ta;
      axis = k;
      sign = s;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // the camera is inside the box
  *t_hit = t0;
  *face_axis = axis;
  *face_sign = sign;
  return true;
}

V3 hsv_to_rgb(double h, double s, double v) {
  const double hh = 6.0 * (h - std::floor(h));
  const int i = static_cast<int>(hh) % 6;
  const double f = hh - std::floor(hh);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

// Stripes ~12 mm apart along a per-bone direction: the pattern says which part a
// fused colour came from, and gives colour fusion some texture to get right.
double stripe(int bone, const V3& p) {
  const V3 k = V3(std::sin(1.3 * bone + 0.2), std::cos(2.1 * bone), std::sin(0.7 * bone + 1.0))
                   .normalized();
  return std::sin(2 * 3.14159265358979 * k.dot(p) / 0.012) >= 0 ? 1.0 : 0.72;
}

uint8_t to_byte(double c) {
  return static_cast<uint8_t>(std::lround(255.0 * std::clamp(c, 0.0, 1.0)));
}

}  // namespace

Eigen::Vector3d bone_albedo(int bone) {
  return hsv_to_rgb(0.07 + 0.618033988749895 * bone, 0.55, 0.95);
}

RenderedView render_depth(const ToyModel& model, const Intrinsics& K,
                          const Eigen::Isometry3d& camera_to_model) {
  RenderedView v;
  v.width = K.width;
  v.height = K.height;
  const size_t n = static_cast<size_t>(K.width) * K.height;
  v.depth.assign(n, 0.0);
  v.hit.assign(n, kHitNothing);
  v.cos_incidence.assign(n, 0.0f);
  v.color = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(0, 0, 0));

  const Eigen::Matrix3d R = camera_to_model.linear();
  const V3 origin = camera_to_model.translation();
  const V3 light = V3(0.4, 1.0, 0.6).normalized();

  // Bounding spheres of the primitives and of the whole toy, for culling.
  struct Bound {
    V3 c;
    double r2;
  };
  std::vector<Bound> bounds;
  V3 lo = V3::Constant(1e9), hi = V3::Constant(-1e9);
  for (const auto& p : model.primitives) {
    const double r = p.bound_radius();
    bounds.push_back({p.bound_centre(), r * r});
    lo = lo.cwiseMin(p.bound_centre() - V3::Constant(r));
    hi = hi.cwiseMax(p.bound_centre() + V3::Constant(r));
  }
  const V3 toy_c = 0.5 * (lo + hi);
  const double toy_r2 = (0.5 * (hi - lo)).squaredNorm();
  auto ray_meets = [&](const V3& c, double r2, const V3& d) {
    const V3 oc = c - origin;
    const double along = oc.dot(d);
    return oc.squaredNorm() - along * along <= r2 && (along >= 0 || oc.squaredNorm() <= r2);
  };

  tbb::parallel_for(tbb::blocked_range<int>(0, K.height), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y < rows.end(); ++y) {
      auto* rgb = v.color.ptr<cv::Vec3b>(y);
      for (int x = 0; x < K.width; ++x) {
        const V3 d_cam = V3((x - K.cx) / K.fx, (y - K.cy) / K.fy, 1.0).normalized();
        const V3 d = R * d_cam;
        double best = std::numeric_limits<double>::infinity();
        int what = kHitNothing;
        V3 normal = V3::Zero();
        int axis = -1, sign = 0;
        double t;
        if (intersect_box(model.slab_min, model.slab_max, origin, d, &t, &axis, &sign)) {
          best = t;
          what = (axis == 1 && sign == +1) ? kHitSlabTop : kHitSlabSide;
          normal = V3::Zero();
          normal[axis] = sign;
        }
        TriangleHit mesh_hit;
        if (model.rigged && model.rigged->bvh.intersect(origin, d, 0.0, best, &mesh_hit)) {
          best = mesh_hit.t;
          what = mesh_hit.triangle;
          normal = model.rigged->bvh.face_normal(mesh_hit.triangle);
        }
        if (!model.rigged && ray_meets(toy_c, toy_r2, d)) {
          for (size_t i = 0; i < model.primitives.size(); ++i) {
            if (!ray_meets(bounds[i].c, bounds[i].r2, d)) continue;
            if (intersect_primitive(model.primitives[i], origin, d, &t) && t < best) {
              best = t;
              what = static_cast<int>(i);
            }
          }
        }
        if (what == kHitNothing) continue;
        const V3 p = origin + best * d;
        if (what >= 0 && !model.rigged) normal = primitive_normal(model.primitives[what], p);
        if (what >= 0 && model.rigged && normal.dot(d) > 0) normal = -normal;  // the face the ray sees
        const size_t idx = static_cast<size_t>(y) * K.width + x;
        v.depth[idx] = best * d_cam.z();
        v.hit[idx] = what;
        v.cos_incidence[idx] = static_cast<float>(std::abs(normal.dot(d)));

        V3 albedo;
        if (what >= 0 && model.rigged) {
          albedo = model.rigged->albedo_at(what, V3(1 - mesh_hit.u - mesh_hit.v, mesh_hit.u, mesh_hit.v));
        } else if (what >= 0) {
          const int bone = model.primitives[what].bone;
          albedo = bone_albedo(bone) * stripe(bone, p);
        } else if (what == kHitSlabTop) {
          const long cx = std::lround(std::floor(p.x() / 0.02)), cz = std::lround(std::floor(p.z() / 0.02));
          albedo = ((cx + cz) & 1) ? V3(0.85, 0.85, 0.8) : V3(0.55, 0.55, 0.5);
        } else {
          albedo = V3(0.45, 0.45, 0.45);
        }
        const V3 c = albedo * (0.35 + 0.65 * std::max(0.0, normal.dot(light)));
        rgb[x] = cv::Vec3b(to_byte(c.x()), to_byte(c.y()), to_byte(c.z()));
      }
    }
  });
  return v;
}

}  // namespace skelseg
