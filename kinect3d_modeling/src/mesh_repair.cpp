#include "kinect3d_modeling/mesh_repair.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <unordered_map>

#include <pcl/conversions.h>

namespace kinect3d {
namespace {

uint64_t edgeKey(uint32_t a, uint32_t b) { return (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b); }

// For each undirected edge: the triangles using it, as one sorted array of (edge, triangle) pairs, each edge's
// triangles a run in increasing order. A hash map of vectors did the same with one allocation per edge: on a
// 230 k-triangle mesh that made the repair steps cost as much as a third of GP3.
class EdgeFaces {
 public:
  using Entry = std::pair<uint64_t, uint32_t>;
  explicit EdgeFaces(const std::vector<pcl::Vertices>& triangles) {
    entries_.reserve(3 * triangles.size());
    for (uint32_t f = 0; f < triangles.size(); ++f) {
      const auto& v = triangles[f].vertices;
      for (int k = 0; k < 3; ++k) entries_.emplace_back(edgeKey(v[k], v[(k + 1) % 3]), f);
    }
    std::sort(entries_.begin(), entries_.end());
  }
  /// The triangles of edge `key`, in increasing order (an empty range for an unknown edge).
  std::pair<const Entry*, const Entry*> of(uint64_t key) const {
    const auto range = std::equal_range(entries_.begin(), entries_.end(), Entry(key, 0u),
                                        [](const Entry& a, const Entry& b) { return a.first < b.first; });
    return {entries_.data() + (range.first - entries_.begin()), entries_.data() + (range.second - entries_.begin())};
  }
  /// fn(key, first, count) for each edge, in increasing key order; first[i].second are its triangles.
  template <class Fn>
  void forEach(Fn fn) const {
    for (size_t i = 0; i < entries_.size();) {
      size_t j = i + 1;
      while (j < entries_.size() && entries_[j].first == entries_[i].first) ++j;
      fn(entries_[i].first, entries_.data() + i, j - i);
      i = j;
    }
  }

 private:
  std::vector<Entry> entries_;
};

// Marks the triangles that repeat the vertex set of an earlier one (`candidates[f]` false ones are ignored).
std::vector<uint8_t> duplicates(const std::vector<pcl::Vertices>& triangles, const std::vector<uint8_t>& candidates) {
  std::vector<std::pair<std::array<uint32_t, 3>, uint32_t>> keys;
  keys.reserve(triangles.size());
  for (uint32_t f = 0; f < triangles.size(); ++f) {
    if (!candidates[f]) continue;
    std::array<uint32_t, 3> s = {triangles[f].vertices[0], triangles[f].vertices[1], triangles[f].vertices[2]};
    std::sort(s.begin(), s.end());
    keys.emplace_back(s, f);
  }
  std::sort(keys.begin(), keys.end());
  std::vector<uint8_t> repeated(triangles.size(), 0);
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first) repeated[keys[i].second] = 1;  // the first (lowest index) stays
  return repeated;
}

// +1 when triangle t traverses a -> b, -1 when b -> a, 0 when it does not contain the edge.
int direction(const pcl::Vertices& t, uint32_t a, uint32_t b) {
  for (int k = 0; k < 3; ++k) {
    if (t.vertices[k] == a && t.vertices[(k + 1) % 3] == b) return 1;
    if (t.vertices[k] == b && t.vertices[(k + 1) % 3] == a) return -1;
  }
  return 0;
}

}  // namespace

MeshQuality checkMesh(const pcl::PolygonMesh& mesh) {
  MeshQuality q;
  pcl::PointCloud<pcl::PointXYZ> xyz;
  pcl::fromPCLPointCloud2(mesh.cloud, xyz);
  q.vertices = xyz.size();
  q.triangles = mesh.polygons.size();
  for (const auto& p : xyz) q.nan_vertices += !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z);
  bool has_rgb = false;
  for (const auto& f : mesh.cloud.fields) has_rgb = has_rgb || f.name == "rgb" || f.name == "rgba";
  if (has_rgb) {
    pcl::PointCloud<pcl::PointXYZRGB> rgb;
    pcl::fromPCLPointCloud2(mesh.cloud, rgb);
    for (const auto& p : rgb) q.uncoloured += p.r == 0 && p.g == 0 && p.b == 0;
  } else {
    q.uncoloured = q.vertices;
  }
  std::vector<uint8_t> proper(mesh.polygons.size(), 0);
  for (size_t f = 0; f < mesh.polygons.size(); ++f) {
    const auto& t = mesh.polygons[f];
    if (t.vertices.size() != 3 || *std::max_element(t.vertices.begin(), t.vertices.end()) >= xyz.size()) {
      ++q.degenerate;
      continue;
    }
    const uint32_t a = t.vertices[0], b = t.vertices[1], c = t.vertices[2];
    const Eigen::Vector3f pa = xyz[a].getVector3fMap(), pb = xyz[b].getVector3fMap(), pc = xyz[c].getVector3fMap();
    if (a == b || b == c || a == c || !((pb - pa).cross(pc - pa).norm() > 0)) {
      ++q.degenerate;
      continue;
    }
    proper[f] = 1;
  }
  const std::vector<uint8_t> repeated = duplicates(mesh.polygons, proper);
  std::vector<pcl::Vertices> kept;
  for (size_t f = 0; f < mesh.polygons.size(); ++f) {
    if (!proper[f]) continue;
    if (repeated[f]) {
      ++q.duplicate;
      continue;
    }
    kept.push_back(mesh.polygons[f]);
  }
  const EdgeFaces faces(kept);
  // Components: triangles joined by a shared edge (union-find over the edges' triangles).
  std::vector<uint32_t> parent(kept.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&parent](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  faces.forEach([&](uint64_t, const EdgeFaces::Entry* f, size_t n) {
    for (size_t i = 1; i < n; ++i) parent[find(f[i].second)] = find(f[0].second);
  });
  for (uint32_t f = 0; f < kept.size(); ++f) q.components += find(f) == f;
  faces.forEach([&](uint64_t key, const EdgeFaces::Entry* f, size_t n) {
    ++q.edges;
    if (n == 1) ++q.boundary_edges;
    if (n > 2) ++q.non_manifold_edges;
    if (n == 2) {
      const uint32_t a = static_cast<uint32_t>(key >> 32), b = static_cast<uint32_t>(key & 0xffffffffu);
      if (direction(kept[f[0].second], a, b) == direction(kept[f[1].second], a, b)) ++q.inconsistent_edges;
    }
  });
  return q;
}

size_t cleanMesh(ViewCloud& vertices, std::vector<pcl::Vertices>& triangles) {
  std::vector<uint8_t> proper(triangles.size(), 0);
  for (size_t f = 0; f < triangles.size(); ++f) {
    const auto& t = triangles[f];
    if (t.vertices.size() != 3) continue;
    const uint32_t a = t.vertices[0], b = t.vertices[1], c = t.vertices[2];
    if (a >= vertices.size() || b >= vertices.size() || c >= vertices.size() || a == b || b == c || a == c) continue;
    const Eigen::Vector3f pa = vertices[a].getVector3fMap(), pb = vertices[b].getVector3fMap(),
                          pc = vertices[c].getVector3fMap();
    if (!pa.allFinite() || !pb.allFinite() || !pc.allFinite() || !((pb - pa).cross(pc - pa).norm() > 0)) continue;
    proper[f] = 1;
  }
  const std::vector<uint8_t> repeated = duplicates(triangles, proper);
  std::vector<pcl::Vertices> kept;
  kept.reserve(triangles.size());
  for (size_t f = 0; f < triangles.size(); ++f)
    if (proper[f] && !repeated[f]) kept.push_back(triangles[f]);
  const size_t dropped = triangles.size() - kept.size();
  std::vector<int64_t> remap(vertices.size(), -1);
  ViewCloud used;
  for (auto& t : kept) {
    for (auto& v : t.vertices) {
      if (remap[v] < 0) {
        remap[v] = static_cast<int64_t>(used.size());
        used.push_back(vertices[v]);
      }
      v = static_cast<uint32_t>(remap[v]);
    }
  }
  used.width = static_cast<uint32_t>(used.size());
  used.height = 1;
  vertices.swap(used);
  triangles.swap(kept);
  return dropped;
}

size_t orientMesh(const ViewCloud& vertices, std::vector<pcl::Vertices>& triangles) {
  const EdgeFaces faces(triangles);
  std::vector<int> component(triangles.size(), -1);
  size_t flipped = 0;
  int components = 0;
  for (uint32_t seed = 0; seed < triangles.size(); ++seed) {
    if (component[seed] >= 0) continue;
    std::vector<uint32_t> members;
    std::queue<uint32_t> queue;
    queue.push(seed);
    component[seed] = components;
    while (!queue.empty()) {
      const uint32_t f = queue.front();
      queue.pop();
      members.push_back(f);
      const auto& v = triangles[f].vertices;
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = v[k], b = v[(k + 1) % 3];
        const auto shared = faces.of(edgeKey(a, b));
        if (shared.second - shared.first != 2) continue;  // boundary or non-manifold: do not propagate across
        const uint32_t g = shared.first[0].second == f ? shared.first[1].second : shared.first[0].second;
        if (component[g] >= 0) continue;
        // Consistent neighbours traverse the shared edge the other way.
        if (direction(triangles[g], a, b) == 1) {
          std::swap(triangles[g].vertices[1], triangles[g].vertices[2]);
          ++flipped;
        }
        component[g] = components;
        queue.push(g);
      }
    }
    // Turn the component to face its vertex normals (towards the cameras / outwards) on the whole.
    double agreement = 0;
    for (uint32_t f : members) {
      const auto& v = triangles[f].vertices;
      const Eigen::Vector3f p0 = vertices[v[0]].getVector3fMap();
      const Eigen::Vector3f n = (vertices[v[1]].getVector3fMap() - p0).cross(vertices[v[2]].getVector3fMap() - p0);
      const Eigen::Vector3f m = vertices[v[0]].getNormalVector3fMap() + vertices[v[1]].getNormalVector3fMap() +
                                vertices[v[2]].getNormalVector3fMap();
      if (n.allFinite() && m.allFinite()) agreement += n.dot(m) > 0 ? 1 : -1;
    }
    if (agreement < 0) {
      for (uint32_t f : members) std::swap(triangles[f].vertices[1], triangles[f].vertices[2]);
      flipped += members.size();
    }
    ++components;
  }
  // What a walk cannot make consistent (a fold of a greedy triangulation is not orientable): drop both
  // triangles of each edge still traversed the same way by them.
  std::vector<uint8_t> drop(triangles.size(), 0);
  EdgeFaces(triangles).forEach([&](uint64_t key, const EdgeFaces::Entry* f, size_t n) {
    if (n != 2) return;
    const uint32_t a = static_cast<uint32_t>(key >> 32), b = static_cast<uint32_t>(key & 0xffffffffu);
    if (direction(triangles[f[0].second], a, b) == direction(triangles[f[1].second], a, b))
      drop[f[0].second] = drop[f[1].second] = 1;
  });
  std::vector<pcl::Vertices> kept;
  for (size_t f = 0; f < triangles.size(); ++f)
    if (!drop[f]) kept.push_back(triangles[f]);
  triangles.swap(kept);
  return flipped;
}

size_t removeSmallComponents(ViewCloud& vertices, std::vector<pcl::Vertices>& triangles, double min_fraction) {
  std::vector<uint32_t> parent(vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&parent](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& t : triangles) {
    parent[find(t.vertices[1])] = find(t.vertices[0]);
    parent[find(t.vertices[2])] = find(t.vertices[0]);
  }
  std::unordered_map<uint32_t, size_t> size;
  size_t largest = 0;
  for (const auto& t : triangles) largest = std::max(largest, ++size[find(t.vertices[0])]);
  std::vector<pcl::Vertices> kept;
  for (const auto& t : triangles)
    if (size[find(t.vertices[0])] >= min_fraction * largest) kept.push_back(t);
  const size_t dropped = triangles.size() - kept.size();
  triangles.swap(kept);
  cleanMesh(vertices, triangles);
  return dropped;
}

size_t closeHoles(ViewCloud& vertices, std::vector<pcl::Vertices>& triangles, size_t max_edges,
                  std::vector<ClosedHole>* holes, double min_normal_agreement, size_t check_edges) {
  // Boundary half-edges a -> b as their triangle traverses them; a hole loop follows them head to tail.
  // (An ordered map: the loops are found in the same order on every run and build.)
  std::map<uint32_t, std::vector<uint32_t>> next;
  EdgeFaces(triangles).forEach([&](uint64_t key, const EdgeFaces::Entry* f, size_t n) {
    if (n != 1) return;
    const uint32_t a = static_cast<uint32_t>(key >> 32), b = static_cast<uint32_t>(key & 0xffffffffu);
    if (direction(triangles[f[0].second], a, b) == 1) {
      next[a].push_back(b);
    } else {
      next[b].push_back(a);
    }
  });
  std::set<uint32_t> used;
  size_t closed = 0;
  for (const auto& [start, outs] : next) {
    if (used.count(start) || outs.size() != 1) continue;
    std::vector<uint32_t> loop = {start};
    bool simple = true;
    uint32_t at = outs[0];
    while (at != start) {
      const auto it = next.find(at);
      if (it == next.end() || it->second.size() != 1 || used.count(at) || loop.size() > max_edges ||
          std::find(loop.begin(), loop.end(), at) != loop.end()) {
        simple = false;
        break;
      }
      loop.push_back(at);
      at = it->second[0];
    }
    for (uint32_t v : loop) used.insert(v);
    if (!simple || loop.size() < 3 || loop.size() > max_edges) continue;
    ClosedHole hole;
    hole.edges = loop.size();
    for (size_t i = 0; i < loop.size(); ++i)
      for (size_t j = i + 1; j < loop.size(); ++j)
        hole.diameter =
            std::max(hole.diameter, (vertices[loop[i]].getVector3fMap() - vertices[loop[j]].getVector3fMap()).norm());
    if (loop.size() == 3) {
      hole.centre = (vertices[loop[0]].getVector3fMap() + vertices[loop[1]].getVector3fMap() +
                     vertices[loop[2]].getVector3fMap()) /
                    3;
      hole.closed = true;
      if (holes) holes->push_back(hole);
      pcl::Vertices t;
      t.vertices = {loop[1], loop[0], loop[2]};
      triangles.push_back(t);
      ++closed;
      continue;
    }
    Eigen::Vector3f centre = Eigen::Vector3f::Zero(), normal = Eigen::Vector3f::Zero(),
                    colour = Eigen::Vector3f::Zero();
    for (uint32_t v : loop) {
      centre += vertices[v].getVector3fMap();
      normal += vertices[v].getNormalVector3fMap();
      colour += Eigen::Vector3f(vertices[v].r, vertices[v].g, vertices[v].b);
    }
    centre /= static_cast<float>(loop.size());
    // The surface continues across a hole when the rim's vertex normals agree with the fan's own normal (the
    // loop's vector area); across an opening (a mug's mouth, an unseen underside, a gap between two parts)
    // they lie along it, and a fan there would be a lid over the gap.
    Eigen::Vector3f area = Eigen::Vector3f::Zero();
    for (size_t k = 0; k < loop.size(); ++k)
      area += (vertices[loop[k]].getVector3fMap() - centre)
                  .cross(vertices[loop[(k + 1) % loop.size()]].getVector3fMap() - centre);
    if (area.dot(normal) < 0) area = -area;
    if (area.norm() > 0) area.normalize();
    double agreement = 0;
    for (uint32_t v : loop) {
      const Eigen::Vector3f n = vertices[v].getNormalVector3fMap();
      if (n.allFinite() && n.norm() > 0) agreement += n.normalized().dot(area);
    }
    hole.normal_agreement = static_cast<float>(agreement / loop.size());
    hole.centre = centre;
    if (loop.size() > check_edges && hole.normal_agreement < min_normal_agreement) {
      if (holes) holes->push_back(hole);
      continue;
    }
    ViewPoint c;
    c.getVector3fMap() = centre;
    if (normal.norm() > 0) normal.normalize();
    c.normal_x = normal.x(), c.normal_y = normal.y(), c.normal_z = normal.z();
    colour /= loop.size();
    c.r = static_cast<uint8_t>(colour.x() + 0.5f), c.g = static_cast<uint8_t>(colour.y() + 0.5f),
    c.b = static_cast<uint8_t>(colour.z() + 0.5f), c.a = 255;
    c.curvature = 0;
    const uint32_t m = static_cast<uint32_t>(vertices.size());
    vertices.push_back(c);
    hole.closed = true;
    if (holes) holes->push_back(hole);
    for (size_t k = 0; k < loop.size(); ++k) {
      pcl::Vertices t;
      t.vertices = {loop[(k + 1) % loop.size()], loop[k], m};  // b, a, centre: traverses a -> b the other way
      triangles.push_back(t);
    }
    ++closed;
  }
  vertices.width = static_cast<uint32_t>(vertices.size());
  vertices.height = 1;
  return closed;
}

}  // namespace kinect3d
