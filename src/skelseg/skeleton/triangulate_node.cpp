#include "skelseg/skeleton/triangulate_node.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "skelseg/core/source_error.h"

namespace skelseg {

namespace {

struct View {
  Eigen::Isometry3d world_to_camera;
  Eigen::Vector2d pixel;       // as clicked (distorted image)
  Eigen::Vector2d normalised;  // undistorted x/z, y/z
};

// Stacked reprojection residuals (px); false when the point is behind a camera.
bool residuals(const std::vector<View>& views, const Intrinsics& k, const Eigen::Vector3d& x,
               Eigen::VectorXd* r) {
  r->resize(2 * views.size());
  for (size_t i = 0; i < views.size(); ++i) {
    Eigen::Vector2d q;
    if (!k.project(views[i].world_to_camera * x, &q)) return false;
    r->segment<2>(2 * i) = q - views[i].pixel;
  }
  return true;
}

}  // namespace

TriangulatedNode triangulate_node(const NodeAnnotation& node, const Scan& scan,
                                  const TriangulationOptions& options) {
  const Intrinsics& k = scan.color_intrinsics;
  std::vector<View> views;
  std::set<int> frames;
  for (const Click& c : node.clicks) {
    if (c.frame < 0 || static_cast<size_t>(c.frame) >= scan.frames.size()) {
      throw input_error_at(c.source, "frame " + std::to_string(c.frame) + " is not in the scan (it has " +
                                         std::to_string(scan.frames.size()) + " frames)");
    }
    View v;
    v.world_to_camera = scan.color_camera_to_world(static_cast<size_t>(c.frame)).inverse();
    v.pixel = c.pixel;
    v.normalised = k.unproject(c.pixel, 1.0).head<2>();
    views.push_back(v);
    frames.insert(c.frame);
  }
  if (views.size() < 2 || frames.size() < 2) {
    throw input_error_at(node.source, "a node needs clicks in at least 2 different frames to be "
                                      "triangulated, got " + std::to_string(frames.size()));
  }

  // Nearly parallel rays: the largest angle between any two clicks' rays.
  double max_angle = 0;
  for (size_t i = 0; i < views.size(); ++i) {
    const Eigen::Vector3d ri = views[i].world_to_camera.linear().transpose() *
                               views[i].normalised.homogeneous().normalized();
    for (size_t j = i + 1; j < views.size(); ++j) {
      const Eigen::Vector3d rj = views[j].world_to_camera.linear().transpose() *
                                 views[j].normalised.homogeneous().normalized();
      max_angle = std::max(max_angle, std::atan2(ri.cross(rj).norm(), ri.dot(rj)));
    }
  }
  const double max_angle_deg = max_angle * 180.0 / M_PI;
  if (max_angle_deg < options.min_ray_angle_deg) {
    std::ostringstream s;
    s << "the clicks' rays are nearly parallel (largest angle " << max_angle_deg << " deg, below "
      << options.min_ray_angle_deg << " deg), so the node's depth is undetermined; click it in "
      << "frames seen from more different directions";
    throw input_error_at(node.source, s.str());
  }

  // Linear DLT: x P3 - P1 = 0, y P3 - P2 = 0 per view, P = [R | t] (normalised camera).
  Eigen::MatrixX4d a(2 * views.size(), 4);
  for (size_t i = 0; i < views.size(); ++i) {
    const Eigen::Matrix<double, 3, 4> p = views[i].world_to_camera.matrix().topRows<3>();
    a.row(2 * i) = views[i].normalised.x() * p.row(2) - p.row(0);
    a.row(2 * i + 1) = views[i].normalised.y() * p.row(2) - p.row(1);
    a.row(2 * i).normalize();
    a.row(2 * i + 1).normalize();
  }
  Eigen::JacobiSVD<Eigen::MatrixX4d> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  Eigen::Vector3d x = h.head<3>() / h.w();
  auto in_front_of_all = [&](const Eigen::Vector3d& p) {
    for (const View& v : views)
      if ((v.world_to_camera * p).z() < options.min_depth) return false;
    return true;
  };
  auto behind_error = [&]() {
    return input_error_at(node.source, "the clicks' rays meet behind (or at) a camera, so the "
                                       "clicks cannot show the same point; check each click's frame");
  };
  if (std::abs(h.w()) < 1e-12 || !x.allFinite() || !in_front_of_all(x)) throw behind_error();

  // Levenberg-Marquardt on the pixel reprojection error.
  Eigen::VectorXd r;
  residuals(views, k, x, &r);
  double cost = r.squaredNorm(), lambda = 1e-3;
  for (int it = 0; it < options.max_iterations; ++it) {
    Eigen::MatrixX3d j(r.size(), 3);
    for (int c = 0; c < 3; ++c) {
      const double step = 1e-7 * std::max(1.0, x.norm());
      Eigen::Vector3d plus = x, minus = x;
      plus[c] += step, minus[c] -= step;
      Eigen::VectorXd rp, rm;
      if (!residuals(views, k, plus, &rp) || !residuals(views, k, minus, &rm)) break;
      j.col(c) = (rp - rm) / (2 * step);
    }
    const Eigen::Matrix3d jtj = j.transpose() * j;
    const Eigen::Vector3d g = j.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::Matrix3d damped = jtj;
      damped.diagonal() *= 1 + lambda;
      const Eigen::Vector3d delta = damped.ldlt().solve(-g);
      const Eigen::Vector3d candidate = x + delta;
      Eigen::VectorXd rc;
      if (in_front_of_all(candidate) && residuals(views, k, candidate, &rc) && rc.squaredNorm() < cost) {
        const bool converged = delta.norm() < 1e-12 * std::max(1.0, x.norm());
        x = candidate, r = rc, cost = rc.squaredNorm(), lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (converged) it = options.max_iterations;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }

  TriangulatedNode out;
  out.position = x;
  for (size_t i = 0; i < views.size(); ++i) out.reprojection_px.push_back(r.segment<2>(2 * i).norm());
  return out;
}

}  // namespace skelseg
