#include "skelseg/texture/bake_texture.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "skelseg/core/error.h"
#include "skelseg/io/encode_png.h"
#include "skelseg/render/render_camera_view.h"
#include "skelseg/texture/pack_rectangles.h"

#include <opencv2/imgproc.hpp>

namespace skelseg {

namespace {

struct Chart {
  int32_t frame = -1;                // -1: a fused-colour chart
  std::vector<int32_t> triangles;
  // Photo px (fused: projected metres in texels at texels_per_pixel 1).
  Eigen::Vector2d min = Eigen::Vector2d::Constant(1e30), max = Eigen::Vector2d::Constant(-1e30);
  Eigen::Vector2i size = Eigen::Vector2i::Zero();  // texels, with padding
  Eigen::Vector2i corner = Eigen::Vector2i::Zero();
  Eigen::Vector3d axis_u = Eigen::Vector3d::Zero(), axis_v = Eigen::Vector3d::Zero();  // fused: the plane's axes
};

Eigen::Vector3d barycentric(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            const Eigen::Vector2d& c) {
  const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  if (area == 0) return Eigen::Vector3d(-1, -1, -1);
  const double w0 = ((b.x() - p.x()) * (c.y() - p.y()) - (b.y() - p.y()) * (c.x() - p.x())) / area;
  const double w1 = ((c.x() - p.x()) * (a.y() - p.y()) - (c.y() - p.y()) * (a.x() - p.x())) / area;
  return Eigen::Vector3d(w0, w1, 1 - w0 - w1);
}

void put(cv::Mat& atlas, int x, int y, const Eigen::Vector3f& rgb) {
  cv::Vec3b& out = atlas.at<cv::Vec3b>(y, x);
  for (int k = 0; k < 3; ++k) out[k] = uint8_t(std::clamp(std::lround(rgb[k]), 0l, 255l));
}

// Fills uncovered texels next to covered ones with their covered neighbours' mean, `passes`
// rings outwards, in the atlas's first `rows` rows.
void dilate(cv::Mat& atlas, cv::Mat& covered, int passes, int rows) {
  const int W = atlas.cols, H = std::min(atlas.rows, rows);
  for (int pass = 0; pass < passes; ++pass) {
    cv::Mat next = covered.clone();
    tbb::parallel_for(0, H, [&](int y) {
      for (int x = 0; x < W; ++x) {
        if (covered.at<uint8_t>(y, x)) continue;
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= W || yy >= H || !covered.at<uint8_t>(yy, xx)) continue;
            const cv::Vec3b& p = atlas.at<cv::Vec3b>(yy, xx);
            sum += Eigen::Vector3f(p[0], p[1], p[2]);
            ++n;
          }
        if (n == 0) continue;
        put(atlas, x, y, sum / float(n));
        next.at<uint8_t>(y, x) = 1;
      }
    });
    covered = next;
  }
}

}  // namespace

BakedTexture bake_texture(const Mesh& mesh, const std::vector<TextureView>& views, const BakeTextureOptions& options) {
  for (const TextureView& v : views)
    if (v.color.empty() || v.color.type() != CV_8UC3) throw std::invalid_argument("bake_texture: a view has no RGB photo");
  BakedTexture out;
  const size_t T = mesh.triangles.size();
  out.frames = choose_triangle_frames(mesh, views, options.frames);
  const std::vector<int32_t>& label = out.frames.frame;
  const auto neighbours = triangle_neighbours(mesh.triangles);

  // 2. Charts by flood fill over same-photo neighbours. The triangles no photo sees form
  // charts of their own: neighbours whose normals lie within 60 degrees of the first
  // one's, laid flat by projection along that normal (a nearly flat patch, so the
  // projection rarely folds), with the fused colour.
  std::vector<int32_t> chart_of(T, -1);
  std::vector<Chart> charts;
  const double fused_scale = options.texels_per_pixel > 0 ? 1.0 / (options.fused_texel_m * options.texels_per_pixel) : 0;
  auto face_normal = [&](size_t t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d a = mesh.positions[size_t(tri[0])].cast<double>();
    const Eigen::Vector3d n =
        (mesh.positions[size_t(tri[1])].cast<double>() - a).cross(mesh.positions[size_t(tri[2])].cast<double>() - a);
    return n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d(0, 0, 0);
  };
  for (size_t t = 0; t < T; ++t) {
    if (chart_of[t] >= 0) continue;
    const int32_t id = int32_t(charts.size());
    Chart c;
    c.frame = label[t];
    const Eigen::Vector3d seed_normal = face_normal(t);
    if (c.frame < 0) {
      const Eigen::Vector3d n = seed_normal.squaredNorm() > 0 ? seed_normal : Eigen::Vector3d::UnitY();
      c.axis_u = n.unitOrthogonal();
      c.axis_v = n.cross(c.axis_u);
    }
    std::vector<int32_t> stack = {int32_t(t)};
    chart_of[t] = id;
    while (!stack.empty()) {
      const int32_t s = stack.back();
      stack.pop_back();
      c.triangles.push_back(s);
      for (int32_t n : neighbours[size_t(s)]) {
        if (n < 0 || chart_of[size_t(n)] >= 0 || label[size_t(n)] != c.frame) continue;
        if (c.frame < 0 && face_normal(size_t(n)).dot(seed_normal) < 0.5) continue;
        chart_of[size_t(n)] = id;
        stack.push_back(n);
      }
    }
    charts.push_back(std::move(c));
  }
  for (const Chart& c : charts) {
    if (c.frame >= 0) {
      ++out.charts;
      out.photo_triangles += c.triangles.size();
    } else {
      ++out.fused_charts;
      out.fused_triangles += c.triangles.size();
    }
  }
  {
    std::vector<uint8_t> used(views.size(), 0);
    for (const Chart& c : charts)
      if (c.frame >= 0) used[size_t(c.frame)] = 1;
    for (uint8_t u : used) out.frames_used += u;
  }

  // 3. Nodes: a vertex as one chart sees it, with its colour sample and photo pixel.
  std::unordered_map<uint64_t, int32_t> node_of;
  node_of.reserve(mesh.positions.size() * 2);
  std::vector<std::array<int32_t, 3>> corner_node(T);
  std::vector<Eigen::Vector3f> sample;
  std::vector<Eigen::Vector2d> photo_px;
  std::vector<int32_t> node_vertex;
  for (size_t t = 0; t < T; ++t)
    for (int k = 0; k < 3; ++k) {
      const int32_t v = mesh.triangles[t][size_t(k)];
      const uint64_t key = (uint64_t(uint32_t(chart_of[t])) << 32) | uint32_t(v);
      auto [it, fresh] = node_of.emplace(key, int32_t(sample.size()));
      corner_node[t][size_t(k)] = it->second;
      if (!fresh) continue;
      node_vertex.push_back(v);
      const Chart& c = charts[size_t(chart_of[t])];
      const Eigen::Vector3d p = mesh.positions[size_t(v)].cast<double>();
      if (c.frame < 0) {
        const auto& col = mesh.colors[size_t(v)];
        sample.emplace_back(col[0], col[1], col[2]);
        photo_px.emplace_back(p.dot(c.axis_u) * fused_scale, p.dot(c.axis_v) * fused_scale);
      } else {
        const TextureView& view = views[size_t(c.frame)];
        Eigen::Vector2d px(0, 0);
        view.color_camera.project(view.mesh_to_color * p, &px);
        sample.push_back(sample_bilinear(view.color, px.x(), px.y()));
        photo_px.push_back(px);
      }
    }
  std::vector<std::vector<int32_t>> nodes_of_vertex(mesh.positions.size());
  for (size_t n = 0; n < node_vertex.size(); ++n) nodes_of_vertex[size_t(node_vertex[n])].push_back(int32_t(n));
  std::vector<std::pair<int32_t, int32_t>> seams, edges;
  for (const auto& nodes : nodes_of_vertex)
    for (size_t i = 0; i < nodes.size(); ++i)
      for (size_t j = i + 1; j < nodes.size(); ++j) seams.emplace_back(nodes[i], nodes[j]);
  for (const auto& cn : corner_node)
    for (int k = 0; k < 3; ++k) edges.emplace_back(cn[size_t(k)], cn[size_t((k + 1) % 3)]);
  // Photo charts are levelled among themselves first; the fused-colour charts then follow
  // them (levelled together, the photos' colours were pulled towards the blurred fused ones).
  std::vector<uint8_t> is_fused(sample.size(), 0);
  for (size_t t = 0; t < T; ++t)
    if (charts[size_t(chart_of[t])].frame < 0)
      for (int32_t n : corner_node[t]) is_fused[size_t(n)] = 1;
  std::vector<std::pair<int32_t, int32_t>> photo_seams, photo_edges;
  for (const auto& p : seams)
    if (!is_fused[size_t(p.first)] && !is_fused[size_t(p.second)]) photo_seams.push_back(p);
  for (const auto& p : edges)
    if (!is_fused[size_t(p.first)]) photo_edges.push_back(p);
  std::vector<Eigen::Vector3f> offset =
      level_chart_seams(sample, options.level_seams ? photo_seams : decltype(photo_seams){}, photo_edges, options.seams);
  std::vector<uint8_t> fixed(sample.size());
  for (size_t i = 0; i < fixed.size(); ++i) fixed[i] = uint8_t(!is_fused[i]);
  offset = level_chart_seams(sample, seams, edges, options.seams, &fixed, &offset);
  {  // The median gap between photos (the fused charts follow them): the mean of squares
     // would be the outliers' (occlusion edges, stripes).
    std::vector<double> before, after;
    for (const auto& [i, j] : photo_seams) {
      before.push_back((sample[size_t(i)] - sample[size_t(j)]).norm());
      after.push_back((sample[size_t(i)] + offset[size_t(i)] - sample[size_t(j)] - offset[size_t(j)]).norm());
    }
    auto median = [](std::vector<double>& v) {
      if (v.empty()) return 0.0;
      std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    out.seam_median_before = median(before);
    out.seam_median_after = median(after);
  }

  // 4. Layout: chart rectangles at the largest scale that fits.
  for (Chart& c : charts)
    for (int32_t t : c.triangles)
      for (int32_t n : corner_node[size_t(t)]) {
        c.min = c.min.cwiseMin(photo_px[size_t(n)]);
        c.max = c.max.cwiseMax(photo_px[size_t(n)]);
      }
  const int pad = options.padding_texels;
  double scale = options.texels_per_pixel;
  std::vector<Eigen::Vector2i> corners;
  for (;;) {
    std::vector<Eigen::Vector2i> sizes;
    for (Chart& c : charts) {
      const Eigen::Vector2d extent = (c.max - c.min) * scale;
      c.size = Eigen::Vector2i(int(std::ceil(extent.x())) + 1 + 2 * pad, int(std::ceil(extent.y())) + 1 + 2 * pad);
      sizes.push_back(c.size);
    }
    if (auto packed = pack_rectangles(sizes, options.size)) {
      corners = std::move(*packed);
      break;
    }
    scale *= 0.8;
    if (scale < 0.01 * options.texels_per_pixel)
      throw InputError("config", "/texture/size",
                       std::to_string(options.size) + " texels cannot hold the texture's " + std::to_string(charts.size()) +
                           " charts: raise it");
  }
  out.texels_per_pixel = scale;
  for (size_t i = 0; i < charts.size(); ++i) charts[i].corner = corners[i];

  // 5. Bake.
  cv::Mat atlas(options.size, options.size, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat covered(options.size, options.size, CV_8UC1, cv::Scalar(0));
  MeshTexture& texture = out.texture;
  texture.width = texture.height = options.size;
  texture.corner_uv.assign(T, {});
  const double inv_size = 1.0 / options.size;
  tbb::parallel_for(size_t(0), charts.size(), [&](size_t ci) {
    const Chart& c = charts[ci];
    const cv::Mat* photo = c.frame >= 0 ? &views[size_t(c.frame)].color : nullptr;
    const Eigen::Vector2d origin = c.corner.cast<double>() + Eigen::Vector2d::Constant(pad);
    auto to_atlas = [&](const Eigen::Vector2d& px) { return Eigen::Vector2d((px - c.min) * scale + origin); };
    for (int32_t t : c.triangles) {
      const auto& cn = corner_node[size_t(t)];
      const Eigen::Vector2d a = to_atlas(photo_px[size_t(cn[0])]), b = to_atlas(photo_px[size_t(cn[1])]),
                            d = to_atlas(photo_px[size_t(cn[2])]);
      texture.corner_uv[size_t(t)] = {(a * inv_size).cast<float>(), (b * inv_size).cast<float>(), (d * inv_size).cast<float>()};
      const int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), d.x()})))), x1 = std::min(options.size - 1, int(std::ceil(std::max({a.x(), b.x(), d.x()}))));
      const int y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), d.y()})))), y1 = std::min(options.size - 1, int(std::ceil(std::max({a.y(), b.y(), d.y()}))));
      // Texels whose centre lies inside the triangle, and the texels under its corners
      // and centre: a sliver or a triangle smaller than a texel covers no texel centre,
      // and a viewer sampling it would read the empty atlas (black).
      auto own = [&](int x, int y) {
        const Eigen::Vector2d centre(x + 0.5, y + 0.5);
        const Eigen::Vector3d w = barycentric(centre, a, b, d);
        if (w.minCoeff() >= -1e-9) return true;
        if (covered.at<uint8_t>(y, x)) return false;
        for (const Eigen::Vector2d& q : {a, b, d, Eigen::Vector2d((a + b + d) / 3)})
          if (int(std::floor(q.x())) == x && int(std::floor(q.y())) == y) return true;
        return false;
      };
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          if (!own(x, y)) continue;
          const Eigen::Vector2d centre(x + 0.5, y + 0.5);
          Eigen::Vector3d w = barycentric(centre, a, b, d);
          if (!(w.minCoeff() >= -1e-9)) {  // outside (or degenerate): the nearest point's weights, roughly
            w = w.allFinite() ? Eigen::Vector3d(w.cwiseMax(0.0)) : Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3);
            w = w.sum() > 0 ? Eigen::Vector3d(w / w.sum()) : Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3);
          }
          const Eigen::Vector2d px = (centre - origin) / scale + c.min;
          const Eigen::Vector3f g = float(w[0]) * offset[size_t(cn[0])] + float(w[1]) * offset[size_t(cn[1])] +
                                    float(w[2]) * offset[size_t(cn[2])];
          // A photo chart samples its photo; a fused one interpolates the vertex colours.
          const Eigen::Vector3f base = photo ? sample_bilinear(*photo, px.x(), px.y())
                                             : Eigen::Vector3f(float(w[0]) * sample[size_t(cn[0])] + float(w[1]) * sample[size_t(cn[1])] +
                                                               float(w[2]) * sample[size_t(cn[2])]);
          put(atlas, x, y, base + g);
          covered.at<uint8_t>(y, x) = 1;
        }
    }
  });
  // UVs as the files and the cache store them: multiples of 1/65535 (1/32 texel at 2048).
  for (auto& corners : texture.corner_uv)
    for (Eigen::Vector2f& c : corners)
      for (int a = 0; a < 2; ++a) c[a] = float(std::lround(std::clamp(c[a], 0.0f, 1.0f) * 65535.0f)) / 65535.0f;
  out.atlas_fill = double(cv::countNonZero(covered)) / (double(options.size) * options.size);
  int used_rows = 0;  // the shelves fill the atlas from the top: nothing to fill below them
  for (const Chart& c : charts) used_rows = std::max(used_rows, c.corner.y() + c.size.y());
  dilate(atlas, covered, pad + 1, used_rows + pad + 2);
  cv::Mat bgr;
  cv::cvtColor(atlas, bgr, cv::COLOR_RGB2BGR);
  texture.png = encode_png(bgr);
  out.atlas = std::move(atlas);
  return out;
}

}  // namespace skelseg
