#include "kinect3d_modeling/tsdf_volume.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <pcl/conversions.h>
#include <pcl/surface/marching_cubes.h>  // pcl::edgeTable, pcl::triTable

#include "kinect3d_capture/error.h"
#include "kinect3d_registration/partial_cloud.h"

namespace kinect3d {
namespace {

// Cube corners in the order of PCL's tables (MarchingCubes::getNeighborList1D) and the corners of each edge.
const int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}, {0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}};
const int kEdge[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                          {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

}  // namespace

TsdfVolume::TsdfVolume(const TsdfParameters& parameters, const Eigen::Vector3f& min, const Eigen::Vector3f& max)
    : parameters_(parameters) {
  if (!(parameters.voxel_size > 0) || !(parameters.truncation > 0))
    throw InputError("TSDF: voxel size and truncation must be > 0");
  if (!(min.array() <= max.array()).all()) throw InputError("TSDF: empty bounding box");
  const float margin = parameters.truncation + 2 * parameters.voxel_size;
  origin_ = min.array() - margin;
  const Eigen::Vector3f extent = (max - min).array() + 2 * margin;
  dims_ = (extent / parameters.voxel_size).array().ceil().cast<int>() + 1;
  const double voxels = static_cast<double>(dims_.x()) * dims_.y() * dims_.z();
  if (voxels > 4e8) {
    throw InputError("TSDF: " + std::to_string(static_cast<long long>(voxels)) +
                     " voxels (object too large for the voxel size); use a larger voxel");
  }
  const size_t n = static_cast<size_t>(voxels);
  tsdf_.assign(n, 0.f);
  weight_.assign(n, 0.f);
  colour_.assign(n, Eigen::Vector4f::Zero());
  empty_.assign(n, 0);
}

size_t TsdfVolume::memoryBytes() const {
  return tsdf_.size() * (2 * sizeof(float) + sizeof(Eigen::Vector4f) + sizeof(uint8_t));
}

float TsdfVolume::distance(int x, int y, int z) const { return tsdf_[index(x, y, z)]; }

float TsdfVolume::level(size_t i) const {
  if (weight_[i] > 0) return tsdf_[i] / parameters_.truncation;
  return empty_[i] ? 1.f : -1.f;
}

void TsdfVolume::integrate(const RGBDFrame& frame, const ViewSamples& samples, const Eigen::Matrix4d& pose) {
  const Eigen::Matrix4f to_view = pose.inverse().cast<float>();
  const Eigen::Matrix3f R = to_view.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = to_view.topRightCorner<3, 1>();
  const CameraIntrinsics& K = frame.intrinsics;
  const float mu = parameters_.truncation;
  const int cols = samples.depth.cols, rows = samples.depth.rows;
  const bool has_mask = frame.hasMask(), has_colour = frame.hasColor();
  const Eigen::Vector3f step = R.col(0) * parameters_.voxel_size;
#pragma omp parallel for schedule(dynamic, 4)
  for (int z = 0; z < dims_.z(); ++z) {
    for (int y = 0; y < dims_.y(); ++y) {
      Eigen::Vector3f p = R * voxelCentre(0, y, z) + t;  // the voxel centre in the view, stepped along x
      for (int x = 0; x < dims_.x(); ++x, p += step) {
        if (p.z() <= 0) continue;
        const float inv_z = 1.f / p.z();
        const int u = static_cast<int>(std::lround(K.fx * p.x() * inv_z + K.cx));
        const int v = static_cast<int>(std::lround(K.fy * p.y() * inv_z + K.cy));
        const size_t i = index(x, y, z);
        // Outside the frame (cropped to the object) or outside the mask: the ray misses the object.
        if (u < 0 || v < 0 || u >= cols || v >= rows || (has_mask && frame.mask.at<uint8_t>(v, u) == 0)) {
          empty_[i] = 1;
          continue;
        }
        const float d = samples.depth.at<float>(v, u);
        if (!(d > 0)) {
          // A removed edge pixel still says that the space well in front of its raw depth is empty.
          const float raw = frame.depth.at<float>(v, u);
          if (raw > 0 && raw - p.z() > 2 * mu) empty_[i] = 1;
          continue;
        }
        // Projective distance along the optical axis, truncated: free space in front of the reading counts
        // as +mu (carving what another view's grazing reading put behind a rim), the band behind it up to -mu.
        const float sdf = d - p.z();
        if (sdf < -mu) continue;  // hidden behind the surface
        if (sdf > mu) empty_[i] = 1;
        // Curless-Levoy: full weight in front of and near the surface, a ramp to 0 at -mu behind it.
        float w = samples.weight.at<float>(v, u);
        if (sdf < -0.5f * mu) w *= 2.f * (1.f + sdf / mu);
        if (!(w > 0)) continue;
        const float W = weight_[i] + w;
        tsdf_[i] += (std::min(sdf, mu) - tsdf_[i]) * (w / W);
        weight_[i] = W;
        if (sdf <= mu) {  // a reading of the surface near this voxel: its colour, and "seen"
          const cv::Vec3b c = has_colour ? frame.rgb.at<cv::Vec3b>(v, u) : cv::Vec3b(200, 200, 200);
          colour_[i] += w * Eigen::Vector4f(c[0], c[1], c[2], 1.f);
        }
      }
    }
  }
}

void TsdfVolume::extractMesh(pcl::PolygonMesh& mesh) const {
  mesh = pcl::PolygonMesh();
  ViewCloud vertices;
  std::vector<pcl::Vertices> polygons;
  std::unordered_map<uint64_t, uint32_t> on_edge;  // grid edge (lower voxel * 3 + axis) -> vertex
  auto gradient = [&](int x, int y, int z) {
    auto at = [&](int a, int b, int c) {
      a = std::clamp(a, 0, dims_.x() - 1), b = std::clamp(b, 0, dims_.y() - 1), c = std::clamp(c, 0, dims_.z() - 1);
      return level(index(a, b, c));
    };
    return Eigen::Vector3f(at(x + 1, y, z) - at(x - 1, y, z), at(x, y + 1, z) - at(x, y - 1, z),
                           at(x, y, z + 1) - at(x, y, z - 1));
  };
  auto vertexOn = [&](const Eigen::Vector3i& a, const Eigen::Vector3i& b, float la, float lb) -> uint32_t {
    int axis = 0;
    while (a[axis] == b[axis]) ++axis;
    const Eigen::Vector3i lo = a[axis] < b[axis] ? a : b;
    const uint64_t key = static_cast<uint64_t>(index(lo.x(), lo.y(), lo.z())) * 3 + axis;
    auto found = on_edge.find(key);
    if (found != on_edge.end()) return found->second;
    // Clamped away from the corners so that no two vertices coincide (no zero-area triangles).
    const float s = std::clamp(la / (la - lb), 1e-3f, 1.f - 1e-3f);
    ViewPoint p;
    p.getVector3fMap() = (1 - s) * voxelCentre(a.x(), a.y(), a.z()) + s * voxelCentre(b.x(), b.y(), b.z());
    Eigen::Vector3f g = (1 - s) * gradient(a.x(), a.y(), a.z()) + s * gradient(b.x(), b.y(), b.z());
    if (g.norm() > 0) g.normalize();
    p.normal_x = g.x(), p.normal_y = g.y(), p.normal_z = g.z();
    const size_t ia = index(a.x(), a.y(), a.z()), ib = index(b.x(), b.y(), b.z());
    // Colour: the voxels' colour averages (weighted by the readings near them), interpolated.
    const Eigen::Vector4f& ca = colour_[ia];
    const Eigen::Vector4f& cb = colour_[ib];
    Eigen::Vector3f c = Eigen::Vector3f::Zero();
    float cw = 0;
    if (ca.w() > 0) c += (1 - s) * ca.head<3>() / ca.w(), cw += 1 - s;
    if (cb.w() > 0) c += s * cb.head<3>() / cb.w(), cw += s;
    if (cw > 0) c /= cw;
    // Unseen vertices (the closed underside) get curvature -1 here; model_builder colours them.
    p.curvature = cw > 0 ? 0.f : -1.f;
    c = c.cwiseMax(0.f).cwiseMin(255.f);
    p.r = static_cast<uint8_t>(c.x() + 0.5f), p.g = static_cast<uint8_t>(c.y() + 0.5f),
    p.b = static_cast<uint8_t>(c.z() + 0.5f), p.a = 255;
    vertices.push_back(p);
    return on_edge[key] = static_cast<uint32_t>(vertices.size() - 1);
  };
  double agreement = 0;  // sum over triangles of sign(face normal . gradient)
  for (int z = 0; z + 1 < dims_.z(); ++z) {
    for (int y = 0; y + 1 < dims_.y(); ++y) {
      for (int x = 0; x + 1 < dims_.x(); ++x) {
        float l[8];
        int cube = 0;
        for (int c = 0; c < 8; ++c) {
          l[c] = level(index(x + kCorner[c][0], y + kCorner[c][1], z + kCorner[c][2]));
          if (l[c] < 0) cube |= 1 << c;
        }
        if (pcl::edgeTable[cube] == 0) continue;
        uint32_t on[12];
        for (int e = 0; e < 12; ++e) {
          if (!(pcl::edgeTable[cube] & (1 << e))) continue;
          const int a = kEdge[e][0], b = kEdge[e][1];
          on[e] = vertexOn(Eigen::Vector3i(x + kCorner[a][0], y + kCorner[a][1], z + kCorner[a][2]),
                           Eigen::Vector3i(x + kCorner[b][0], y + kCorner[b][1], z + kCorner[b][2]), l[a], l[b]);
        }
        for (int k = 0; pcl::triTable[cube][k] != -1; k += 3) {
          pcl::Vertices tri;
          tri.vertices = {on[pcl::triTable[cube][k]], on[pcl::triTable[cube][k + 1]], on[pcl::triTable[cube][k + 2]]};
          const Eigen::Vector3f p0 = vertices[tri.vertices[0]].getVector3fMap();
          const Eigen::Vector3f face =
              (vertices[tri.vertices[1]].getVector3fMap() - p0).cross(vertices[tri.vertices[2]].getVector3fMap() - p0);
          const Eigen::Vector3f g = vertices[tri.vertices[0]].getNormalVector3fMap() +
                                    vertices[tri.vertices[1]].getNormalVector3fMap() +
                                    vertices[tri.vertices[2]].getNormalVector3fMap();
          agreement += face.dot(g) > 0 ? 1 : -1;
          polygons.push_back(tri);
        }
      }
    }
  }
  // The tables' winding is one convention for every cube; face the gradient (outwards) with it.
  if (agreement < 0) {
    for (pcl::Vertices& t : polygons) std::swap(t.vertices[1], t.vertices[2]);
  }
  vertices.width = static_cast<uint32_t>(vertices.size());
  vertices.height = 1;
  pcl::toPCLPointCloud2(vertices, mesh.cloud);
  mesh.polygons = std::move(polygons);
}

}  // namespace kinect3d
