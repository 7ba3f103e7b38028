// Builds and walks the triangle hierarchy of triangle_bvh.h.
//
// Build: top-down over the triangles' boxes. At each node the centroids' longest axis is
// cut into kBins equal bins and the bin boundary of least surface-area cost
// (area_left * count_left + area_right * count_right) wins; a node of at most kLeafSize
// triangles becomes a leaf when that is no dearer than splitting it. Below kSahDepth, or
// when all centroids coincide, the node is cut at the median instead, so the depth stays
// under kSahDepth + log2(n) and a fixed query stack of kStackSize always suffices.
// Nodes are stored depth first (a left child follows its parent), leaves' triangles
// together in leaf order with their corners copied.
// Queries: iterative, nearer child first, the farther one stacked with its entry distance
// and dropped when popped behind the best so far. Slab entry and exit distances are
// widened by a few ulps so rounding never culls a box the ray touches.
// Flat triangles (the sine of the corner angle at A below kFlatSine, coincident or
// collinear corners included): no normal, no ray hit; their closest point is the closest
// point of their three edges. Ericson's face-region weights lose accuracy as 1/sine on
// slivers, edges only lose the sliver's width, so the threshold balances the two near
// sqrt(machine epsilon).
#include "skelseg/synth/triangle_bvh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "skelseg/core/error.h"

namespace skelseg {

namespace {

using V3 = Eigen::Vector3d;

constexpr int kLeafSize = 4;
constexpr int kBins = 16;
constexpr int kSahDepth = 40;
constexpr int kStackSize = 128;
constexpr double kFlatSine = 1e-8;
constexpr double kInf = std::numeric_limits<double>::infinity();
// Relative widening of slab distances: each is a difference, a reciprocal and a product,
// three roundings.
constexpr double kSlabWidening = 4 * std::numeric_limits<double>::epsilon();

struct Box {
  V3 lo = V3::Constant(kInf);
  V3 hi = V3::Constant(-kInf);
  void grow(const V3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void grow(const Box& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  // Half the surface area; 0 for an empty box.
  double half_area() const {
    if (!(lo.array() <= hi.array()).all()) return 0;
    const V3 e = hi - lo;
    return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
  }
};

// Unit (b-a)x(c-a), zero for a flat triangle. The edges are scaled to a largest
// coordinate of 1 first, so tiny triangles keep their normal (squares of 1e-160 m
// underflow).
V3 unit_normal_or_zero(const V3& a, const V3& b, const V3& c) {
  V3 ab = b - a, ac = c - a;
  const double scale = std::max(ab.cwiseAbs().maxCoeff(), ac.cwiseAbs().maxCoeff());
  if (!(scale > 0)) return V3::Zero();
  ab /= scale;
  ac /= scale;
  const V3 n = ab.cross(ac);
  const double length = n.norm();
  if (!(length > kFlatSine * ab.norm() * ac.norm())) return V3::Zero();
  return n / length;
}

// Closest point of segment [a, b] to p; s in [0, 1] with point a + s (b - a).
double closest_on_segment(const V3& a, const V3& b, const V3& p) {
  const V3 ab = b - a;
  const double length2 = ab.squaredNorm();
  if (!(length2 > 0)) return 0;
  return std::clamp(ab.dot(p - a) / length2, 0.0, 1.0);
}

// num / den for 0 <= num <= den, 0 when den is 0.
double safe_ratio(double num, double den) { return den > 0 ? std::clamp(num / den, 0.0, 1.0) : 0.0; }

V3 closest_on_flat_triangle(const V3& a, const V3& b, const V3& c, const V3& p, V3* weights) {
  const V3 corners[3] = {a, b, c};
  double best = kInf;
  V3 best_point = a;
  *weights = V3(1, 0, 0);
  for (int edge = 0; edge < 3; ++edge) {
    const int from = edge, to = (edge + 1) % 3;
    const double s = closest_on_segment(corners[from], corners[to], p);
    const V3 q = corners[from] + s * (corners[to] - corners[from]);
    const double d2 = (p - q).squaredNorm();
    if (d2 < best) {
      best = d2;
      best_point = q;
      *weights = V3::Zero();
      (*weights)[from] = 1 - s;
      (*weights)[to] = s;
    }
  }
  return best_point;
}

// Ericson's region test (Real-Time Collision Detection 5.1.5): the corner regions by the
// projections on the edges from that corner, the edge regions by the signed areas that
// p's projection makes with each edge, otherwise the inside. The areas are the triple
// products n . (edge x (p - corner)) with n the unit normal, not their dot-product
// expansions, which cancel badly on thin triangles, nor with the unnormalised normal,
// whose products underflow on tiny ones.
V3 closest_on_triangle(const V3& a, const V3& b, const V3& c, const V3& n, const V3& p, V3* weights) {
  const V3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    *weights = V3(1, 0, 0);
    return a;
  }
  const V3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    *weights = V3(0, 1, 0);
    return b;
  }
  const double area_c = n.dot(ab.cross(ap));  // of a, b and p's projection: C's weight
  if (area_c <= 0 && d1 >= 0 && d3 <= 0) {
    const double s = safe_ratio(d1, d1 - d3);
    *weights = V3(1 - s, s, 0);
    return a + s * ab;
  }
  const V3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    *weights = V3(0, 0, 1);
    return c;
  }
  const double area_b = n.dot(ap.cross(ac));  // of a, p's projection and c: B's weight
  if (area_b <= 0 && d2 >= 0 && d6 <= 0) {
    const double s = safe_ratio(d2, d2 - d6);
    *weights = V3(1 - s, 0, s);
    return a + s * ac;
  }
  const V3 bc = c - b;
  const double area_a = n.dot(bc.cross(bp));  // of b, c and p's projection: A's weight
  const double along_bc = d4 - d3, along_cb = d5 - d6;
  if (area_a <= 0 && along_bc >= 0 && along_cb >= 0) {
    const double s = safe_ratio(along_bc, along_bc + along_cb);
    *weights = V3(0, 1 - s, s);
    return b + s * bc;
  }
  const double wa = std::max(area_a, 0.0), wb = std::max(area_b, 0.0), wc = std::max(area_c, 0.0);
  const double sum = wa + wb + wc;
  if (!(sum > 0)) return closest_on_flat_triangle(a, b, c, p, weights);
  const double v = wb / sum, w = wc / sum;
  *weights = V3(1 - v - w, v, w);
  return a + v * ab + w * ac;
}

}  // namespace

// Top-down construction into a TriangleBvh's arrays (triangle_bvh.h is its friend).
class TriangleBvhBuilder {
 public:
  struct Item {
    Box box;
    V3 centroid;  // of the box
    int32_t triangle;
  };

  TriangleBvhBuilder(TriangleBvh& bvh, std::vector<Item> items) : bvh_(bvh), items_(std::move(items)) {}

  void build() {
    bvh_.nodes_.reserve(2 * items_.size());
    bvh_.corners_.reserve(items_.size());
    build_node(0, static_cast<int32_t>(items_.size()), 0);
    if (max_depth_ >= kStackSize) throw InternalError("TriangleBvh: hierarchy deeper than its query stack");
  }

 private:
  void build_node(int32_t begin, int32_t end, int depth) {
    max_depth_ = std::max(max_depth_, depth);
    const int32_t index = static_cast<int32_t>(bvh_.nodes_.size());
    bvh_.nodes_.emplace_back();
    Box box, centroids;
    for (int32_t i = begin; i < end; ++i) {
      box.grow(items_[i].box);
      centroids.grow(items_[i].centroid);
    }
    for (int k = 0; k < 3; ++k) {
      bvh_.nodes_[index].lo[k] = box.lo[k];
      bvh_.nodes_[index].hi[k] = box.hi[k];
    }
    const int32_t count = end - begin;
    if (count <= 1) return make_leaf(index, begin, end);

    int axis = 0;
    const V3 extent = centroids.hi - centroids.lo;
    if (extent.y() > extent[axis]) axis = 1;
    if (extent.z() > extent[axis]) axis = 2;

    int32_t middle = -1;
    if (extent[axis] > 0 && depth < kSahDepth) {
      middle = sah_split(begin, end, axis, centroids.lo[axis], extent[axis], box.half_area());
    } else if (count <= kLeafSize) {
      return make_leaf(index, begin, end);
    }
    if (middle == begin) return make_leaf(index, begin, end);  // the SAH prefers a leaf
    if (middle < 0) {
      middle = begin + count / 2;
      std::nth_element(items_.begin() + begin, items_.begin() + middle, items_.begin() + end,
                       [axis](const Item& x, const Item& y) {
                         if (x.centroid[axis] != y.centroid[axis]) return x.centroid[axis] < y.centroid[axis];
                         return x.triangle < y.triangle;
                       });
    }
    build_node(begin, middle, depth + 1);
    bvh_.nodes_[index].offset = static_cast<int32_t>(bvh_.nodes_.size());
    bvh_.nodes_[index].count = 0;
    build_node(middle, end, depth + 1);
  }

  // Partitions [begin, end) at the cheapest bin boundary and returns the first item of the
  // right side; begin when the node is small enough for a leaf and a leaf is cheaper.
  int32_t sah_split(int32_t begin, int32_t end, int axis, double lo, double extent, double parent_area) {
    const double scale = kBins / extent;
    auto bin_of = [&](const Item& item) {
      return std::min(kBins - 1, static_cast<int>((item.centroid[axis] - lo) * scale));
    };
    Box bin_box[kBins];
    int32_t bin_count[kBins] = {};
    for (int32_t i = begin; i < end; ++i) {
      const int bin = bin_of(items_[i]);
      bin_box[bin].grow(items_[i].box);
      ++bin_count[bin];
    }
    // right_cost[b]: area x count of bins b.. kBins-1.
    double right_cost[kBins];
    Box right;
    int32_t right_count = 0;
    for (int b = kBins - 1; b > 0; --b) {
      right.grow(bin_box[b]);
      right_count += bin_count[b];
      right_cost[b] = right.half_area() * right_count;
    }
    Box left;
    int32_t left_count = 0;
    double best_cost = kInf;
    int best_bin = -1;
    for (int b = 1; b < kBins; ++b) {
      left.grow(bin_box[b - 1]);
      left_count += bin_count[b - 1];
      if (left_count == 0 || left_count == end - begin) continue;
      const double cost = left.half_area() * left_count + right_cost[b];
      if (cost < best_cost) {
        best_cost = cost;
        best_bin = b;
      }
    }
    // The lowest and highest centroids fall in the first and last bins, so some boundary
    // always leaves both sides non-empty.
    if (best_bin < 0) throw InternalError("TriangleBvh: no bin boundary splits the node");
    const int32_t count = end - begin;
    // Costs in units of one triangle test per unit area; a box test costs about as much.
    if (count <= kLeafSize && count * parent_area <= parent_area + best_cost) return begin;
    const auto split = std::partition(items_.begin() + begin, items_.begin() + end,
                                      [&](const Item& item) { return bin_of(item) < best_bin; });
    return static_cast<int32_t>(split - items_.begin());
  }

  void make_leaf(int32_t index, int32_t begin, int32_t end) {
    TriangleBvh::Node& node = bvh_.nodes_[index];
    node.offset = static_cast<int32_t>(bvh_.corners_.size());
    node.count = end - begin;
    for (int32_t i = begin; i < end; ++i) {
      const int32_t t = items_[i].triangle;
      const auto& tri = bvh_.triangles_[t];
      TriangleBvh::LeafTriangle leaf;
      leaf.a = bvh_.positions_[tri[0]];
      leaf.b = bvh_.positions_[tri[1]];
      leaf.c = bvh_.positions_[tri[2]];
      leaf.triangle = t;
      leaf.normal = unit_normal_or_zero(leaf.a, leaf.b, leaf.c);
      leaf.flat = leaf.normal == V3::Zero();
      bvh_.corners_.push_back(leaf);
    }
  }

  TriangleBvh& bvh_;
  std::vector<Item> items_;
  int max_depth_ = 0;
};

TriangleBvh::TriangleBvh(std::vector<V3> positions, std::vector<std::array<int32_t, 3>> triangles)
    : positions_(std::move(positions)), triangles_(std::move(triangles)) {
  if (triangles_.size() > static_cast<size_t>(std::numeric_limits<int32_t>::max() / 2))
    throw InternalError("TriangleBvh: too many triangles (" + std::to_string(triangles_.size()) + ")");
  const int64_t vertex_count = static_cast<int64_t>(positions_.size());
  std::vector<TriangleBvhBuilder::Item> items(triangles_.size());
  for (size_t t = 0; t < triangles_.size(); ++t) {
    Box box;
    for (int corner = 0; corner < 3; ++corner) {
      const int32_t v = triangles_[t][corner];
      if (v < 0 || v >= vertex_count)
        throw InternalError("TriangleBvh: triangle " + std::to_string(t) + " corner " + std::to_string(corner) +
                            " is vertex " + std::to_string(v) + " of " + std::to_string(vertex_count));
      if (!positions_[v].allFinite())
        throw InternalError("TriangleBvh: triangle " + std::to_string(t) + " uses vertex " + std::to_string(v) +
                            ", whose position is not finite");
      box.grow(positions_[v]);
    }
    items[t].box = box;
    items[t].centroid = 0.5 * (box.lo + box.hi);
    items[t].triangle = static_cast<int32_t>(t);
  }
  if (items.empty()) return;
  TriangleBvhBuilder(*this, std::move(items)).build();
}

bool TriangleBvh::empty() const { return nodes_.empty(); }

Eigen::Vector3d TriangleBvh::face_normal(int triangle) const {
  if (triangle < 0 || static_cast<size_t>(triangle) >= triangles_.size())
    throw InternalError("TriangleBvh::face_normal: no triangle " + std::to_string(triangle));
  const auto& tri = triangles_[triangle];
  return unit_normal_or_zero(positions_[tri[0]], positions_[tri[1]], positions_[tri[2]]);
}

namespace {

struct Ray {
  V3 origin, direction;
  double inverse[3];
  bool parallel[3];  // direction 0 (or so small its inverse overflows) along that axis
};

// Whether the ray meets the box within [t_lo, t_hi]; *t_enter, the first such t.
bool ray_meets_box(const double lo[3], const double hi[3], const Ray& ray, double t_lo, double t_hi,
                   double* t_enter) {
  for (int k = 0; k < 3; ++k) {
    if (ray.parallel[k]) {
      if (ray.origin[k] < lo[k] || ray.origin[k] > hi[k]) return false;
      continue;
    }
    double near = (lo[k] - ray.origin[k]) * ray.inverse[k];
    double far = (hi[k] - ray.origin[k]) * ray.inverse[k];
    if (near > far) std::swap(near, far);
    near -= std::abs(near) * kSlabWidening;
    far += std::abs(far) * kSlabWidening;
    t_lo = std::max(t_lo, near);
    t_hi = std::min(t_hi, far);
  }
  *t_enter = t_lo;
  return t_lo <= t_hi;
}

// Möller–Trumbore: solves o + t d = A + u (B - A) + v (C - A) by Cramer's rule.
bool ray_meets_triangle(const V3& a, const V3& b, const V3& c, const Ray& ray, double* t, double* u,
                        double* v) {
  const V3 e1 = b - a, e2 = c - a;
  const V3 p = ray.direction.cross(e2);
  const double det = e1.dot(p);
  // Past this the reciprocal stays finite: u and v, compared below, are never NaN.
  if (!(std::abs(det) >= std::numeric_limits<double>::min())) return false;
  const double inverse_det = 1 / det;
  const V3 s = ray.origin - a;
  const double uu = s.dot(p) * inverse_det;
  if (!(uu >= 0 && uu <= 1)) return false;
  const V3 q = s.cross(e1);
  const double vv = ray.direction.dot(q) * inverse_det;
  if (!(vv >= 0 && uu + vv <= 1)) return false;
  const double tt = e2.dot(q) * inverse_det;
  if (!std::isfinite(tt)) return false;
  *t = tt;
  *u = uu;
  *v = vv;
  return true;
}

double box_distance2(const double lo[3], const double hi[3], const V3& p) {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double outside = std::max({lo[k] - p[k], 0.0, p[k] - hi[k]});
    d2 += outside * outside;
  }
  return d2;
}

}  // namespace

bool TriangleBvh::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double t_max,
                            TriangleHit* hit) const {
  if (nodes_.empty() || !(t_min <= t_max)) return false;
  Ray ray;
  ray.origin = o;
  ray.direction = d;
  for (int k = 0; k < 3; ++k) {
    ray.inverse[k] = 1 / d[k];
    ray.parallel[k] = !std::isfinite(ray.inverse[k]);
  }

  struct Pending {
    int32_t node;
    double t_enter;
  };
  Pending stack[kStackSize];
  int depth = 0;
  double best_t = t_max;
  bool found = false;
  TriangleHit best;

  double t_enter;
  if (!ray_meets_box(nodes_[0].lo, nodes_[0].hi, ray, t_min, best_t, &t_enter)) return false;
  int32_t current = 0;
  for (;;) {
    const Node& node = nodes_[current];
    if (node.count > 0) {
      for (int32_t i = node.offset; i < node.offset + node.count; ++i) {
        const LeafTriangle& tri = corners_[i];
        if (tri.flat) continue;
        double t, u, v;
        if (!ray_meets_triangle(tri.a, tri.b, tri.c, ray, &t, &u, &v)) continue;
        if (t < t_min || (found ? t >= best_t : t > best_t)) continue;
        if (!hit) return true;
        found = true;
        best_t = t;
        best.triangle = tri.triangle;
        best.t = t;
        best.u = u;
        best.v = v;
      }
    } else {
      const int32_t left = current + 1, right = node.offset;
      double t_left, t_right;
      const bool meets_left = ray_meets_box(nodes_[left].lo, nodes_[left].hi, ray, t_min, best_t, &t_left);
      const bool meets_right = ray_meets_box(nodes_[right].lo, nodes_[right].hi, ray, t_min, best_t, &t_right);
      if (meets_left && meets_right) {
        const bool left_first = t_left <= t_right;
        stack[depth++] = left_first ? Pending{right, t_right} : Pending{left, t_left};
        current = left_first ? left : right;
        continue;
      }
      if (meets_left || meets_right) {
        current = meets_left ? left : right;
        continue;
      }
    }
    bool resumed = false;
    while (depth > 0) {
      const Pending pending = stack[--depth];
      if (pending.t_enter <= best_t) {
        current = pending.node;
        resumed = true;
        break;
      }
    }
    if (!resumed) break;
  }
  if (found) *hit = best;
  return found;
}

ClosestPoint TriangleBvh::closest_point(const Eigen::Vector3d& p, double max_distance) const {
  return closest_point_among(p, max_distance, nullptr);
}

ClosestPoint TriangleBvh::closest_facing_point(const Eigen::Vector3d& p, const Eigen::Vector3d& facing,
                                               double max_distance) const {
  return closest_point_among(p, max_distance, &facing);
}

ClosestPoint TriangleBvh::closest_point_among(const Eigen::Vector3d& p, double max_distance,
                                              const Eigen::Vector3d* facing) const {
  ClosestPoint result;
  result.distance = kInf;
  if (nodes_.empty() || !(max_distance >= 0)) return result;

  struct Pending {
    int32_t node;
    double distance2;
  };
  Pending stack[kStackSize];
  int depth = 0;
  double best_d2 = max_distance * max_distance;
  bool found = false, best_is_flat = false;
  // Whether something at squared distance d2 may still win: a tie wins only over a
  // zero-area triangle (so that face_normal of the answer is not zero where it can help).
  auto may_win = [&](double d2) { return found && !best_is_flat ? d2 < best_d2 : d2 <= best_d2; };

  if (!may_win(box_distance2(nodes_[0].lo, nodes_[0].hi, p))) return result;
  int32_t current = 0;
  for (;;) {
    const Node& node = nodes_[current];
    if (node.count > 0) {
      for (int32_t i = node.offset; i < node.offset + node.count; ++i) {
        const LeafTriangle& tri = corners_[i];
        if (facing && !(tri.normal.dot(*facing) > 0)) continue;
        V3 weights;
        const V3 q = tri.flat ? closest_on_flat_triangle(tri.a, tri.b, tri.c, p, &weights)
                              : closest_on_triangle(tri.a, tri.b, tri.c, tri.normal, p, &weights);
        const double d2 = (p - q).squaredNorm();
        if (!(d2 < best_d2 || (d2 == best_d2 && (!found || (best_is_flat && !tri.flat))))) continue;
        found = true;
        best_is_flat = tri.flat;
        best_d2 = d2;
        result.triangle = tri.triangle;
        result.point = q;
        result.barycentric = weights;
      }
    } else {
      const int32_t left = current + 1, right = node.offset;
      const double d_left = box_distance2(nodes_[left].lo, nodes_[left].hi, p);
      const double d_right = box_distance2(nodes_[right].lo, nodes_[right].hi, p);
      const bool visit_left = may_win(d_left), visit_right = may_win(d_right);
      if (visit_left && visit_right) {
        const bool left_first = d_left <= d_right;
        stack[depth++] = left_first ? Pending{right, d_right} : Pending{left, d_left};
        current = left_first ? left : right;
        continue;
      }
      if (visit_left || visit_right) {
        current = visit_left ? left : right;
        continue;
      }
    }
    bool resumed = false;
    while (depth > 0) {
      const Pending pending = stack[--depth];
      if (may_win(pending.distance2)) {
        current = pending.node;
        resumed = true;
        break;
      }
    }
    if (!resumed) break;
  }
  if (!found) return result;
  result.distance = (p - result.point).norm();
  return result;
}

}  // namespace skelseg
