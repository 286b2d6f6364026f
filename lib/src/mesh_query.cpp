// Point queries on Embree 3 (rtcPointQuery for distances; rtcIntersect1 with an intersection
// filter that records every hit for the signed crossing number of METRICS.md "Inside the
// mesh"). Closest point on a triangle: Ericson, "Real-Time Collision Detection", 2005, §5.1.5.
#include "spherig/mesh_query.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "spherig/mesh_topology.h"
#include "embree_isa.h"

namespace spherig {
namespace {

glm::vec3 closest_point_on_triangle(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b,
                                    const glm::vec3& c) {
  const glm::vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0f && d2 <= 0.0f) return a;
  const glm::vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0f && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) return a + (d1 / (d1 - d3)) * ab;
  const glm::vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0f && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) return a + (d2 / (d2 - d6)) * ac;
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  // Inside the face; a degenerate triangle ends here only with denom 0, caught below.
  const float denom = va + vb + vc;
  if (!(denom > 0.0f)) return a;
  const float v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

struct Hit {
  float t;
  int sign;
  uint32_t triangle;
};

// The hits of one ray; the first kInline need no allocation.
struct HitList {
  static constexpr size_t kInline = 64;
  Hit inline_hits[kInline];
  std::vector<Hit> overflow;
  size_t size = 0;
  void push(const Hit& h) {
    if (size < kInline) inline_hits[size] = h;
    else overflow.push_back(h);
    ++size;
  }
  Hit& operator[](size_t i) { return i < kInline ? inline_hits[i] : overflow[i - kInline]; }
};

}  // namespace

struct MeshQuery::Impl {
  TriangleMesh mesh;
  std::vector<glm::uvec3> welded;  // triangles over welded vertex ids
  std::vector<std::array<glm::vec3, 2>> boxes;  // per triangle: lower and upper corner
  float extent = 0.0f;  // largest coordinate magnitude of the mesh
  std::array<glm::vec3, 3> directions;
  float merge_tolerance = 0.0f;  // along-ray distance under which two hits may be one crossing
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::string embree_error;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  bool share_vertex(uint32_t s, uint32_t t) const {
    const glm::uvec3 a = welded[s], b = welded[t];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (a[i] == b[j]) return true;
    return false;
  }
};

namespace {

struct IntersectContext {
  RTCIntersectContext base;  // first member: Embree hands this pointer back to the filter
  const MeshQuery::Impl* impl;
  glm::vec3 direction;
  HitList* hits;
};

void record_hit(const RTCFilterFunctionNArguments* args) {
  const auto* context = reinterpret_cast<const IntersectContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const uint32_t prim = RTCHitN_primID(args->hit, args->N, i);
    const glm::uvec3 t = context->impl->mesh.triangles[prim];
    const auto& p = context->impl->mesh.positions;
    const glm::vec3 n = glm::cross(p[t.y] - p[t.x], p[t.z] - p[t.x]);
    const float dot = glm::dot(n, context->direction);
    const int sign = dot > 0.0f ? 1 : (dot < 0.0f ? -1 : 0);
    context->hits->push(Hit{RTCRayN_tfar(args->ray, args->N, i), sign, prim});
    args->valid[i] = 0;  // reject, so traversal goes on to every further hit
  }
}

// Distance from q to triangle t as every search computes it (the callback and SurfaceBand
// share it, so they agree bit for bit).
float triangle_distance(const MeshQuery::Impl& impl, const glm::vec3& q, uint32_t t) {
  const glm::uvec3 v = impl.mesh.triangles[t];
  const auto& p = impl.mesh.positions;
  return glm::distance(q, closest_point_on_triangle(q, p[v.x], p[v.y], p[v.z]));
}

// Squared distance from q to a triangle's bounding box.
float box_gap2(const std::array<glm::vec3, 2>& box, const glm::vec3& q) {
  const glm::vec3 gap = glm::max(glm::max(box[0] - q, q - box[1]), glm::vec3(0.0f));
  return glm::dot(gap, gap);
}

// Rounding of a closest point and its distance stays within a few ulps of the largest
// coordinate involved; this much of it is ample.
constexpr float kSlack = 1e-5f;

// What a distance query hands its callback: the mesh, the slack of its box test, and where
// the nearest triangle goes.
struct PointQueryContext {
  const MeshQuery::Impl* impl;
  float slack;  // a bound on the rounding of a computed distance (coordinates' magnitude)
  uint32_t triangle = MeshQuery::kNoTriangle;
};

bool closest_point_callback(RTCPointQueryFunctionArguments* args) {
  auto* context = static_cast<PointQueryContext*>(args->userPtr);
  const MeshQuery::Impl* impl = context->impl;
  const glm::vec3 q(args->query->x, args->query->y, args->query->z);
  // Embree culls by the box of a leaf of several triangles; a triangle whose own box lies
  // beyond the radius by more than any rounding cannot come nearer, so its closest point
  // is not worth computing: the result is the same bit for bit.
  const float reach = args->query->radius + context->slack;
  if (box_gap2(impl->boxes[args->primID], q) > reach * reach) return false;
  const float d = triangle_distance(*impl, q, args->primID);
  if (d < args->query->radius) {
    args->query->radius = d;
    context->triangle = args->primID;
    return true;
  }
  return false;
}

void embree_error_callback(void* user, RTCError, const char* message) {
  auto* out = static_cast<std::string*>(user);
  if (out->empty()) *out = message ? message : "unknown error";
}

}  // namespace

Result<MeshQuery> MeshQuery::build(const TriangleMesh& mesh) {
  const auto& p = mesh.positions;
  for (size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i].x) || !std::isfinite(p[i].y) || !std::isfinite(p[i].z))
      return Error{"positions[" + std::to_string(i) + "]: not finite"};
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::uvec3 tri = mesh.triangles[t];
    if (tri.x >= p.size() || tri.y >= p.size() || tri.z >= p.size())
      return Error{"triangles[" + std::to_string(t) + "]: index out of range (" +
                   std::to_string(p.size()) + " positions)"};
  }

  auto impl = std::make_unique<Impl>();
  impl->mesh = mesh;
  const std::vector<uint32_t> weld = weld_identical_positions(mesh.positions);
  impl->welded.reserve(mesh.triangles.size());
  for (const glm::uvec3& t : mesh.triangles) impl->welded.push_back({weld[t.x], weld[t.y], weld[t.z]});
  impl->boxes.reserve(mesh.triangles.size());
  for (const glm::uvec3& t : mesh.triangles)
    impl->boxes.push_back({glm::min(glm::min(p[t.x], p[t.y]), p[t.z]), glm::max(glm::max(p[t.x], p[t.y]), p[t.z])});
  for (int i = 0; i < 3; ++i) impl->directions[i] = glm::normalize(kInsideRayDirections[i]);
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const glm::vec3& v : p) lo = glm::min(lo, v), hi = glm::max(hi, v);
  impl->merge_tolerance = p.empty() ? 0.0f : 1e-5f * glm::distance(lo, hi);
  if (!p.empty()) {
    const glm::vec3 magnitude = glm::max(glm::abs(lo), glm::abs(hi));
    impl->extent = std::max({magnitude.x, magnitude.y, magnitude.z});
  }

  impl->device = rtcNewDevice(detail::kPortableIsa);
  if (!impl->device)
    return Error{"embree: cannot create device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")"};
  rtcSetDeviceErrorFunction(impl->device, embree_error_callback, &impl->embree_error);
  impl->scene = rtcNewScene(impl->device);
  if (impl->scene) {
    rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST);
    if (!mesh.triangles.empty()) {
      RTCGeometry geometry = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
      if (geometry) {
        auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
            geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), p.size()));
        auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
            geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
            mesh.triangles.size()));
        if (vertices && indices) {
          for (size_t i = 0; i < p.size(); ++i)
            vertices[3 * i] = p[i].x, vertices[3 * i + 1] = p[i].y, vertices[3 * i + 2] = p[i].z;
          for (size_t t = 0; t < mesh.triangles.size(); ++t)
            for (int k = 0; k < 3; ++k) indices[3 * t + k] = mesh.triangles[t][k];
        }
        rtcSetGeometryIntersectFilterFunction(geometry, record_hit);
        rtcSetGeometryPointQueryFunction(geometry, closest_point_callback);
        rtcCommitGeometry(geometry);
        rtcAttachGeometry(impl->scene, geometry);
        rtcReleaseGeometry(geometry);
      }
    }
    rtcCommitScene(impl->scene);
  }
  if (!impl->embree_error.empty() || !impl->scene || rtcGetDeviceError(impl->device) != RTC_ERROR_NONE)
    return Error{"embree: " + (impl->embree_error.empty() ? std::string("scene build failed") : impl->embree_error)};
  return MeshQuery(std::move(impl));
}

MeshQuery::MeshQuery(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MeshQuery::MeshQuery(MeshQuery&&) noexcept = default;
MeshQuery& MeshQuery::operator=(MeshQuery&&) noexcept = default;
MeshQuery::~MeshQuery() = default;

const TriangleMesh& MeshQuery::mesh() const { return impl_->mesh; }

float MeshQuery::distance(const glm::vec3& p) const { return distance(p, std::numeric_limits<float>::infinity()); }

float MeshQuery::distance(const glm::vec3& p, float within) const { return nearest(p, within).distance; }

float MeshQuery::triangle_distance(const glm::vec3& p, uint32_t t) const { return spherig::triangle_distance(*impl_, p, t); }

MeshQuery::Nearest MeshQuery::nearest(const glm::vec3& p, float within) const {
  // Embree culls only what lies beyond the radius, so the nearest triangle, when nearer than
  // `within`, is still visited and gives the same value as an unbounded search.
  RTCPointQuery query;
  query.x = p.x, query.y = p.y, query.z = p.z;
  query.time = 0.0f;
  query.radius = within;
  const float magnitude = std::max({impl_->extent, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  PointQueryContext user{impl_.get(), kSlack * magnitude};
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, nullptr, &user);
  return {query.radius, user.triangle};
}

void MeshQuery::distances(std::span<const glm::vec3> points, std::span<float> out) const {
  for (size_t i = 0; i < points.size() && i < out.size(); ++i) out[i] = distance(points[i]);
}

int MeshQuery::crossing_number(const glm::vec3& p, int ray) const {
  HitList hits;
  IntersectContext context;
  rtcInitIntersectContext(&context.base);
  context.impl = impl_.get();
  context.direction = impl_->directions[size_t(ray)];
  context.hits = &hits;

  RTCRayHit rayhit;
  rayhit.ray.org_x = p.x, rayhit.ray.org_y = p.y, rayhit.ray.org_z = p.z;
  rayhit.ray.dir_x = context.direction.x, rayhit.ray.dir_y = context.direction.y,
  rayhit.ray.dir_z = context.direction.z;
  rayhit.ray.tnear = 0.0f;
  rayhit.ray.tfar = std::numeric_limits<float>::infinity();
  rayhit.ray.time = 0.0f;
  rayhit.ray.mask = 0xFFFFFFFFu;
  rayhit.ray.id = 0;
  rayhit.ray.flags = 0;
  rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rayhit.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context.base, &rayhit);

  // Sort by distance (insertion sort: a handful of hits), then count each crossing once:
  // a hit is the same crossing as an earlier counted one when it has the same sign, lies
  // within the merge tolerance along the ray and its triangle is that triangle or shares a
  // (welded) vertex with it, which is what an edge or vertex hit reported twice looks like.
  for (size_t i = 1; i < hits.size; ++i) {
    const Hit h = hits[i];
    size_t j = i;
    for (; j > 0 && (hits[j - 1].t > h.t || (hits[j - 1].t == h.t && hits[j - 1].triangle > h.triangle)); --j)
      hits[j] = hits[j - 1];
    hits[j] = h;
  }
  int count = 0;
  size_t counted = 0;  // hits[0, counted) are the counted crossings, compacted in place
  for (size_t i = 0; i < hits.size; ++i) {
    const Hit h = hits[i];
    if (h.sign == 0) continue;
    bool duplicate = false;
    for (size_t j = counted; j-- > 0 && h.t - hits[j].t <= impl_->merge_tolerance;) {
      if (hits[j].sign == h.sign &&
          (hits[j].triangle == h.triangle || impl_->share_vertex(hits[j].triangle, h.triangle))) {
        duplicate = true;
        break;
      }
    }
    if (duplicate) continue;
    hits[counted++] = h;
    count += h.sign;
  }
  return count;
}

bool MeshQuery::inside(const glm::vec3& p) const {
  const bool a = crossing_number(p, 0) > 0;
  const bool b = crossing_number(p, 1) > 0;
  if (a == b) return a;
  return crossing_number(p, 2) > 0;
}

void MeshQuery::inside(std::span<const glm::vec3> points, std::span<uint8_t> out) const {
  for (size_t i = 0; i < points.size() && i < out.size(); ++i) out[i] = inside(points[i]) ? 1 : 0;
}

SurfaceBand::SurfaceBand(const MeshQuery& query, float width) : impl_(query.impl_.get()), width_(width) {
  const MeshQuery::Impl& impl = *impl_;
  if (impl.boxes.empty() || !(width > 0.0f) || !std::isfinite(width)) return;
  // A triangle nearer than width to p has its box within width (times 1 + rounding) plus the
  // rounding of its closest point (a few ulps of the coordinates) of p.
  reach_ = width * (1.0f + kSlack) + kSlack * impl.extent;
  glm::vec3 lo = impl.boxes[0][0], hi = impl.boxes[0][1];
  for (const auto& box : impl.boxes) lo = glm::min(lo, box[0]), hi = glm::max(hi, box[1]);
  lo_ = lo - glm::vec3(reach_);
  hi_ = hi + glm::vec3(reach_);
  constexpr int kMaxCells = 128;
  const glm::vec3 size = hi_ - lo_;
  cell_ = std::max({width, size.x / kMaxCells, size.y / kMaxCells, size.z / kMaxCells});
  for (int a = 0; a < 3; ++a) dims_[a] = std::clamp(int(size[a] / cell_) + 1, 1, kMaxCells);
  start_.assign(size_t(dims_.x) * dims_.y * dims_.z + 1, 0);
  // Two passes over the cells each box (grown by reach) overlaps: count, then fill, so each
  // cell lists its triangles in index order.
  auto each_cell = [&](const std::array<glm::vec3, 2>& box, auto&& f) {
    const glm::ivec3 a = cell_of(box[0] - glm::vec3(reach_)), b = cell_of(box[1] + glm::vec3(reach_));
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y)
        for (int x = a.x; x <= b.x; ++x) f((size_t(z) * dims_.y + y) * dims_.x + x);
  };
  for (const auto& box : impl.boxes) each_cell(box, [&](size_t c) { ++start_[c + 1]; });
  for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  triangles_.resize(start_.back());
  std::vector<uint32_t> next(start_.begin(), start_.end() - 1);
  for (uint32_t t = 0; t < impl.boxes.size(); ++t)
    each_cell(impl.boxes[t], [&](size_t c) { triangles_[next[c]++] = t; });
}

glm::ivec3 SurfaceBand::cell_of(const glm::vec3& p) const {
  // Monotone in each coordinate, so a point inside a grown box falls in one of its cells.
  glm::ivec3 c;
  for (int a = 0; a < 3; ++a) c[a] = std::clamp(int(std::floor((p[a] - lo_[a]) / cell_)), 0, dims_[a] - 1);
  return c;
}

bool SurfaceBand::near(const glm::vec3& p) const {
  if (!(p.x >= lo_.x && p.y >= lo_.y && p.z >= lo_.z && p.x <= hi_.x && p.y <= hi_.y && p.z <= hi_.z)) return false;
  const glm::ivec3 c = cell_of(p);
  const size_t cell = (size_t(c.z) * dims_.y + c.y) * dims_.x + c.x;
  // The query's answer is below width exactly when some triangle's computed distance is.
  for (uint32_t k = start_[cell]; k < start_[cell + 1]; ++k) {
    const uint32_t t = triangles_[k];
    if (box_gap2(impl_->boxes[t], p) > reach_ * reach_) continue;
    if (triangle_distance(*impl_, p, t) < width_) return true;
  }
  return false;
}

}  // namespace spherig
