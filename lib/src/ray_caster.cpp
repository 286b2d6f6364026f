// Ray casting on Embree 3 for the disk traversal (DESIGN.md §1.3) with per-region filtering
// (§2). Layout: one bottom-level scene per region (its own BVH over its triangles, all sharing
// one vertex buffer), each instanced with the identity transform into one top-level scene.
// Region queries trace the region's scene; kAnyRegion traces the top level, where the hit's
// instance id names the region. Scenes are built with RTC_SCENE_FLAG_ROBUST so that rays
// through shared edges and vertices of a closed mesh never slip between triangles.
#include "spherig/ray_caster.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include <embree3/rtcore.h>

#include "embree_isa.h"

namespace spherig {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> region_scenes;     // by dense region index
  std::vector<uint32_t> labels;            // ascending, by dense region index
  std::vector<uint32_t> region_begin;      // CSR offsets into region_triangles, labels+1 long
  std::vector<uint32_t> region_triangles;  // original triangle ids, grouped by region
  std::vector<float> vertices;             // xyz per vertex plus padding, shared with Embree
  uint32_t triangle_count = 0;
  std::string embree_error;                // first message from the device error callback

  ~Impl() {
    for (RTCScene s : region_scenes)
      if (s) rtcReleaseScene(s);
    if (top) rtcReleaseScene(top);
    if (device) rtcReleaseDevice(device);
  }

  // Dense index of `label`, or labels.size() when absent.
  size_t region_index(uint32_t label) const {
    const auto it = std::lower_bound(labels.begin(), labels.end(), label);
    return (it != labels.end() && *it == label) ? size_t(it - labels.begin()) : labels.size();
  }
};

namespace {

void on_embree_error(void* user, RTCError code, const char* text) {
  auto* message = static_cast<std::string*>(user);
  if (message->empty())
    *message = "Embree error " + std::to_string(int(code)) + ": " + (text ? text : "(no message)");
}

bool finite(const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

// Rays Embree may see: finite origin and direction, non-zero direction, max_distance >= 0.
bool castable(const Ray& r) {
  return finite(r.origin) && finite(r.direction) && r.max_distance >= 0.0f &&
         (r.direction.x != 0.0f || r.direction.y != 0.0f || r.direction.z != 0.0f);
}

// Maps Embree's (instance, primitive) to the original triangle id.
uint32_t original_triangle(const std::vector<uint32_t>& begin, const std::vector<uint32_t>& tris,
                           size_t region, unsigned inst_id, unsigned prim_id) {
  const size_t r = region != begin.size() - 1 ? region : size_t(inst_id);
  return tris[begin[r] + prim_id];
}

}  // namespace

Result<RayCaster> RayCaster::create(const TriangleMesh& mesh,
                                    std::span<const uint32_t> region_of_triangle,
                                    const RayCasterOptions& options) {
  const size_t nt = mesh.triangles.size(), nv = mesh.positions.size();
  if (region_of_triangle.size() != nt)
    return Error{"ray caster: " + std::to_string(region_of_triangle.size()) + " region labels for " +
                 std::to_string(nt) + " triangles"};
  if (nt >= UINT32_MAX || nv >= UINT32_MAX) return Error{"ray caster: mesh too large"};
  for (size_t v = 0; v < nv; ++v)
    if (!finite(mesh.positions[v]))
      return Error{"ray caster: positions[" + std::to_string(v) + "] is not finite"};
  for (size_t t = 0; t < nt; ++t) {
    const glm::uvec3& tri = mesh.triangles[t];
    if (tri.x >= nv || tri.y >= nv || tri.z >= nv)
      return Error{"ray caster: triangles[" + std::to_string(t) + "] indexes a vertex >= " + std::to_string(nv)};
    if (region_of_triangle[t] == kAnyRegion)
      return Error{"ray caster: triangles[" + std::to_string(t) + "] has the reserved label kAnyRegion"};
  }

  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.triangle_count = uint32_t(nt);

  // Regions as CSR lists of original triangle ids (ascending within a region).
  m.labels.assign(region_of_triangle.begin(), region_of_triangle.end());
  std::sort(m.labels.begin(), m.labels.end());
  m.labels.erase(std::unique(m.labels.begin(), m.labels.end()), m.labels.end());
  const size_t nr = m.labels.size();
  std::vector<uint32_t> dense(nt);
  m.region_begin.assign(nr + 1, 0);
  for (size_t t = 0; t < nt; ++t) {
    dense[t] = uint32_t(m.region_index(region_of_triangle[t]));
    ++m.region_begin[dense[t] + 1];
  }
  for (size_t r = 0; r < nr; ++r) m.region_begin[r + 1] += m.region_begin[r];
  m.region_triangles.resize(nt);
  std::vector<uint32_t> fill(m.region_begin.begin(), m.region_begin.end() - 1);
  for (size_t t = 0; t < nt; ++t) m.region_triangles[fill[dense[t]]++] = uint32_t(t);

  const std::string config = "threads=" + std::to_string(std::max(1u, options.build_threads)) + ",verbose=0," + detail::kPortableIsa;
  m.device = rtcNewDevice(config.c_str());
  if (!m.device)
    return Error{"ray caster: Embree device creation failed (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")"};
  rtcSetDeviceErrorFunction(m.device, on_embree_error, &m.embree_error);

  // Embree reads vertex buffers with 16-byte loads: pad past the last vertex.
  m.vertices.assign(3 * nv + 4, 0.0f);
  for (size_t v = 0; v < nv; ++v) {
    m.vertices[3 * v + 0] = mesh.positions[v].x;
    m.vertices[3 * v + 1] = mesh.positions[v].y;
    m.vertices[3 * v + 2] = mesh.positions[v].z;
  }

  static constexpr float kIdentity[12] = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  m.top = rtcNewScene(m.device);
  if (m.top) rtcSetSceneFlags(m.top, RTC_SCENE_FLAG_ROBUST);
  m.region_scenes.assign(nr, nullptr);
  for (size_t r = 0; r < nr && m.embree_error.empty(); ++r) {
    RTCScene scene = m.region_scenes[r] = rtcNewScene(m.device);
    if (!scene) break;
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!geom) break;
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m.vertices.data(), 0,
                               3 * sizeof(float), nv);
    const uint32_t count = m.region_begin[r + 1] - m.region_begin[r];
    auto* index = static_cast<uint32_t*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), count));
    if (index) {
      for (uint32_t i = 0; i < count; ++i) {
        const glm::uvec3& tri = mesh.triangles[m.region_triangles[m.region_begin[r] + i]];
        index[3 * i + 0] = tri.x;
        index[3 * i + 1] = tri.y;
        index[3 * i + 2] = tri.z;
      }
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(scene, geom, 0);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene);

    RTCGeometry inst = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_INSTANCE);
    if (!inst) break;
    rtcSetGeometryInstancedScene(inst, scene);
    rtcSetGeometryTransform(inst, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, kIdentity);
    rtcCommitGeometry(inst);
    rtcAttachGeometryByID(m.top, inst, unsigned(r));
    rtcReleaseGeometry(inst);
  }
  if (m.top && m.embree_error.empty()) rtcCommitScene(m.top);
  if (!m.embree_error.empty()) return Error{"ray caster: " + m.embree_error};
  if (!m.top || std::find(m.region_scenes.begin(), m.region_scenes.end(), nullptr) != m.region_scenes.end())
    return Error{"ray caster: Embree scene creation failed"};
  return RayCaster(std::move(impl));
}

RayCaster::RayCaster(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;
RayCaster::~RayCaster() = default;

void RayCaster::cast(uint32_t region, std::span<const Ray> rays, std::span<RayHit> hits,
                     RayBatching batching) const {
  assert(impl_ && rays.size() == hits.size());
  const Impl& m = *impl_;
  // Dense region index; labels.size() stands for the top-level scene.
  const size_t r = region == kAnyRegion ? m.labels.size() : m.region_index(region);
  std::fill(hits.begin(), hits.end(), RayHit{});
  if (region != kAnyRegion && r == m.labels.size()) return;
  RTCScene scene = r == m.labels.size() ? m.top : m.region_scenes[r];

  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  auto store = [&](size_t i, unsigned geom_id, unsigned inst_id, unsigned prim_id, float u, float v, float t) {
    if (geom_id == RTC_INVALID_GEOMETRY_ID) return;
    hits[i] = RayHit{original_triangle(m.region_begin, m.region_triangles, r, inst_id, prim_id), u, v, t};
  };
  auto fill_ray = [](RTCRayHit& rh, const Ray& ray) {
    rh.ray.org_x = ray.origin.x, rh.ray.org_y = ray.origin.y, rh.ray.org_z = ray.origin.z;
    rh.ray.dir_x = ray.direction.x, rh.ray.dir_y = ray.direction.y, rh.ray.dir_z = ray.direction.z;
    rh.ray.tnear = 0.0f, rh.ray.tfar = ray.max_distance, rh.ray.time = 0.0f;
    rh.ray.mask = UINT32_MAX, rh.ray.id = 0, rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID, rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  };

  switch (batching) {
    case RayBatching::kSingle: {
      for (size_t i = 0; i < rays.size(); ++i) {
        if (!castable(rays[i])) continue;
        RTCRayHit rh;
        fill_ray(rh, rays[i]);
        rtcIntersect1(scene, &context, &rh);
        store(i, rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.hit.u, rh.hit.v, rh.ray.tfar);
      }
      break;
    }
    case RayBatching::kPacket16: {
      // Embree requires the packet and its valid mask aligned to the packet size (64 bytes).
      alignas(64) RTCRayHit16 p;
      for (size_t first = 0; first < rays.size(); first += 16) {
        const size_t n = std::min<size_t>(16, rays.size() - first);
        alignas(64) int valid[16];
        for (size_t k = 0; k < 16; ++k) {
          const bool ok = k < n && castable(rays[first + k]);
          valid[k] = ok ? -1 : 0;
          const Ray ray = ok ? rays[first + k] : Ray{};
          p.ray.org_x[k] = ray.origin.x, p.ray.org_y[k] = ray.origin.y, p.ray.org_z[k] = ray.origin.z;
          p.ray.dir_x[k] = ray.direction.x, p.ray.dir_y[k] = ray.direction.y, p.ray.dir_z[k] = ray.direction.z;
          p.ray.tnear[k] = 0.0f, p.ray.tfar[k] = ok ? ray.max_distance : -1.0f, p.ray.time[k] = 0.0f;
          p.ray.mask[k] = UINT32_MAX, p.ray.id[k] = 0, p.ray.flags[k] = 0;
          p.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID, p.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, scene, &context, &p);
        for (size_t k = 0; k < n; ++k)
          if (valid[k])
            store(first + k, p.hit.geomID[k], p.hit.instID[0][k], p.hit.primID[k], p.hit.u[k], p.hit.v[k],
                  p.ray.tfar[k]);
      }
      break;
    }
    case RayBatching::kStream: {
      constexpr size_t kChunk = 64;
      RTCRayHit stream[kChunk];
      size_t index[kChunk];
      for (size_t first = 0; first < rays.size();) {
        size_t n = 0;
        for (; first < rays.size() && n < kChunk; ++first) {
          if (!castable(rays[first])) continue;
          fill_ray(stream[n], rays[first]);
          index[n++] = first;
        }
        rtcIntersect1M(scene, &context, stream, unsigned(n), sizeof(RTCRayHit));
        for (size_t k = 0; k < n; ++k)
          store(index[k], stream[k].hit.geomID, stream[k].hit.instID[0], stream[k].hit.primID, stream[k].hit.u,
                stream[k].hit.v, stream[k].ray.tfar);
      }
      break;
    }
  }
}

bool RayCaster::has_region(uint32_t label) const {
  return impl_ && impl_->region_index(label) != impl_->labels.size();
}

std::span<const uint32_t> RayCaster::regions() const {
  if (!impl_) return {};
  return impl_->labels;
}

std::span<const uint32_t> RayCaster::region_triangles(uint32_t label) const {
  if (!impl_) return {};
  const size_t r = impl_->region_index(label);
  if (r == impl_->labels.size()) return {};
  return std::span<const uint32_t>(impl_->region_triangles)
      .subspan(impl_->region_begin[r], impl_->region_begin[r + 1] - impl_->region_begin[r]);
}

uint32_t RayCaster::triangle_count() const { return impl_ ? impl_->triangle_count : 0; }

}  // namespace spherig
