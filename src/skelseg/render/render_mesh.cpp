#include "skelseg/render/render_mesh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace skelseg {

RenderView front_view() { return {-Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY()}; }
RenderView side_view() { return {-Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()}; }
RenderView top_view() { return {-Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitZ()}; }
RenderView turned(const RenderView& view, double yaw) {
  const Eigen::AngleAxisd turn(yaw, Eigen::Vector3d::UnitY());
  return {turn * view.direction, turn * view.up};
}

namespace {

constexpr int kBandRows = 32;

ScreenProjection fit_projection(const std::vector<Eigen::Vector3f>& positions,
                                const RenderView& view, const RenderOptions& options) {
  ScreenProjection proj;
  if (view.direction.norm() < 1e-12) throw std::invalid_argument("render_mesh: zero view direction");
  proj.direction = view.direction.normalized();
  const Eigen::Vector3d up = view.up - view.up.dot(proj.direction) * proj.direction;
  if (up.norm() < 1e-9 * std::max(1.0, view.up.norm()))
    throw std::invalid_argument("render_mesh: the up hint is zero or parallel to the view");
  proj.up = up.normalized();
  proj.right = proj.direction.cross(proj.up);

  Eigen::AlignedBox2d rect;  // (right, up) coordinates, m
  if (options.fit_box) {
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p = options.fit_box->corner(Eigen::AlignedBox3d::CornerType(c));
      rect.extend(Eigen::Vector2d(p.dot(proj.right), p.dot(proj.up)));
    }
  } else {
    for (const auto& pf : positions) {
      const Eigen::Vector3d p = pf.cast<double>();
      rect.extend(Eigen::Vector2d(p.dot(proj.right), p.dot(proj.up)));
    }
  }
  const double room_x = options.width - 2.0 * options.margin;
  const double room_y = options.height - 2.0 * options.margin;
  if (rect.isEmpty()) rect = Eigen::AlignedBox2d(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  const Eigen::Vector2d size = rect.sizes();
  // A flat extent (a line, a point) does not limit the scale; a single point gets 1 px/m.
  constexpr double kTiny = 1e-12;
  const double limit = std::numeric_limits<double>::infinity();
  proj.scale = std::min(size.x() > kTiny ? room_x / size.x() : limit,
                        size.y() > kTiny ? room_y / size.y() : limit);
  if (!std::isfinite(proj.scale)) proj.scale = 1.0;
  const Eigen::Vector2d centre = rect.center();
  proj.offset = Eigen::Vector2d(0.5 * options.width - proj.scale * centre.x(),
                                0.5 * options.height + proj.scale * centre.y());
  return proj;
}

double edge(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

}  // namespace

MeshRender render_mesh(const std::vector<Eigen::Vector3f>& positions,
                       const std::vector<std::array<int32_t, 3>>& triangles,
                       const std::vector<std::array<uint8_t, 3>>& colors,
                       const std::vector<Eigen::Vector3f>& normals, const RenderView& view,
                       const RenderOptions& options) {
  const size_t n = positions.size();
  if (!colors.empty() && colors.size() != n)
    throw std::invalid_argument("render_mesh: colours not parallel to positions");
  if (!normals.empty() && normals.size() != n)
    throw std::invalid_argument("render_mesh: normals not parallel to positions");
  if (options.width < 8 || options.height < 8 || options.margin < 0 ||
      2 * options.margin >= std::min(options.width, options.height))
    throw std::invalid_argument("render_mesh: image of " + std::to_string(options.width) + "x" +
                                std::to_string(options.height) + " with margin " +
                                std::to_string(options.margin) + " leaves no room");

  MeshRender out;
  out.projection = fit_projection(positions, view, options);
  const ScreenProjection& proj = out.projection;
  const int W = options.width, H = options.height;

  std::vector<Eigen::Vector2d> screen(n);
  std::vector<double> depth(n);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 8192), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t v = r.begin(); v != r.end(); ++v) {
      const Eigen::Vector3d p = positions[v].cast<double>();
      screen[v] = proj.to_pixel(p);
      depth[v] = proj.depth(p);
    }
  });

  // Bin the triangles that hold a pixel centre into horizontal bands. Most triangles of a
  // fine mesh hold none (a 174k-vertex toy in 480x480 has ~3 triangles per pixel) and end
  // here, and with options.cull_back_faces so do those facing away. Chunks of triangles
  // are binned in parallel; a band walks the chunks' lists in chunk order, so it sees its
  // triangles in triangle order whatever the thread count. The indices are checked here
  // too: a separate pass over the triangles (memory-bound on these machines) was a third
  // of a render.
  const int bands = (H + kBandRows - 1) / kBandRows;
  const size_t chunk = 16384, chunks = (triangles.size() + chunk - 1) / chunk;
  std::vector<std::vector<std::vector<int32_t>>> chunk_bands(chunks, std::vector<std::vector<int32_t>>(bands));
  std::atomic<bool> bad_index{false};
  tbb::parallel_for(size_t(0), chunks, [&](size_t c) {
    std::vector<std::vector<int32_t>>& lists = chunk_bands[c];
    const size_t t_end = std::min(triangles.size(), (c + 1) * chunk);
    for (size_t t = c * chunk; t < t_end; ++t) {
      const auto& tri = triangles[t];
      // A negative index is a huge unsigned one.
      if (size_t(uint32_t(tri[0])) >= n || size_t(uint32_t(tri[1])) >= n || size_t(uint32_t(tri[2])) >= n) {
        bad_index.store(true, std::memory_order_relaxed);
        continue;
      }
      const Eigen::Vector2d &a = screen[tri[0]], &b = screen[tri[1]], &q = screen[tri[2]];
      // The pixel centres the triangle's box holds (also drops NaN and off-screen).
      const double x_lo = std::ceil(std::min({a.x(), b.x(), q.x()}) - 0.5);
      const double x_hi = std::floor(std::max({a.x(), b.x(), q.x()}) - 0.5);
      if (!(x_lo <= x_hi) || x_hi < 0 || x_lo > W - 1) continue;
      const double y_lo = std::ceil(std::min({a.y(), b.y(), q.y()}) - 0.5);
      const double y_hi = std::floor(std::max({a.y(), b.y(), q.y()}) - 0.5);
      if (!(y_lo <= y_hi) || y_hi < 0 || y_lo > H - 1) continue;
      if (options.cull_back_faces) {
        // Screen y points down: a triangle counter-clockwise as seen by the camera has a
        // negative edge() area here.
        if (!(edge(a, b, q) < 0)) continue;
      }
      // Clamped as doubles before the conversion: a vertex far off screen must not overflow an int.
      const int b0 = int(std::clamp(std::floor(y_lo / kBandRows), 0.0, bands - 1.0));
      const int b1 = int(std::clamp(std::floor(y_hi / kBandRows), 0.0, bands - 1.0));
      for (int band = b0; band <= b1; ++band) lists[band].push_back(int32_t(t));
    }
  });
  if (bad_index.load()) throw std::invalid_argument("render_mesh: triangle index out of range");

  out.depth = cv::Mat(H, W, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  out.image = cv::Mat(H, W, CV_8UC3,
                      cv::Scalar(options.background[2], options.background[1], options.background[0]));
  const Eigen::Vector3d light =
      (-proj.direction + 0.6 * proj.up - 0.4 * proj.right).normalized();
  const Eigen::Vector3d to_camera = -proj.direction;

  // The triangle nearest the camera at each pixel; its weights are recomputed when the
  // pixel is shaded (storing them per pixel cost more in fresh memory than recomputing).
  std::vector<int32_t> owner(size_t(H) * W, -1);
  // Each edge is evaluated from its lower vertex index, so two triangles sharing it get
  // exactly opposite values: a pixel centre on the edge belongs to at least one.
  auto edge_of = [&](int32_t i, int32_t j, const Eigen::Vector2d& p) {
    return i < j ? edge(screen[i], screen[j], p) : -edge(screen[j], screen[i], p);
  };
  struct EdgeFunction {
    double a, b, c;
    double at(double x, double y) const { return a * x + b * y + c; }
  };
  // edge(p, q, r) expanded in r, for the edge's ordered ends p = screen[min], q = screen[max].
  auto edge_function = [&](int32_t i, int32_t j) {
    const Eigen::Vector2d& p = screen[std::min(i, j)];
    const Eigen::Vector2d& q = screen[std::max(i, j)];
    const double a = p.y() - q.y(), b = q.x() - p.x(), c = -(a * p.x() + b * p.y());
    return i < j ? EdgeFunction{a, b, c} : EdgeFunction{-a, -b, -c};
  };
  auto weights = [&](const std::array<int32_t, 3>& tri, double area, const Eigen::Vector2d& p) {
    return Eigen::Vector3d(edge_of(tri[1], tri[2], p) / area, edge_of(tri[2], tri[0], p) / area,
                           edge_of(tri[0], tri[1], p) / area);
  };
  tbb::parallel_for(0, bands, [&](int band) {
    const int row0 = band * kBandRows, row1 = std::min(H, row0 + kBandRows);
    for (const auto& lists : chunk_bands) {
      for (int32_t t : lists[band]) {
        const auto& tri = triangles[t];
        const Eigen::Vector2d &a = screen[tri[0]], &b = screen[tri[1]], &c = screen[tri[2]];
        // The pixel centres the triangle's box holds: most triangles of a fine mesh hold
        // none and end here.
        const double x_lo = std::ceil(std::min({a.x(), b.x(), c.x()}) - 0.5);
        const double x_hi = std::floor(std::max({a.x(), b.x(), c.x()}) - 0.5);
        if (!(x_lo <= x_hi) || x_hi < 0 || x_lo > W - 1) continue;  // also NaN
        const int x0 = int(std::max(0.0, x_lo)), x1 = int(std::min(W - 1.0, x_hi));
        const double y_lo = std::ceil(std::min({a.y(), b.y(), c.y()}) - 0.5);
        const double y_hi = std::floor(std::max({a.y(), b.y(), c.y()}) - 0.5);
        if (!(y_lo <= y_hi) || y_hi < row0 || y_lo > row1 - 1) continue;
        const int y0 = int(std::max(double(row0), y_lo)), y1 = int(std::min(row1 - 1.0, y_hi));
        const double area = edge(a, b, c);
        if (!(std::abs(area) > 1e-12)) continue;  // degenerate on screen (edge-on)
        // The three edge functions as a x + b y + c, each from its edge's lower vertex index
        // (negated exactly for the other orientation, so shared edges still split pixel
        // centres without gaps); inside = all of them on the area's side, no division.
        const EdgeFunction e0 = edge_function(tri[1], tri[2]), e1 = edge_function(tri[2], tri[0]),
                           e2 = edge_function(tri[0], tri[1]);
        const double s = area > 0 ? 1.0 : -1.0, inv_area = 1.0 / area;
        const double d0 = depth[tri[0]], d1 = depth[tri[1]], d2 = depth[tri[2]];
        for (int y = y0; y <= y1; ++y) {
          float* zrow = out.depth.ptr<float>(y);
          const double py = y + 0.5;
          for (int x = x0; x <= x1; ++x) {
            const double px = x + 0.5;
            const double w0 = e0.at(px, py), w1 = e1.at(px, py), w2 = e2.at(px, py);
            if (s * w0 < 0 || s * w1 < 0 || s * w2 < 0) continue;
            const float z = float((w0 * d0 + w1 * d1 + w2 * d2) * inv_area);
            if (!(z < zrow[x])) continue;
            zrow[x] = z;
            owner[size_t(y) * W + x] = t;
          }
        }
      }
    }
    // Shade each covered pixel once.
    for (int y = row0; y < row1; ++y) {
      cv::Vec3b* row = out.image.ptr<cv::Vec3b>(y);
      for (int x = 0; x < W; ++x) {
        const int32_t t = owner[size_t(y) * W + x];
        if (t < 0) continue;
        const auto& tri = triangles[t];
        const Eigen::Vector2d &a = screen[tri[0]], &b = screen[tri[1]], &c = screen[tri[2]];
        const Eigen::Vector3d w = weights(tri, edge(a, b, c), Eigen::Vector2d(x + 0.5, y + 0.5));
        Eigen::Vector3d normal;
        if (!normals.empty()) {
          normal = w[0] * normals[tri[0]].cast<double>() + w[1] * normals[tri[1]].cast<double>() +
                   w[2] * normals[tri[2]].cast<double>();
        } else {
          const Eigen::Vector3d p0 = positions[tri[0]].cast<double>();
          normal = (positions[tri[1]].cast<double>() - p0).cross(positions[tri[2]].cast<double>() - p0);
        }
        if (normal.norm() > 0) normal.normalize();
        if (normal.dot(to_camera) < 0) normal = -normal;  // two-sided
        const double shade = options.ambient + (1.0 - options.ambient) * std::max(0.0, normal.dot(light));
        Eigen::Vector3d rgb(200, 200, 200);
        if (!colors.empty()) {
          rgb.setZero();
          for (int k = 0; k < 3; ++k)
            rgb += w[k] * Eigen::Vector3d(colors[tri[k]][0], colors[tri[k]][1], colors[tri[k]][2]);
        }
        rgb = (rgb * shade).cwiseMax(0.0).cwiseMin(255.0);
        // Rounded half up (as lround: the values are in [0, 255]), without a libm call.
        row[x] = cv::Vec3b(uint8_t(rgb.z() + 0.5), uint8_t(rgb.y() + 0.5), uint8_t(rgb.x() + 0.5));
      }
    }
  });
  return out;
}

}  // namespace skelseg
