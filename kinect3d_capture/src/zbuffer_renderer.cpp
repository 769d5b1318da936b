#include "kinect3d_capture/zbuffer_renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

/// A clipped-triangle corner: camera-frame position and its barycentric weights in the source triangle.
struct Corner {
  Eigen::Vector3d p;
  Eigen::Vector3d bary;
};

/// Per-pixel record of the nearest surface.
struct Fragment {
  float z = std::numeric_limits<float>::infinity();
  int32_t triangle = -1;
  uint8_t mesh = 255;
  float b1 = 0.0f, b2 = 0.0f;  // perspective-correct barycentrics of corners 1 and 2 in the source triangle
};

/// Sutherland-Hodgman against the plane z = near: keeps the part of the triangle in front of it.
int clipNear(const std::array<Corner, 3>& in, double near, std::array<Corner, 4>* out) {
  int n = 0;
  for (int k = 0; k < 3; ++k) {
    const Corner& a = in[k];
    const Corner& b = in[(k + 1) % 3];
    const bool a_in = a.p.z() >= near, b_in = b.p.z() >= near;
    if (a_in) (*out)[n++] = a;
    if (a_in != b_in) {
      const double s = (near - a.p.z()) / (b.p.z() - a.p.z());
      (*out)[n++] = {a.p + s * (b.p - a.p), a.bary + s * (b.bary - a.bary)};
    }
  }
  return n;
}

Eigen::Vector3f sampleBilinear(const cv::Mat& texture, float u, float v) {
  const int w = texture.cols, h = texture.rows;
  const float x = u - 0.5f, y = v - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  auto wrap = [](int i, int n) { return ((i % n) + n) % n; };
  const int x0 = wrap(static_cast<int>(fx), w), x1 = wrap(static_cast<int>(fx) + 1, w);
  const int y0 = wrap(static_cast<int>(fy), h), y1 = wrap(static_cast<int>(fy) + 1, h);
  auto texel = [&](int xx, int yy) {
    const cv::Vec3b& c = texture.at<cv::Vec3b>(yy, xx);
    return Eigen::Vector3f(c[0], c[1], c[2]);
  };
  const Eigen::Vector3f top = (1 - ax) * texel(x0, y0) + ax * texel(x1, y0);
  const Eigen::Vector3f bottom = (1 - ax) * texel(x0, y1) + ax * texel(x1, y1);
  return ((1 - ay) * top + ay * bottom) / 255.0f;
}

}  // namespace

ZBufferRenderer::ZBufferRenderer(const CameraIntrinsics& intrinsics, const RenderOptions& options)
    : intrinsics_(intrinsics), options_(options) {
  if (!intrinsics_.valid()) throw InputError("ZBufferRenderer: invalid camera intrinsics");
}

void ZBufferRenderer::render(const std::vector<const TriangleMesh*>& meshes,
                             const std::vector<Eigen::Isometry3f>& camera_from_mesh, RenderedImage* out) const {
  if (meshes.size() != camera_from_mesh.size() || meshes.size() > 254) {
    throw InputError("ZBufferRenderer: need one pose per mesh (and at most 254 meshes)");
  }
  const int W = intrinsics_.width, H = intrinsics_.height;
  const double fx = intrinsics_.fx, fy = intrinsics_.fy, cx = intrinsics_.cx, cy = intrinsics_.cy;
  std::vector<Fragment> frags(static_cast<size_t>(W) * H);
  std::vector<std::vector<Eigen::Vector3f>> camera_vertices(meshes.size());

  // Pass 1: visibility. Pixel centres are integer coordinates (ROS / OpenCV convention).
  for (size_t m = 0; m < meshes.size(); ++m) {
    const TriangleMesh& mesh = *meshes[m];
    auto& cv_vertices = camera_vertices[m];
    cv_vertices.resize(mesh.vertices.size());
    for (size_t i = 0; i < mesh.vertices.size(); ++i) cv_vertices[i] = camera_from_mesh[m] * mesh.vertices[i];

    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      std::array<Corner, 3> corners;
      for (int k = 0; k < 3; ++k) {
        corners[k].p = cv_vertices[tri[k]].cast<double>();
        corners[k].bary = Eigen::Vector3d::Unit(k);
      }
      const double zmin = std::min({corners[0].p.z(), corners[1].p.z(), corners[2].p.z()});
      const double zmax = std::max({corners[0].p.z(), corners[1].p.z(), corners[2].p.z()});
      if (zmax < options_.near_plane) continue;
      std::array<Corner, 4> poly;
      int n = 3;
      if (zmin < options_.near_plane) {
        n = clipNear(corners, options_.near_plane, &poly);
      } else {
        std::copy(corners.begin(), corners.end(), poly.begin());
      }
      for (int f = 1; f + 1 < n; ++f) {  // fan over the clipped polygon
        const Corner* c[3] = {&poly[0], &poly[f], &poly[f + 1]};
        double sx[3], sy[3], iz[3];
        for (int k = 0; k < 3; ++k) {
          iz[k] = 1.0 / c[k]->p.z();
          sx[k] = fx * c[k]->p.x() * iz[k] + cx;
          sy[k] = fy * c[k]->p.y() * iz[k] + cy;
        }
        const double area = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
        if (std::abs(area) < 1e-12) continue;
        const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({sx[0], sx[1], sx[2]}))));
        const int x1 = std::min(W - 1, static_cast<int>(std::floor(std::max({sx[0], sx[1], sx[2]}))));
        const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({sy[0], sy[1], sy[2]}))));
        const int y1 = std::min(H - 1, static_cast<int>(std::floor(std::max({sy[0], sy[1], sy[2]}))));
        if (x0 > x1 || y0 > y1) continue;
        const double inv_area = 1.0 / area;
        for (int py = y0; py <= y1; ++py) {
          for (int px = x0; px <= x1; ++px) {
            // Screen-space barycentrics from the edge functions.
            const double w0 = ((sx[1] - px) * (sy[2] - py) - (sx[2] - px) * (sy[1] - py)) * inv_area;
            const double w1 = ((sx[2] - px) * (sy[0] - py) - (sx[0] - px) * (sy[2] - py)) * inv_area;
            const double w2 = 1.0 - w0 - w1;
            if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
            // Perspective-correct depth: 1/z is affine in screen space for a planar triangle.
            const double inv_z = w0 * iz[0] + w1 * iz[1] + w2 * iz[2];
            const double z = 1.0 / inv_z;
            Fragment& frag = frags[static_cast<size_t>(py) * W + px];
            if (z >= frag.z) continue;
            const Eigen::Vector3d bary =
                (w0 * iz[0] * c[0]->bary + w1 * iz[1] * c[1]->bary + w2 * iz[2] * c[2]->bary) * z;
            frag.z = static_cast<float>(z);
            frag.triangle = static_cast<int32_t>(t);
            frag.mesh = static_cast<uint8_t>(m);
            frag.b1 = static_cast<float>(bary.y());
            frag.b2 = static_cast<float>(bary.z());
          }
        }
      }
    }
  }

  // Pass 2: shading of the visible surface only.
  out->depth.create(H, W, CV_32FC1);
  out->rgb.create(H, W, CV_8UC3);
  out->mesh_index.create(H, W, CV_8UC1);
  out->cos_incidence.create(H, W, CV_32FC1);
  out->albedo.create(H, W, CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < H; ++v) {
    float* depth_row = out->depth.ptr<float>(v);
    cv::Vec3b* rgb_row = out->rgb.ptr<cv::Vec3b>(v);
    uint8_t* index_row = out->mesh_index.ptr<uint8_t>(v);
    float* cos_row = out->cos_incidence.ptr<float>(v);
    float* albedo_row = out->albedo.ptr<float>(v);
    for (int u = 0; u < W; ++u) {
      const Fragment& frag = frags[static_cast<size_t>(v) * W + u];
      if (frag.triangle < 0) {
        depth_row[u] = nan;
        rgb_row[u] = cv::Vec3b(0, 0, 0);
        index_row[u] = 255;
        cos_row[u] = 0.0f;
        albedo_row[u] = 0.0f;
        continue;
      }
      const TriangleMesh& mesh = *meshes[frag.mesh];
      const auto& tri = mesh.triangles[frag.triangle];
      const auto& cam = camera_vertices[frag.mesh];
      const float b0 = 1.0f - frag.b1 - frag.b2;
      const Eigen::Vector3f point = intrinsics_.backProject(static_cast<float>(u), static_cast<float>(v), frag.z);
      const Eigen::Vector3f ray = point.normalized();
      Eigen::Vector3f normal = (cam[tri[1]] - cam[tri[0]]).cross(cam[tri[2]] - cam[tri[0]]).normalized();
      if (normal.dot(ray) > 0.0f) normal = -normal;  // two-sided: open meshes and inconsistent winding

      Eigen::Vector3f albedo = mesh.uniform_color;
      if (mesh.hasTexture()) {
        const auto& uv = mesh.corner_uvs[frag.triangle];
        const Eigen::Vector2f p = b0 * uv[0] + frag.b1 * uv[1] + frag.b2 * uv[2];
        albedo = sampleBilinear(mesh.texture, p.x(), p.y());
      } else if (mesh.hasVertexColors()) {
        albedo = b0 * mesh.vertex_colors[tri[0]] + frag.b1 * mesh.vertex_colors[tri[1]] +
                 frag.b2 * mesh.vertex_colors[tri[2]];
      }
      const Eigen::Vector3f to_light = (options_.light_position - point).normalized();
      const float shade = options_.ambient + options_.diffuse * std::max(0.0f, normal.dot(to_light));
      const Eigen::Vector3f color = (albedo * shade * 255.0f).cwiseMax(0.0f).cwiseMin(255.0f);

      depth_row[u] = frag.z;
      rgb_row[u] = cv::Vec3b(static_cast<uint8_t>(color.x() + 0.5f), static_cast<uint8_t>(color.y() + 0.5f),
                             static_cast<uint8_t>(color.z() + 0.5f));
      index_row[u] = frag.mesh;
      cos_row[u] = std::abs(normal.dot(ray));
      albedo_row[u] = std::clamp(0.299f * albedo.x() + 0.587f * albedo.y() + 0.114f * albedo.z(), 0.0f, 1.0f);
    }
  }
}

}  // namespace kinect3d
