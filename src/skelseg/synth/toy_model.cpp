#include "skelseg/synth/toy_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "skelseg/core/error.h"
#include "skelseg/synth/rigged_toy.h"
#include "skelseg/synth/synth_random.h"

namespace skelseg {

namespace {

using V3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;

SkeletonTree make_tree(const std::vector<std::pair<const char*, const char*>>& nodes) {
  SkeletonTree t;
  for (const auto& n : nodes) t.names.emplace_back(n.first);
  for (const auto& n : nodes) t.parent.push_back(n.second ? t.index_of(n.second) : -1);
  return t;
}

// Builds a toy node by node: positions, radii, and primitives labelled by bone.
class ToyBuilder {
 public:
  explicit ToyBuilder(ToyModel* m) : m_(m) {
    m_->nodes.assign(m_->tree.size(), V3::Zero());
    m_->node_radii.assign(m_->tree.size(), 0.0);
  }
  void node(const std::string& name, const V3& p, double radius) {
    const int i = index(name);
    m_->nodes[i] = p;
    m_->node_radii[i] = radius;
  }
  const V3& at(const std::string& name) const { return m_->nodes[index(name)]; }
  // The bone parent->child, by its child's name.
  int bone(const std::string& child) const {
    const auto bones = m_->tree.bones();
    const int c = index(child);
    for (size_t b = 0; b < bones.size(); ++b)
      if (bones[b].second == c) return static_cast<int>(b);
    throw InternalError("synth: " + child + " is the root, it ends no bone");
  }
  void sphere(const std::string& name, const std::string& child, const V3& c, double r) {
    m_->primitives.push_back(make_sphere(name, bone(child), c, r));
  }
  void cone(const std::string& name, const std::string& child, const V3& a, double ra,
            const V3& b, double rb) {
    m_->primitives.push_back(make_round_cone(name, bone(child), a, ra, b, rb));
  }

 private:
  int index(const std::string& name) const {
    const int i = m_->tree.index_of(name);
    if (i < 0) throw InternalError("synth: no node " + name);
    return i;
  }
  ToyModel* m_;
};

// Finds x in [lo, hi] with f(x) = target for an increasing f, by bisection.
template <class F>
double solve_increasing(F f, double lo, double hi, double target, const char* what) {
  if (!(f(lo) <= target && f(hi) >= target)) {
    throw InternalError(std::string("synth: cannot place ") + what);
  }
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void build_humanoid(ToyModel* m, SynthRng& rng, double G) {
  ToyBuilder t(m);
  const double S = 0.88 * rng.jitter(0.03);  // overall scale
  auto P = [S](double x, double y, double z) { return V3(S * x, S * y, S * z); };
  const double sink = 0.002;  // the feet sink into the slab a little, as a plush does

  // Legs: parallel capsules whose surfaces overlap by kContactOverlap.
  const double rl = G * S * 0.019 * rng.jitter(0.06);
  const double hx = rl - 0.5 * kContactOverlap;
  const double rh = 1.15 * rl;
  t.node("pelvis", P(0, 0.072, 0), G * S * 0.04);
  for (int side : {+1, -1}) {
    const std::string s = side > 0 ? "l_" : "r_";
    t.node(s + "hip", V3(side * hx, S * 0.07, 0), rh);
    t.node(s + "knee", V3(side * hx, S * 0.042, 0), rl);
    t.node(s + "foot", V3(side * hx, rl - sink, S * 0.012), rl);
    t.sphere(s + "hip", s + "hip", t.at(s + "hip"), rh);
    t.cone(s + "thigh", s + "knee", t.at(s + "hip"), rl, t.at(s + "knee"), rl);
    t.cone(s + "shin", s + "foot", t.at(s + "knee"), rl, t.at(s + "foot"), rl);
  }

  // Torso: a round belly, the chest above it, a big head with ears and muzzle.
  const double rb = G * S * 0.045 * rng.jitter(0.05);
  const V3 belly_c = P(0, 0.092, 0.004);
  t.node("spine", P(0, 0.108, 0), G * S * 0.037);
  t.node("neck", P(0, 0.145, 0), G * S * 0.03);
  const double rhead = G * S * 0.043 * rng.jitter(0.06);
  t.node("head", V3(0, S * 0.145 + 0.86 * rhead, S * 0.002), rhead);
  t.sphere("belly", "spine", belly_c, rb);
  t.cone("chest", "neck", t.at("spine"), G * S * 0.037, t.at("neck"), G * S * 0.03);
  const V3 head = t.at("head");
  t.sphere("head", "head", head, rhead);
  const double rear = G * S * 0.014 * rng.jitter(0.1);
  for (int side : {+1, -1}) {
    t.sphere(side > 0 ? "l_ear" : "r_ear", "head",
             head + rhead * V3(side * 0.7, 0.72, -0.1), rear);
  }
  t.sphere("muzzle", "head", head + rhead * V3(0, -0.23, 0.84), G * S * 0.019);

  // Arms hang forward and the paws press on the belly.
  const double rsh = G * S * 0.017, rua = G * S * 0.014, rfa = G * S * 0.013, rwr = G * S * 0.012;
  const double rp = G * S * 0.015 * rng.jitter(0.06);
  const double az = (38.0 + 4.0 * (2 * rng.uniform() - 1)) * kPi / 180.0;
  const double el = -10.0 * kPi / 180.0;
  for (int side : {+1, -1}) {
    const std::string s = side > 0 ? "l_" : "r_";
    t.node(s + "shoulder", V3(side * S * 0.036, S * 0.135, 0), rsh);
    const V3 paw_dir(side * std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el));
    const V3 paw_c = belly_c + paw_dir * (rb + rp - kContactOverlap);
    const V3 elbow_dir = V3(side * 0.93, 0.3, 0.2).normalized();
    const Primitive belly = make_sphere("belly", 0, belly_c, rb);
    // The elbow moves out along elbow_dir until the forearm just overlaps the belly.
    auto forearm_at = [&](double rho) {
      const V3 elbow = belly_c + elbow_dir * rho;
      const V3 fdir = (paw_c - elbow).normalized();
      return make_round_cone("", 0, elbow, rfa, paw_c - 0.5 * rp * fdir, rwr);
    };
    const double rho = solve_increasing(
        [&](double r) { return primitive_gap(forearm_at(r), belly); }, rb, rb + 0.05,
        -kContactOverlap * 2.0 / 3.0, "the forearm");
    const Primitive fa = forearm_at(rho);
    const V3 fdir = (paw_c - fa.a).normalized();
    t.node(s + "elbow", fa.a, rfa);
    t.node(s + "wrist", fa.b, rwr);
    t.node(s + "hand", paw_c + 0.5 * rp * fdir, rp);
    t.sphere(s + "shoulder", s + "shoulder", t.at(s + "shoulder"), rsh);
    t.cone(s + "upper_arm", s + "elbow", t.at(s + "shoulder"), rua, t.at(s + "elbow"), rfa);
    t.cone(s + "forearm", s + "wrist", t.at(s + "elbow"), rfa, t.at(s + "wrist"), rwr);
    t.sphere(s + "paw", s + "hand", paw_c, rp);
  }
}

void build_quadruped(ToyModel* m, SynthRng& rng) {
  ToyBuilder t(m);
  const double S = 0.82 * rng.jitter(0.03);
  auto P = [S](double x, double y, double z) { return V3(S * x, S * y, S * z); };
  const double sink = 0.002;

  // Body along +z (the head end), a short tail up at the back.
  const double rt = S * 0.032 * rng.jitter(0.05);
  t.node("pelvis", P(0, 0.075, -0.04), rt);
  t.node("spine", P(0, 0.078, 0.0), 1.02 * rt);
  t.node("chest", P(0, 0.08, 0.038), 1.05 * rt);
  t.node("neck", P(0, 0.103, 0.063), S * 0.022);
  const double rhead = S * 0.03 * rng.jitter(0.06);
  t.node("head", P(0, 0.125, 0.085), rhead);
  t.node("nose", t.at("head") + V3(0, -S * 0.012, rhead + S * 0.007), S * 0.012);
  t.node("tail_mid", P(0, 0.1, -0.085), S * 0.009);
  t.node("tail_tip", P(0, 0.125, -0.098), S * 0.008);
  t.cone("rump", "spine", t.at("pelvis"), rt, t.at("spine"), 1.02 * rt);
  t.cone("ribs", "chest", t.at("spine"), 1.02 * rt, t.at("chest"), 1.05 * rt);
  t.cone("neck", "neck", t.at("chest"), S * 0.026, t.at("neck"), S * 0.022);
  const V3 head = t.at("head");
  t.sphere("head", "head", head, rhead);
  for (int side : {+1, -1}) {
    t.sphere(side > 0 ? "l_ear" : "r_ear", "head", head + rhead * V3(side * 0.66, 0.85, -0.17),
             S * 0.011);
  }
  t.cone("muzzle", "nose", head + V3(0, -S * 0.006, S * 0.01), S * 0.017, t.at("nose"),
         S * 0.012);
  t.cone("tail_base", "tail_mid", P(0, 0.085, -0.06), S * 0.01, t.at("tail_mid"), S * 0.009);
  t.cone("tail_end", "tail_tip", t.at("tail_mid"), S * 0.009, t.at("tail_tip"), S * 0.008);

  // Legs: capsules, left and right overlapping by kContactOverlap.
  const double rleg = S * 0.014 * rng.jitter(0.06);
  const double hx = rleg - 0.5 * kContactOverlap;
  for (int side : {+1, -1}) {
    const std::string f = side > 0 ? "fl_" : "fr_";
    t.node(f + "shoulder", V3(side * hx, S * 0.058, S * 0.036), S * 0.02);
    t.node(f + "elbow", V3(side * hx, S * 0.034, S * 0.04), rleg);
    t.node(f + "paw", V3(side * hx, rleg - sink, S * 0.044), rleg);
    t.sphere(f + "shoulder", f + "shoulder", t.at(f + "shoulder"), S * 0.02);
    t.cone(f + "upper_leg", f + "elbow", t.at(f + "shoulder"), rleg, t.at(f + "elbow"), rleg);
    t.cone(f + "lower_leg", f + "paw", t.at(f + "elbow"), rleg, t.at(f + "paw"), rleg);
    const std::string b = side > 0 ? "bl_" : "br_";
    t.node(b + "hip", V3(side * hx, S * 0.06, -S * 0.045), S * 0.021);
    t.node(b + "knee", V3(side * hx, S * 0.035, -S * 0.05), rleg);
    t.node(b + "paw", V3(side * hx, rleg - sink, -S * 0.044), rleg);
    t.sphere(b + "hip", b + "hip", t.at(b + "hip"), S * 0.021);
    t.cone(b + "thigh", b + "knee", t.at(b + "hip"), rleg, t.at(b + "knee"), rleg);
    t.cone(b + "lower_leg", b + "paw", t.at(b + "knee"), rleg, t.at(b + "paw"), rleg);
  }
}

}  // namespace

SkeletonTree toy_skeleton(const std::string& kind) {
  if (kind == "humanoid") {
    return make_tree({{"pelvis", nullptr}, {"spine", "pelvis"}, {"neck", "spine"},
                      {"head", "neck"}, {"l_shoulder", "neck"}, {"l_elbow", "l_shoulder"},
                      {"l_wrist", "l_elbow"}, {"l_hand", "l_wrist"}, {"r_shoulder", "neck"},
                      {"r_elbow", "r_shoulder"}, {"r_wrist", "r_elbow"}, {"r_hand", "r_wrist"},
                      {"l_hip", "pelvis"}, {"l_knee", "l_hip"}, {"l_foot", "l_knee"},
                      {"r_hip", "pelvis"}, {"r_knee", "r_hip"}, {"r_foot", "r_knee"}});
  }
  if (kind == "quadruped") {
    return make_tree({{"pelvis", nullptr}, {"spine", "pelvis"}, {"chest", "spine"},
                      {"neck", "chest"}, {"head", "neck"}, {"nose", "head"},
                      {"tail_mid", "pelvis"}, {"tail_tip", "tail_mid"},
                      {"fl_shoulder", "chest"}, {"fl_elbow", "fl_shoulder"},
                      {"fl_paw", "fl_elbow"}, {"fr_shoulder", "chest"},
                      {"fr_elbow", "fr_shoulder"}, {"fr_paw", "fr_elbow"},
                      {"bl_hip", "pelvis"}, {"bl_knee", "bl_hip"}, {"bl_paw", "bl_knee"},
                      {"br_hip", "pelvis"}, {"br_knee", "br_hip"}, {"br_paw", "br_knee"}});
  }
  throw InputError("synth options", "toy",
                   "expected \"humanoid\" or \"quadruped\", got \"" + kind + "\"");
}

ToyModel make_toy_model(const std::string& kind, uint64_t seed, double girth) {
  ToyModel m;
  m.kind = kind;
  m.tree = toy_skeleton(kind);
  SynthRng rng(stream_key(seed, {0x70790001}));
  if (!(girth > 0.5 && girth <= 2.0)) throw InternalError("synth: girth must lie in (0.5, 2]");
  if (kind == "humanoid") {
    build_humanoid(&m, rng, girth);
  } else {
    if (girth != 1.0) throw InternalError("synth: girth is implemented for the humanoid only");
    build_quadruped(&m, rng);
  }
  return m;
}

double toy_sdf(const ToyModel& model, const Eigen::Vector3d& x, int* nearest) {
  if (model.rigged) {
    if (nearest) *nearest = -1;
    const ClosestPoint c = model.rigged->bvh.closest_point(x);
    if (c.triangle < 0) return std::numeric_limits<double>::infinity();
    return (x - c.point).dot(model.rigged->bvh.face_normal(c.triangle)) < 0 ? -c.distance : c.distance;
  }
  double best = std::numeric_limits<double>::infinity();
  int best_i = -1;
  for (size_t i = 0; i < model.primitives.size(); ++i) {
    const double d = primitive_sdf(model.primitives[i], x);
    if (d < best) {
      best = d;
      best_i = static_cast<int>(i);
    }
  }
  if (nearest) *nearest = best_i;
  return best;
}

double slab_sdf(const ToyModel& model, const Eigen::Vector3d& x) {
  const V3 centre = 0.5 * (model.slab_min + model.slab_max);
  const V3 half = 0.5 * (model.slab_max - model.slab_min);
  const V3 q = (x - centre).cwiseAbs() - half;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

const Primitive& find_primitive(const ToyModel& model, const std::string& name) {
  for (const auto& p : model.primitives)
    if (p.name == name) return p;
  throw InternalError("synth: no primitive named " + name);
}

}  // namespace skelseg
