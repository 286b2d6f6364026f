// Exact region-pair contact on Embree 3's BVH–BVH collision (rtcCollide), the fastest option
// measured in issue 6 (1.3–1.6 ms per frame for two 12.8k-triangle regions, against Bullet
// GImpact 1.8 ms and FCL 6.5 ms). Layout: one Embree scene per region holding one
// RTC_GEOMETRY_TYPE_USER geometry whose primitives are the region's triangles; the bounds
// callback returns each triangle's box grown by τ/2 and rounded outwards, so overlapping boxes
// include every triangle pair within τ. Scenes are DYNAMIC with quality LOW and geometries
// REFIT, so update() refits the topology-fixed BVHs instead of rebuilding them. The collide
// callback runs the exact narrow phase (triangle_tests.h) on each candidate pair.
#include "spherig/exact_contact.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/common.hpp>

#include "spherig/mesh_topology.h"
#include "spherig/triangle_tests.h"

namespace spherig {
namespace {

struct Box {
  glm::vec3 lo, hi;
};

bool finite(const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

bool overlap(const Box& a, const Box& b) {
  return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y &&
         a.lo.z <= b.hi.z && b.lo.z <= a.hi.z;
}

// One region: its triangles (original ids, ascending) and its Embree scene.
struct Region {
  const std::vector<Box>* boxes = nullptr;  // all triangles' boxes, owned by the query
  std::vector<uint32_t> triangles;
  RTCScene scene = nullptr;
  RTCGeometry geometry = nullptr;  // owned by the scene
};

void on_embree_error(void* user, RTCError code, const char* text) {
  auto* message = static_cast<std::string*>(user);
  if (message->empty())
    *message = "Embree error " + std::to_string(int(code)) + ": " + (text ? text : "(no message)");
}

}  // namespace

struct ExactContactQuery::Impl {
  RTCDevice device = nullptr;
  std::vector<uint32_t> labels;  // ascending, by dense region index
  std::vector<Region> regions;   // by dense region index; never resized after create()
  std::vector<glm::uvec3> triangles;
  std::vector<glm::uvec3> welded;  // triangles on welded vertex ids
  std::vector<glm::vec3> positions;
  std::vector<Box> boxes;  // per triangle, grown by τ/2, rounded outwards
  float threshold = 0.0f;
  std::string embree_error;

  ~Impl() {
    for (Region& r : regions)
      if (r.scene) rtcReleaseScene(r.scene);
    if (device) rtcReleaseDevice(device);
  }

  // Dense index of `label`, or labels.size() when absent.
  size_t region_index(uint32_t label) const {
    const auto it = std::lower_bound(labels.begin(), labels.end(), label);
    return (it != labels.end() && *it == label) ? size_t(it - labels.begin()) : labels.size();
  }

  void compute_boxes() {
    // Grown by τ/2 plus 2^-21 of |coordinate| + τ/2, which exceeds the subtraction's rounding
    // (half an ulp of a result no larger than that): the float box contains the exact one.
    const float h = 0.5f * threshold;
    for (size_t t = 0; t < triangles.size(); ++t) {
      const glm::vec3 &a = positions[triangles[t].x], &b = positions[triangles[t].y], &c = positions[triangles[t].z];
      const glm::vec3 lo = glm::min(glm::min(a, b), c), hi = glm::max(glm::max(a, b), c);
      boxes[t] = {lo - (h + (glm::abs(lo) + h) * 0x1p-21f), hi + (h + (glm::abs(hi) + h) * 0x1p-21f)};
    }
  }
};

namespace {

void region_bounds(const RTCBoundsFunctionArguments* args) {
  const auto* region = static_cast<const Region*>(args->geometryUserPtr);
  const Box& b = (*region->boxes)[region->triangles[args->primID]];
  *args->bounds_o = RTCBounds{b.lo.x, b.lo.y, b.lo.z, 0.0f, b.hi.x, b.hi.y, b.hi.z, 0.0f};
}

// Least squared distance between a vertex of triangle a and one of b.
double vertex_gap_squared(const std::vector<glm::vec3>& p, const glm::uvec3& a, const glm::uvec3& b) {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const glm::dvec3 d = glm::dvec3(p[a[i]]) - glm::dvec3(p[b[j]]);
      best = std::min(best, d.x * d.x + d.y * d.y + d.z * d.z);
    }
  return best;
}

// The narrow phase for one region pair, accumulating into `out`.
struct PairTest {
  const ExactContactQuery::Impl* m;
  const Region* a;
  const Region* b;
  ExactPairContact* out;
  bool first_only;
  bool done = false;

  void test(uint32_t ta, uint32_t tb) {
    const glm::uvec3 wa = m->welded[ta], wb = m->welded[tb];
    for (int i = 0; i < 3; ++i)
      if (wa[i] == wb.x || wa[i] == wb.y || wa[i] == wb.z) return;
    const std::vector<glm::vec3>& p = m->positions;
    const glm::uvec3 fa = m->triangles[ta], fb = m->triangles[tb];
    const glm::vec3 &a0 = p[fa.x], &a1 = p[fa.y], &a2 = p[fa.z], &b0 = p[fb.x], &b1 = p[fb.y], &b2 = p[fb.z];
    const double tau = m->threshold, kSlack = 1e-6;
    // Most candidates from τ-grown boxes are farther than τ: a separating face plane drops them
    // before the exact predicates (τ > 0 so that a positive gap also rules out intersection).
    const double gap = triangle_distance_lower_bound(a0, a1, a2, b0, b1, b2);
    if (tau > 0.0 && gap > tau * (1.0 + kSlack)) return;
    if (triangles_intersect(a0, a1, a2, b0, b1, b2)) {
      ++out->intersecting_pairs;
      out->min_distance = 0.0;
    } else if ((first_only || gap * (1.0 - kSlack) >= out->min_distance) && vertex_gap_squared(p, fa, fb) <= tau * tau) {
      // The pair cannot lower min_distance, so only "within τ?" matters: two vertices within τ
      // settle it without the 15 feature distances.
      ++out->close_pairs;
    } else {
      const double d = separated_triangle_distance(a0, a1, a2, b0, b1, b2);
      if (!(d <= tau)) return;
      ++out->close_pairs;
      out->min_distance = std::min(out->min_distance, d);
    }
    out->contact = true;
    done = first_only;
  }
};

void on_collide(void* user, RTCCollision* collisions, unsigned int count) {
  auto* t = static_cast<PairTest*>(user);
  for (unsigned int i = 0; i < count && !t->done; ++i)
    t->test(t->a->triangles[collisions[i].primID0], t->b->triangles[collisions[i].primID1]);
}

}  // namespace

ExactContactQuery::ExactContactQuery(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ExactContactQuery::ExactContactQuery(ExactContactQuery&&) noexcept = default;
ExactContactQuery& ExactContactQuery::operator=(ExactContactQuery&&) noexcept = default;
ExactContactQuery::~ExactContactQuery() = default;

Result<ExactContactQuery> ExactContactQuery::create(const TriangleMesh& mesh,
                                                    std::span<const uint32_t> region_of_triangle,
                                                    float threshold) {
  const size_t nt = mesh.triangles.size(), nv = mesh.positions.size();
  if (region_of_triangle.size() != nt)
    return Error{"exact contact: " + std::to_string(region_of_triangle.size()) + " region labels for " +
                 std::to_string(nt) + " triangles"};
  if (!std::isfinite(threshold) || threshold < 0.0f)
    return Error{"exact contact: threshold " + std::to_string(threshold) + " is not finite and >= 0"};
  if (nt >= UINT32_MAX || nv >= UINT32_MAX) return Error{"exact contact: mesh too large"};
  for (size_t v = 0; v < nv; ++v)
    if (!finite(mesh.positions[v]))
      return Error{"exact contact: positions[" + std::to_string(v) + "] is not finite"};
  for (size_t t = 0; t < nt; ++t) {
    const glm::uvec3& f = mesh.triangles[t];
    if (f.x >= nv || f.y >= nv || f.z >= nv)
      return Error{"exact contact: triangles[" + std::to_string(t) + "] indexes a vertex >= " + std::to_string(nv)};
  }

  auto impl = std::make_unique<Impl>();
  Impl& m = *impl;
  m.threshold = threshold;
  m.triangles = mesh.triangles;
  m.positions = mesh.positions;
  m.boxes.resize(nt);
  const std::vector<uint32_t> weld = weld_identical_positions(mesh.positions);
  m.welded.resize(nt);
  for (size_t t = 0; t < nt; ++t)
    m.welded[t] = {weld[mesh.triangles[t].x], weld[mesh.triangles[t].y], weld[mesh.triangles[t].z]};

  m.labels.assign(region_of_triangle.begin(), region_of_triangle.end());
  std::sort(m.labels.begin(), m.labels.end());
  m.labels.erase(std::unique(m.labels.begin(), m.labels.end()), m.labels.end());
  m.regions.resize(m.labels.size());
  for (size_t t = 0; t < nt; ++t) m.regions[m.region_index(region_of_triangle[t])].triangles.push_back(uint32_t(t));

  m.device = rtcNewDevice("threads=1,verbose=0");
  if (!m.device)
    return Error{"exact contact: Embree device creation failed (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")"};
  rtcSetDeviceErrorFunction(m.device, on_embree_error, &m.embree_error);
  m.compute_boxes();
  for (Region& r : m.regions) {
    r.boxes = &m.boxes;
    r.scene = rtcNewScene(m.device);
    // DYNAMIC is what makes the commit refit: without it Embree 3.13 rebuilds the BVH even for
    // REFIT geometries (measured 3.0 ms against 0.19 ms for 12.9k triangles).
    rtcSetSceneFlags(r.scene, RTC_SCENE_FLAG_DYNAMIC);
    rtcSetSceneBuildQuality(r.scene, RTC_BUILD_QUALITY_LOW);
    r.geometry = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(r.geometry, unsigned(r.triangles.size()));
    rtcSetGeometryUserData(r.geometry, &r);
    rtcSetGeometryBoundsFunction(r.geometry, region_bounds, nullptr);
    rtcSetGeometryBuildQuality(r.geometry, RTC_BUILD_QUALITY_REFIT);
    rtcCommitGeometry(r.geometry);
    rtcAttachGeometry(r.scene, r.geometry);
    rtcReleaseGeometry(r.geometry);
    rtcCommitScene(r.scene);
  }
  if (!m.embree_error.empty()) return Error{"exact contact: " + m.embree_error};
  return ExactContactQuery(std::move(impl));
}

Status ExactContactQuery::update(std::span<const glm::vec3> positions) {
  Impl& m = *impl_;
  if (positions.size() != m.positions.size())
    return Error{"exact contact: update with " + std::to_string(positions.size()) + " positions, expected " +
                 std::to_string(m.positions.size())};
  for (size_t v = 0; v < positions.size(); ++v)
    if (!finite(positions[v]))
      return Error{"exact contact: update positions[" + std::to_string(v) + "] is not finite"};
  std::copy(positions.begin(), positions.end(), m.positions.begin());
  m.compute_boxes();
  for (Region& r : m.regions) {
    rtcCommitGeometry(r.geometry);  // marks the geometry modified: the scene commit refits it
    rtcCommitScene(r.scene);
  }
  if (!m.embree_error.empty()) return Error{"exact contact: " + m.embree_error};
  return {};
}

Status ExactContactQuery::query(std::span<const RegionPair> pairs, std::span<ExactPairContact> out,
                                ExactContactMode mode, ContactBroadPhase broad_phase) const {
  const Impl& m = *impl_;
  if (out.size() != pairs.size())
    return Error{"exact contact: " + std::to_string(out.size()) + " outputs for " + std::to_string(pairs.size()) + " pairs"};
  for (size_t i = 0; i < pairs.size(); ++i)
    if (pairs[i].a == pairs[i].b)
      return Error{"exact contact: pairs[" + std::to_string(i) + "] tests region " + std::to_string(pairs[i].a) +
                   " against itself"};
  for (size_t i = 0; i < pairs.size(); ++i) {
    out[i] = ExactPairContact{};
    const size_t ia = m.region_index(pairs[i].a), ib = m.region_index(pairs[i].b);
    if (ia == m.labels.size() || ib == m.labels.size()) continue;
    PairTest test{&m, &m.regions[ia], &m.regions[ib], &out[i], mode == ExactContactMode::kFirst};
    if (broad_phase == ContactBroadPhase::kEmbreeCollide) {
      rtcCollide(test.a->scene, test.b->scene, on_collide, &test);
    } else {
      for (uint32_t ta : test.a->triangles) {
        const Box& box = m.boxes[ta];
        for (uint32_t tb : test.b->triangles)
          if (overlap(box, m.boxes[tb])) test.test(ta, tb);
        if (test.done) break;
      }
    }
  }
  return {};
}

float ExactContactQuery::threshold() const { return impl_->threshold; }
uint32_t ExactContactQuery::vertex_count() const { return uint32_t(impl_->positions.size()); }

}  // namespace spherig
