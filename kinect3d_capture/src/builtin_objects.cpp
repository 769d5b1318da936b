#include "kinect3d_capture/builtin_objects.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include "kinect3d_capture/error.h"

namespace kinect3d {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Print resolution of the built-ins: 0.8 mm per texel, about half a pixel at 0.8 m (1.5 mm), so the
/// bilinear lookup of the (slightly pre-blurred) print does not alias.
constexpr float kTexel = 0.0008f;
constexpr int kPrintSize = 1024;
/// Largest triangle edge of the built-ins (metres).
constexpr float kMaxEdge = 0.005f;

/// Print colours: no greens, so that the green-screen segmentation never mistakes the print for the
/// backdrop, and none darker than ~0.15 albedo (dark drop-outs are for genuinely dark objects).
const std::vector<cv::Scalar>& palette() {
  static const std::vector<cv::Scalar> colors = {
      {200, 30, 35}, {235, 120, 20},  {245, 200, 30}, {30, 60, 170},  {110, 40, 150}, {220, 60, 140},
      {70, 45, 45},  {250, 250, 245}, {140, 80, 40},  {20, 120, 200}, {180, 20, 90},  {60, 50, 110},
  };
  return colors;
}

int segmentsFor(float length) { return std::max(1, static_cast<int>(std::ceil(length / kMaxEdge))); }

/// Adds a planar grid o + s * a + t * b (s, t in [0, 1]); normal a x b faces outwards. UVs run from
/// uv0 along the texel axes so the print is upright with image v = -b when `flip_v`.
void addGrid(TriangleMesh* m, const Eigen::Vector3f& o, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
             const Eigen::Vector2f& uv0) {
  const int nu = segmentsFor(a.norm()), nv = segmentsFor(b.norm());
  const int base = static_cast<int>(m->vertices.size());
  std::vector<Eigen::Vector2f> uv;
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      const float s = static_cast<float>(i) / nu, t = static_cast<float>(j) / nv;
      m->vertices.push_back(o + s * a + t * b);
      // Image v runs downwards while t runs along b (upwards on side faces): v = (1 - t) * |b|.
      uv.emplace_back(uv0.x() + s * a.norm() / kTexel, uv0.y() + (1.0f - t) * b.norm() / kTexel);
    }
  }
  auto id = [&](int i, int j) { return base + j * (nu + 1) + i; };
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const int v00 = id(i, j), v10 = id(i + 1, j), v01 = id(i, j + 1), v11 = id(i + 1, j + 1);
      m->triangles.emplace_back(v00, v10, v11);
      m->corner_uvs.push_back({uv[v00 - base], uv[v10 - base], uv[v11 - base]});
      m->triangles.emplace_back(v00, v11, v01);
      m->corner_uvs.push_back({uv[v00 - base], uv[v11 - base], uv[v01 - base]});
    }
  }
}

/// Surface of revolution around z: radius r(t) and height z(t) along a profile t in [0, 1], swept
/// through 360 degrees. The side is printed with the print's region starting at uv0 (u along the arc);
/// `outward` selects the winding (false for the inner wall of the mug). `fixed_uv`, when set, maps every
/// corner to one texel (a plain-colour patch of the print).
void addRevolution(TriangleMesh* m, const std::vector<Eigen::Vector2f>& profile_rz, bool outward,
                   const Eigen::Vector2f& uv0, const Eigen::Vector2f* fixed_uv) {
  float max_r = 0.0f;
  for (const auto& p : profile_rz) max_r = std::max(max_r, p.x());
  const int nseg = std::max(12, segmentsFor(static_cast<float>(2.0 * kPi) * max_r));
  const int rows = static_cast<int>(profile_rz.size());
  const int base = static_cast<int>(m->vertices.size());
  std::vector<Eigen::Vector2f> uv;
  float arc_along_profile = 0.0f;
  for (int j = 0; j < rows; ++j) {
    if (j > 0) arc_along_profile += (profile_rz[j] - profile_rz[j - 1]).norm();
    for (int i = 0; i <= nseg; ++i) {
      const double phi = 2.0 * kPi * i / nseg;
      const float r = profile_rz[j].x();
      m->vertices.emplace_back(r * std::cos(phi), r * std::sin(phi), profile_rz[j].y());
      uv.emplace_back(uv0.x() + static_cast<float>(phi) * max_r / kTexel, uv0.y() + arc_along_profile / kTexel);
    }
  }
  auto id = [&](int i, int j) { return base + j * (nseg + 1) + i; };
  for (int j = 0; j + 1 < rows; ++j) {
    for (int i = 0; i < nseg; ++i) {
      int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      // Profile runs top to bottom for outer walls: (phi, -z) gives an outward normal with this order.
      Eigen::Vector3i t1(a, d, c), t2(a, c, b);
      if (!outward) {
        t1 = Eigen::Vector3i(a, c, d);
        t2 = Eigen::Vector3i(a, b, c);
      }
      for (const auto& t : {t1, t2}) {
        const Eigen::Vector3f &p0 = m->vertices[t[0]], &p1 = m->vertices[t[1]], &p2 = m->vertices[t[2]];
        if ((p1 - p0).cross(p2 - p0).squaredNorm() < 1e-18f) continue;  // the centre of a disc
        m->triangles.push_back(t);
        if (fixed_uv) {
          m->corner_uvs.push_back({*fixed_uv, *fixed_uv, *fixed_uv});
        } else {
          m->corner_uvs.push_back({uv[t[0] - base], uv[t[1] - base], uv[t[2] - base]});
        }
      }
    }
  }
}

/// Profile from (r0, z0) to (r1, z1) in steps of at most kMaxEdge.
std::vector<Eigen::Vector2f> line(float r0, float z0, float r1, float z1) {
  const Eigen::Vector2f a(r0, z0), b(r1, z1);
  const int n = segmentsFor((b - a).norm());
  std::vector<Eigen::Vector2f> p;
  for (int k = 0; k <= n; ++k) p.push_back(a + (b - a) * (static_cast<float>(k) / n));
  return p;
}

/// A disc at height z, facing up (+z) or down, printed by planar projection centred on uv_centre.
void addDisc(TriangleMesh* m, float radius, float z, bool up, const Eigen::Vector2f& uv_centre,
             const Eigen::Vector2f* fixed_uv) {
  const std::vector<Eigen::Vector2f> profile = up ? line(0.0f, z, radius, z) : line(radius, z, 0.0f, z);
  const size_t first = m->triangles.size();
  addRevolution(m, profile, true, Eigen::Vector2f::Zero(), fixed_uv);
  if (fixed_uv) return;
  for (size_t t = first; t < m->triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& v = m->vertices[m->triangles[t][k]];
      m->corner_uvs[t][k] = uv_centre + Eigen::Vector2f(v.x(), -v.y()) / kTexel;
    }
  }
}

/// Paints a plain patch into the print and returns the texel at its centre.
Eigen::Vector2f plainPatch(cv::Mat* print, int x, int y, const cv::Scalar& color) {
  cv::rectangle(*print, cv::Rect(x, y, 16, 16), color, cv::FILLED);
  return Eigen::Vector2f(x + 8.0f, y + 8.0f);
}

uint64_t mix(uint64_t x) {  // splitmix64 finaliser
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace

cv::Mat makeProceduralPrint(int size, uint64_t seed) {
  std::mt19937_64 rng(mix(seed));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const auto& colors = palette();
  auto color = [&]() { return colors[static_cast<size_t>(unit(rng) * colors.size()) % colors.size()]; };

  cv::Mat print(size, size, CV_8UC3, cv::Scalar(240, 228, 205));
  const double area = static_cast<double>(size) * size;
  // Large soft bands first (label-like layout), then mid-size shapes, then text and small dots on top.
  for (int k = 0; k < static_cast<int>(area / 150000) + 1; ++k) {
    const int y = static_cast<int>(uniform(0, size)), h = static_cast<int>(uniform(size * 0.03, size * 0.12));
    cv::rectangle(print, cv::Rect(0, y, size, h), color(), cv::FILLED);
  }
  for (int k = 0; k < static_cast<int>(area / 1200); ++k) {
    const cv::Point c(static_cast<int>(uniform(0, size)), static_cast<int>(uniform(0, size)));
    const int r = static_cast<int>(uniform(3, 20));
    switch (static_cast<int>(uniform(0, 4))) {
      case 0:
        cv::circle(print, c, r, color(), cv::FILLED, cv::LINE_AA);
        break;
      case 1:
        cv::rectangle(print, cv::Rect(c.x, c.y, r * 2, static_cast<int>(uniform(3, 2.0 * r))), color(), cv::FILLED);
        break;
      case 2: {
        const cv::Point d(c.x + static_cast<int>(uniform(-40, 40)), c.y + static_cast<int>(uniform(-40, 40)));
        cv::line(print, c, d, color(), static_cast<int>(uniform(2, 6)), cv::LINE_AA);
        break;
      }
      default:
        cv::ellipse(print, c, cv::Size(r, r / 2 + 2), uniform(0, 180), 0, 360, color(), cv::FILLED, cv::LINE_AA);
    }
  }
  static const char kLetters[] = "ABCDEFGHJKLMNPQRSTUVWXYZ0123456789&%#@";
  for (int k = 0; k < static_cast<int>(area / 3000); ++k) {
    std::string word;
    const int n = static_cast<int>(uniform(2, 7));
    for (int i = 0; i < n; ++i) word += kLetters[static_cast<size_t>(uniform(0, sizeof(kLetters) - 1))];
    const cv::Point at(static_cast<int>(uniform(-20, size)), static_cast<int>(uniform(10, size + 10)));
    const double scale = uniform(0.4, 1.6);
    cv::putText(print, word, at, cv::FONT_HERSHEY_DUPLEX, scale, color(), std::max(1, static_cast<int>(scale * 1.6)),
                cv::LINE_AA);
  }
  for (int k = 0; k < static_cast<int>(area / 4000); ++k) {
    cv::circle(print, cv::Point(static_cast<int>(uniform(0, size)), static_cast<int>(uniform(0, size))),
               static_cast<int>(uniform(1, 4)), color(), cv::FILLED, cv::LINE_AA);
  }
  // Anti-aliasing: the renderer samples bilinearly at about two texels per pixel.
  cv::GaussianBlur(print, print, cv::Size(0, 0), 0.7);
  return print;
}

TriangleMesh makeBiscuitBox(uint64_t seed) {
  const float w = 0.16f, d = 0.06f, h = 0.22f;
  TriangleMesh m;
  m.texture = makeProceduralPrint(kPrintSize, seed * 7 + 1);
  const float x0 = -w / 2, y0 = -d / 2;
  const Eigen::Vector3f X(w, 0, 0), Y(0, d, 0), Z(0, 0, h);
  // Faces (outward normal = first x second axis) laid out side by side on the print.
  const float W = w / kTexel, D = d / kTexel, H = h / kTexel;
  addGrid(&m, {x0, y0, 0}, X, Z, {0, 0});                    // front  (-y)
  addGrid(&m, {x0 + w, y0, 0}, Y, Z, {W + 4, 0});            // right  (+x)
  addGrid(&m, {x0 + w, y0 + d, 0}, -X, Z, {W + D + 8, 0});   // back   (+y)
  addGrid(&m, {x0, y0 + d, 0}, -Y, Z, {2 * W + D + 12, 0});  // left   (-x)
  addGrid(&m, {x0, y0, h}, X, Y, {0, H + 4});                // top    (+z)
  addGrid(&m, {x0, y0 + d, 0}, X, -Y, {W + 4, H + 4});       // bottom (-z)
  return m;
}

TriangleMesh makeTexturedCylinder(uint64_t seed) {
  const float r = 0.05f, h = 0.14f;
  TriangleMesh m;
  m.texture = makeProceduralPrint(kPrintSize, seed * 7 + 3);
  addRevolution(&m, line(r, h, r, 0.0f), true, {0, 0}, nullptr);
  const float side_v = h / kTexel;
  addDisc(&m, r, h, true, {r / kTexel + 4, side_v + r / kTexel + 8}, nullptr);
  addDisc(&m, r, 0.0f, false, {3 * r / kTexel + 12, side_v + r / kTexel + 8}, nullptr);
  return m;
}

TriangleMesh makePlainCylinder() {
  const float r = 0.05f, h = 0.14f;
  TriangleMesh m;
  addRevolution(&m, line(r, h, r, 0.0f), true, {0, 0}, nullptr);
  addDisc(&m, r, h, true, {0, 0}, nullptr);
  addDisc(&m, r, 0.0f, false, {0, 0}, nullptr);
  m.corner_uvs.clear();  // no texture: one uniform colour, no features at all
  m.uniform_color = Eigen::Vector3f(0.80f, 0.36f, 0.30f);
  m.plain = true;
  return m;
}

TriangleMesh makeMug(uint64_t seed) {
  const float ro = 0.041f, ri = 0.037f, h = 0.098f, floor_z = 0.008f;
  TriangleMesh m;
  m.texture = makeProceduralPrint(kPrintSize, seed * 7 + 5);
  const Eigen::Vector2f white = plainPatch(&m.texture, kPrintSize - 40, kPrintSize - 40, cv::Scalar(245, 245, 240));
  const Eigen::Vector2f glaze = plainPatch(&m.texture, kPrintSize - 20, kPrintSize - 40, cv::Scalar(200, 40, 45));
  addRevolution(&m, line(ro, h, ro, 0.0f), true, {0, 0}, nullptr);     // printed outside
  addRevolution(&m, line(ri, h, ri, floor_z), false, {0, 0}, &white);  // inner wall
  addRevolution(&m, line(ri, h, ro, h), true, {0, 0}, &glaze);         // rim (annulus facing up)
  addDisc(&m, ri, floor_z, true, {0, 0}, &white);                      // inner bottom
  addDisc(&m, ro, 0.0f, false, {0, 0}, &glaze);                        // outer bottom

  // D-shaped handle on +x: a tube of radius 6 mm along a half ellipse whose ends sink into the wall.
  const float tube = 0.006f, reach = 0.030f, half_height = 0.030f, zc = 0.052f;
  const int along = 28, around = 14;
  const int base = static_cast<int>(m.vertices.size());
  for (int j = 0; j <= along; ++j) {
    const double t = kPi * j / along;
    // The ends start just outside the inner wall, so the tube never shows inside the mug.
    const Eigen::Vector3f c(ri + 0.001f + reach * static_cast<float>(std::sin(t)), 0.0f,
                            zc + half_height * static_cast<float>(std::cos(t)));
    const Eigen::Vector3f tangent =
        Eigen::Vector3f(reach * static_cast<float>(std::cos(t)), 0.0f, -half_height * static_cast<float>(std::sin(t)))
            .normalized();
    const Eigen::Vector3f side(0, 1, 0), normal = side.cross(tangent).normalized();
    for (int i = 0; i < around; ++i) {
      const double phi = 2.0 * kPi * i / around;
      m.vertices.push_back(
          c + tube * (static_cast<float>(std::cos(phi)) * normal + static_cast<float>(std::sin(phi)) * side));
    }
  }
  for (int j = 0; j < along; ++j) {
    for (int i = 0; i < around; ++i) {
      const int a = base + j * around + i, b = base + j * around + (i + 1) % around;
      const int c = base + (j + 1) * around + (i + 1) % around, d = base + (j + 1) * around + i;
      m.triangles.emplace_back(a, b, c);
      m.triangles.emplace_back(a, c, d);
      m.corner_uvs.push_back({glaze, glaze, glaze});
      m.corner_uvs.push_back({glaze, glaze, glaze});
    }
  }
  return m;
}

std::vector<std::string> builtinObjectNames() { return {"box", "mug", "cylinder", "plain-cylinder"}; }

TriangleMesh makeBuiltinObject(const std::string& name, uint64_t seed) {
  if (name == "box") return makeBiscuitBox(seed);
  if (name == "mug") return makeMug(seed);
  if (name == "cylinder") return makeTexturedCylinder(seed);
  if (name == "plain-cylinder") return makePlainCylinder();
  std::string known;
  for (const auto& n : builtinObjectNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown built-in object '" + name + "' (known: " + known + ")");
}

void applyProceduralTexture(TriangleMesh* mesh, uint64_t seed, double texel_size) {
  if (mesh->hasVertexColors() || mesh->hasTexture() || mesh->plain) return;
  mesh->texture = makeProceduralPrint(kPrintSize, seed * 7 + 11);
  mesh->corner_uvs.assign(mesh->triangles.size(), {});
  const float inv = static_cast<float>(1.0 / texel_size);
  for (size_t t = 0; t < mesh->triangles.size(); ++t) {
    const auto& tri = mesh->triangles[t];
    const Eigen::Vector3f &a = mesh->vertices[tri[0]], &b = mesh->vertices[tri[1]], &c = mesh->vertices[tri[2]];
    const Eigen::Vector3f n = (b - a).cross(c - a);
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    // Box mapping: drop the dominant axis; each axis reads its own third of the print.
    const int u_axis = (axis + 1) % 3, v_axis = (axis + 2) % 3;
    const Eigen::Vector2f offset(static_cast<float>(axis * kPrintSize / 3), static_cast<float>(axis * kPrintSize / 3));
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& p = mesh->vertices[tri[k]];
      mesh->corner_uvs[t][k] = offset + Eigen::Vector2f(p[u_axis], -p[v_axis]) * inv;
    }
  }
}

}  // namespace kinect3d
