// Binding a fitted sphere set to its mesh (DESIGN.md §2 "Binding"): the vertices under the
// defining points, the points' barycentrics, and each sphere's rest relation (centre rule,
// offset, slacks, margin) chosen so that the refit at the bind pose gives the rest sphere.
#include "spherig/sphere_binding.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>
#include <glm/geometric.hpp>

#include "refit_kernel.h"
#include "spherig/byte_stream.h"
#include "spherig/sphere_refit.h"

namespace spherig {
namespace {

using glm::dvec3;

// Eigenvalues below this share of the largest count as zero when solving for affine weights
// (coplanar ring points): the centre's component off their affine hull goes to the offset.
constexpr double kAffineEigenFloor = 1e-2;
// Float nudges tried per coordinate to make the bind-pose refit bit-exact.
constexpr int kNudges = 8;

bool finite(const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

std::string sphere_name(size_t k) { return "spheres[" + std::to_string(k) + "]"; }

// Convex weights w (w_i >= 0, sum 1) towards `target`: the minimum-norm affine weights that
// give the point of the points' affine hull nearest `target`, shrunk towards the mean (w_i = 1/n)
// just enough that none is negative. A negative or large weight amplifies the points' motion in
// the centre: on CesiumMan a chest sphere bound to 4 near-coplanar points grew from 5.0 to 6.8 %
// of D when the shoulders moved (docs/refit.md); a convex combination moves no farther than its
// points do. The part of the rest centre the combination does not reach goes to the offset.
void affine_weights(std::span<const glm::vec3> points, const dvec3& target, std::span<float> w) {
  const size_t n = points.size();
  dvec3 mean(0.0);
  for (const glm::vec3& p : points) mean += dvec3(p);
  mean /= double(n);
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  for (const glm::vec3& p : points) {
    const Eigen::Vector3d d(p.x - mean.x, p.y - mean.y, p.z - mean.z);
    s += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(s);
  const Eigen::Vector3d goal(target.x - mean.x, target.y - mean.y, target.z - mean.z);
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  const double top = eig.eigenvalues().maxCoeff();
  for (int j = 0; j < 3; ++j) {
    const double lambda = eig.eigenvalues()[j];
    if (lambda > kAffineEigenFloor * top && lambda > 0.0)
      a += eig.eigenvectors().col(j) * (eig.eigenvectors().col(j).dot(goal) / lambda);
  }
  std::vector<double> step(n);
  double scale = 1.0;  // the largest t <= 1 with 1/n + t * step_i >= 0 for every i
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d(points[i].x - mean.x, points[i].y - mean.y, points[i].z - mean.z);
    step[i] = d.dot(a);
    if (step[i] < 0.0) scale = std::min(scale, (1.0 / double(n)) / -step[i]);
  }
  for (size_t i = 0; i < n; ++i) w[i] = float(std::max(0.0, 1.0 / double(n) + scale * step[i]));
}

constexpr uint8_t kMagic[4] = {'S', 'P', 'H', 'B'};
constexpr size_t kHeaderBytes = 4 + 4 * 5;  // magic, version, vertices, points, spheres, max_points
constexpr size_t kPointBytes = 12 + 12 + 4 + 4;
constexpr size_t kSphereBytes = 4 + 1 + 1 + 12 + 12 + 4 + 4 + 16;  // offset, rule, frame, offset, residual, depth, margin, rest
// A points frame needs its three rest points this far from collinear (sin² of their angle):
// nearer, the frame's normal would swing with rounding-level motion.
constexpr double kMinFrameSin2 = 1e-4;

// One bound point before slots are assigned: its three vertex ids and weights.
struct BoundPoint {
  glm::uvec3 corners;
  glm::vec3 weights;
};

// The points of one sphere the binding keeps (BindOptions): the first, then farthest-point
// sampling over the candidates (snapped corners or whole contacts), duplicates dropped.
void select_points(const TriangleMesh& mesh, std::span<const SurfaceSample> contacts, const Sphere& rest,
                   bool gap, const BindOptions& options, std::vector<BoundPoint>& out) {
  const auto& pos = mesh.positions;
  auto whole = [&](const SurfaceSample& s) {
    const float u = s.barycentric.x, v = s.barycentric.y;
    return BoundPoint{mesh.triangles[s.triangle], {1.0f - u - v, u, v}};
  };
  auto where = [&](const BoundPoint& p) {
    return p.weights.x * pos[p.corners.x] + p.weights.y * pos[p.corners.y] + p.weights.z * pos[p.corners.z];
  };
  const uint32_t limit = gap ? options.gap_points : options.level_points;
  const size_t n = contacts.size();
  if (limit == 0 || (limit >= n && !options.snap_to_vertices)) {
    for (const SurfaceSample& s : contacts) out.push_back(whole(s));
    return;
  }
  // The first point: the touched sample of a gap sphere, else the contact farthest from the centre.
  size_t first = 0;
  if (!gap) {
    double best = -1.0;
    for (size_t i = 0; i < n; ++i) {
      const double d = glm::distance(dvec3(where(whole(contacts[i]))), dvec3(rest.center));
      if (d > best) best = d, first = i;
    }
  }
  std::vector<BoundPoint> candidates;
  candidates.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    if (i == first) continue;
    BoundPoint p = whole(contacts[i]);
    if (options.snap_to_vertices) {
      const int corner = p.weights.x >= p.weights.y && p.weights.x >= p.weights.z ? 0 : p.weights.y >= p.weights.z ? 1 : 2;
      const uint32_t v = p.corners[corner];
      p = {{v, v, v}, {1.0f, 0.0f, 0.0f}};
      bool seen = false;
      for (const BoundPoint& q : candidates) seen = seen || q.corners.x == v;
      if (seen) continue;
    }
    candidates.push_back(p);
  }
  const size_t base = out.size();
  out.push_back(whole(contacts[first]));
  std::vector<double> gap_to_kept(candidates.size(), std::numeric_limits<double>::infinity());
  std::vector<bool> taken(candidates.size(), false);
  while (out.size() - base < limit && out.size() - base < candidates.size() + 1) {
    const dvec3 last(where(out.back()));
    size_t pick = candidates.size();
    double best = -1.0;
    for (size_t i = 0; i < candidates.size(); ++i) {
      if (taken[i]) continue;
      gap_to_kept[i] = std::min(gap_to_kept[i], glm::distance(dvec3(where(candidates[i])), last));
      if (gap_to_kept[i] > best) best = gap_to_kept[i], pick = i;
    }
    if (pick == candidates.size() || !(best > 0.0)) break;  // the rest coincide with kept points
    taken[pick] = true;
    out.push_back(candidates[pick]);
  }
}

}  // namespace

Result<SphereBinding> bind_spheres(const TriangleMesh& bind_mesh, const SphereSet& set, const BindOptions& options) {
  const auto& tris = bind_mesh.triangles;
  const auto& pos = bind_mesh.positions;
  SphereBinding b;
  for (size_t k = 0; k < set.spheres.size(); ++k) {
    const FittedSphere& fs = set.spheres[k];
    if (fs.contact_count == 0) return Error{"bind: " + sphere_name(k) + " has no defining points"};
    if (size_t(fs.first_contact) + fs.contact_count > set.contacts.size())
      return Error{"bind: " + sphere_name(k) + ": contacts out of range"};
    if (!finite(fs.sphere.center) || !std::isfinite(fs.sphere.radius) || fs.sphere.radius < 0.0f)
      return Error{"bind: " + sphere_name(k) + ": non-finite or negative sphere"};
    for (const SurfaceSample& s : set.contacts_of(k)) {
      if (s.triangle >= tris.size())
        return Error{"bind: " + sphere_name(k) + ": contact triangle " + std::to_string(s.triangle) +
                     " >= " + std::to_string(tris.size())};
      const glm::uvec3 t = tris[s.triangle];
      for (int j = 0; j < 3; ++j) {
        if (t[j] >= pos.size())
          return Error{"bind: triangles[" + std::to_string(s.triangle) + "]: vertex " + std::to_string(t[j]) +
                       " >= " + std::to_string(pos.size())};
        if (!finite(pos[t[j]])) return Error{"bind: positions[" + std::to_string(t[j]) + "] is not finite"};
      }
      if (!std::isfinite(s.barycentric.x) || !std::isfinite(s.barycentric.y))
        return Error{"bind: " + sphere_name(k) + ": non-finite barycentric"};
    }
  }
  std::vector<BoundPoint> kept;
  std::vector<uint32_t> kept_offsets{0};
  for (size_t k = 0; k < set.spheres.size(); ++k) {
    const FittedSphere& fs = set.spheres[k];
    select_points(bind_mesh, set.contacts_of(k), fs.sphere, fs.level == kGapLevel, options, kept);
    kept_offsets.push_back(uint32_t(kept.size()));
  }
  for (const BoundPoint& p : kept)
    for (int j = 0; j < 3; ++j) b.vertices.push_back(p.corners[j]);
  std::sort(b.vertices.begin(), b.vertices.end());
  b.vertices.erase(std::unique(b.vertices.begin(), b.vertices.end()), b.vertices.end());
  auto slot = [&](uint32_t v) {
    return uint32_t(std::lower_bound(b.vertices.begin(), b.vertices.end(), v) - b.vertices.begin());
  };

  const size_t spheres = set.spheres.size();
  b.sphere_offsets.reserve(spheres + 1);
  b.sphere_offsets.push_back(0);
  for (size_t k = 0; k < spheres; ++k) {
    const FittedSphere& fs = set.spheres[k];
    for (uint32_t i = kept_offsets[k]; i < kept_offsets[k + 1]; ++i) {
      const glm::uvec3 t = kept[i].corners;
      b.point_slots.push_back({slot(t.x), slot(t.y), slot(t.z)});
      b.point_weights.push_back(kept[i].weights);
    }
    b.sphere_offsets.push_back(uint32_t(b.point_slots.size()));
    b.max_points = std::max(b.max_points, kept_offsets[k + 1] - kept_offsets[k]);
    b.rules.push_back(fs.level == kGapLevel       ? CentreRule::kTangent
                      : fs.method == FitMethod::kM2 ? (options.min_ball_per_frame ? CentreRule::kMinBall : CentreRule::kAffine)
                      : fs.method == FitMethod::kM1A ? CentreRule::kAffine
                                                     : CentreRule::kMean);
    b.depths.push_back(fs.level == kGapLevel ? fs.sphere.radius : 0.0f);
    b.rest.push_back(fs.sphere);
  }
  b.point_centre_weights.assign(b.point_count(), 0.0f);
  b.point_slack.assign(b.point_count(), 0.0f);
  b.frames.assign(spheres, OffsetFrame::kTriangle);
  b.centre_offsets.assign(spheres, glm::vec3(0.0f));
  b.centre_residuals.assign(spheres, glm::vec3(0.0f));
  b.margins.assign(spheres, 0.0f);

  // The rest relation, from the bind-pose points.
  std::vector<glm::vec3> skinned(b.vertices.size());
  for (size_t j = 0; j < b.vertices.size(); ++j) skinned[j] = pos[b.vertices[j]];
  RefitBuffers buffers(b);
  evaluate_points(b, skinned, buffers.points);
  for (uint32_t k = 0; k < spheres; ++k) {
    const Sphere& rest = b.rest[k];
    const uint32_t first = b.first_point(k), count = b.point_count(k);
    const auto points = std::span<const glm::vec3>(buffers.points).subspan(first, count);
    if (b.rules[k] == CentreRule::kAffine)
      affine_weights(points, dvec3(rest.center), std::span(b.point_centre_weights).subspan(first, count));
    if (b.rules[k] == CentreRule::kTangent) {
      const glm::uvec3 t = b.point_slots[first];
      const glm::vec3 n = glm::cross(skinned[t.y] - skinned[t.x], skinned[t.z] - skinned[t.x]);
      if (!(glm::length(n) > 0.0f))
        return Error{"bind: " + sphere_name(k) + ": gap sphere's touched triangle " +
                     std::to_string(set.contacts[set.spheres[k].first_contact].triangle) + " has zero area"};
    }
    dvec3 rule;
    RefitSupport support;
    if (!detail::rule_centre(b, k, skinned, points, buffers.scratch, support, rule))
      return Error{"bind: " + sphere_name(k) + ": non-finite points"};
    // The offset lives in a frame that turns with the body: the first point's triangle, or
    // (point_frame) the sphere's first three points when they span a plane at rest.
    if (options.point_frame && b.rules[k] != CentreRule::kTangent && count >= 3) {
      const dvec3 e = dvec3(points[1]) - dvec3(points[0]), f = dvec3(points[2]) - dvec3(points[0]);
      const dvec3 n = glm::cross(e, f);
      if (glm::dot(n, n) > kMinFrameSin2 * glm::dot(e, e) * glm::dot(f, f)) b.frames[k] = OffsetFrame::kPoints;
    }
    const glm::dmat3 frame = detail::offset_frame(b, k, skinned, points);
    const dvec3 offset = glm::transpose(frame) * (dvec3(rest.center) - rule);
    b.centre_offsets[k] = glm::vec3(offset);
    // Make the rounded centre the rest centre: the offset turns with the frame, so its ulps move
    // the centre off the float grid; a bind-space residual, nudged per axis, takes the rest.
    b.centre_residuals[k] = glm::vec3(dvec3(rest.center) - (rule + frame * dvec3(b.centre_offsets[k])));
    for (int axis = 0; axis < 3; ++axis) {
      for (int step = 0; step < kNudges; ++step) {
        const float got = detail::offset_centre(b, k, rule, frame)[axis], want = rest.center[axis];
        if (got == want) break;
        float& o = b.centre_residuals[k][axis];
        o = std::nextafter(o, got < want ? std::numeric_limits<float>::infinity()
                                         : -std::numeric_limits<float>::infinity());
      }
    }
    const glm::vec3 centre = detail::offset_centre(b, k, rule, frame);
    {
      // Points may lie outside the rest sphere (a gap sphere's covered samples by up to epsilon,
      // snapped vertices, trimmed spheres): keep that overhang as their slack.
      for (uint32_t i = 0; i < count; ++i) {
        const double over = glm::distance(dvec3(centre), dvec3(points[i])) - double(rest.radius);
        float s = float(std::max(0.0, over));
        if (double(s) < over) s = std::nextafter(s, std::numeric_limits<float>::infinity());
        b.point_slack[first + i] = s;
      }
    }
    const double far = detail::farthest(b, k, centre, points);
    float& m = b.margins[k];
    m = float(std::max(0.0, double(rest.radius) - far));
    for (int step = 0; step < kNudges; ++step) {
      const float got = detail::offset_radius(b, k, far);
      if (got == rest.radius) break;
      if (got > rest.radius && m == 0.0f) break;  // a point outside the rest sphere: contain it
      m = std::max(0.0f, std::nextafter(m, got < rest.radius ? std::numeric_limits<float>::infinity() : 0.0f));
    }
    if (!finite(b.centre_offsets[k]) || !finite(b.centre_residuals[k]) || !std::isfinite(m))
      return Error{"bind: " + sphere_name(k) + ": non-finite rest relation"};
  }
  return b;
}

Status validate_binding(const SphereBinding& b) {
  const size_t spheres = b.rules.size(), points = b.point_slots.size(), vertices = b.vertices.size();
  if (b.point_weights.size() != points || b.point_centre_weights.size() != points || b.point_slack.size() != points)
    return Error{"binding: per-point arrays differ in size"};
  if (b.sphere_offsets.size() != spheres + 1 || b.frames.size() != spheres || b.centre_offsets.size() != spheres ||
      b.centre_residuals.size() != spheres || b.depths.size() != spheres ||
      b.margins.size() != spheres || b.rest.size() != spheres)
    return Error{"binding: per-sphere arrays differ in size"};
  for (size_t j = 1; j < vertices; ++j)
    if (b.vertices[j] <= b.vertices[j - 1]) return Error{"binding: vertices[" + std::to_string(j) + "] not ascending"};
  if (b.sphere_offsets[0] != 0 || b.sphere_offsets[spheres] != points)
    return Error{"binding: sphere_offsets do not span the points"};
  uint32_t most = 0;
  for (size_t k = 0; k < spheres; ++k) {
    if (b.sphere_offsets[k + 1] <= b.sphere_offsets[k])
      return Error{"binding: " + sphere_name(k) + " has no points or offsets descend"};
    most = std::max(most, b.sphere_offsets[k + 1] - b.sphere_offsets[k]);
    if (uint8_t(b.rules[k]) > uint8_t(CentreRule::kTangent))
      return Error{"binding: " + sphere_name(k) + ": unknown centre rule " + std::to_string(int(b.rules[k]))};
    if (uint8_t(b.frames[k]) > uint8_t(OffsetFrame::kPoints))
      return Error{"binding: " + sphere_name(k) + ": unknown offset frame " + std::to_string(int(b.frames[k]))};
    if (b.frames[k] == OffsetFrame::kPoints && b.sphere_offsets[k + 1] - b.sphere_offsets[k] < 3)
      return Error{"binding: " + sphere_name(k) + ": a points frame needs 3 points"};
    if (!finite(b.centre_offsets[k]) || !finite(b.centre_residuals[k]) || !std::isfinite(b.depths[k]) || !(b.margins[k] >= 0.0f) ||
        !std::isfinite(b.margins[k]) || !finite(b.rest[k].center) || !(b.rest[k].radius >= 0.0f) ||
        !std::isfinite(b.rest[k].radius))
      return Error{"binding: " + sphere_name(k) + ": non-finite or negative value"};
  }
  if (most != b.max_points) return Error{"binding: max_points " + std::to_string(b.max_points) + " != " + std::to_string(most)};
  for (size_t i = 0; i < points; ++i) {
    const glm::uvec3 s = b.point_slots[i];
    if (s.x >= vertices || s.y >= vertices || s.z >= vertices)
      return Error{"binding: points[" + std::to_string(i) + "]: vertex slot out of range"};
    if (!finite(b.point_weights[i]) || !std::isfinite(b.point_centre_weights[i]) || !(b.point_slack[i] >= 0.0f) ||
        !std::isfinite(b.point_slack[i]))
      return Error{"binding: points[" + std::to_string(i) + "]: non-finite or negative value"};
  }
  return {};
}

std::vector<uint8_t> serialize_binding(const SphereBinding& b) {
  ByteWriter w;
  const size_t vertices = b.vertices.size(), points = b.point_slots.size(), spheres = b.rules.size();
  w.bytes.reserve(kHeaderBytes + 4 * vertices + kPointBytes * points + kSphereBytes * spheres + 4 + 8);
  for (uint8_t c : kMagic) w.u8(c);
  w.u32(kBindingFormatVersion);
  w.u32(uint32_t(vertices));
  w.u32(uint32_t(points));
  w.u32(uint32_t(spheres));
  w.u32(b.max_points);
  for (uint32_t v : b.vertices) w.u32(v);
  for (const glm::uvec3& s : b.point_slots) w.u32(s.x), w.u32(s.y), w.u32(s.z);
  for (const glm::vec3& v : b.point_weights) w.vec3(v);
  for (float v : b.point_centre_weights) w.f32(v);
  for (float v : b.point_slack) w.f32(v);
  for (uint32_t v : b.sphere_offsets) w.u32(v);
  for (CentreRule r : b.rules) w.u8(uint8_t(r));
  for (OffsetFrame f : b.frames) w.u8(uint8_t(f));
  for (const glm::vec3& v : b.centre_offsets) w.vec3(v);
  for (const glm::vec3& v : b.centre_residuals) w.vec3(v);
  for (float v : b.depths) w.f32(v);
  for (float v : b.margins) w.f32(v);
  for (const Sphere& s : b.rest) w.vec3(s.center), w.f32(s.radius);
  w.u64(fnv1a64(w.bytes));
  return std::move(w.bytes);
}

Result<SphereBinding> deserialize_binding(std::span<const uint8_t> bytes) {
  if (bytes.size() < kHeaderBytes) return Error{"binding blob: " + std::to_string(bytes.size()) + " bytes, shorter than its header"};
  if (std::memcmp(bytes.data(), kMagic, 4) != 0) return Error{"binding blob: bad magic (not an SPHB blob)"};
  ByteReader r(bytes.subspan(4));
  const uint32_t version = r.u32();
  if (version != kBindingFormatVersion)
    return Error{"binding blob: format version " + std::to_string(version) + ", this build reads " +
                 std::to_string(kBindingFormatVersion) + " (re-run spherig fit to rewrite the .sphb)"};
  const uint64_t vertices = r.u32(), points = r.u32(), spheres = r.u32();
  SphereBinding b;
  b.max_points = r.u32();
  // The sphere_offsets array has spheres + 1 entries (4 bytes) beyond kSphereBytes per sphere.
  const uint64_t expected = kHeaderBytes + 4 * vertices + kPointBytes * points + kSphereBytes * spheres + 4 + 8;
  if (bytes.size() != expected)
    return Error{"binding blob: " + std::to_string(bytes.size()) + " bytes, the header's counts need " +
                 std::to_string(expected) + (bytes.size() < expected ? " (truncated)" : " (trailing bytes)")};
  ByteReader tail(bytes.subspan(expected - 8));
  if (tail.u64() != fnv1a64(bytes.first(expected - 8))) return Error{"binding blob: checksum mismatch (corrupt data)"};
  b.vertices.resize(vertices);
  for (auto& v : b.vertices) v = r.u32();
  b.point_slots.resize(points);
  for (auto& s : b.point_slots) {
    const uint32_t x = r.u32(), y = r.u32();
    s = {x, y, r.u32()};
  }
  b.point_weights.resize(points);
  for (auto& v : b.point_weights) v = r.vec3();
  b.point_centre_weights.resize(points);
  for (auto& v : b.point_centre_weights) v = r.f32();
  b.point_slack.resize(points);
  for (auto& v : b.point_slack) v = r.f32();
  b.sphere_offsets.resize(spheres + 1);
  for (auto& v : b.sphere_offsets) v = r.u32();
  b.rules.resize(spheres);
  for (auto& v : b.rules) v = CentreRule(r.u8());
  b.frames.resize(spheres);
  for (auto& v : b.frames) v = OffsetFrame(r.u8());
  b.centre_offsets.resize(spheres);
  for (auto& v : b.centre_offsets) v = r.vec3();
  b.centre_residuals.resize(spheres);
  for (auto& v : b.centre_residuals) v = r.vec3();
  b.depths.resize(spheres);
  for (auto& v : b.depths) v = r.f32();
  b.margins.resize(spheres);
  for (auto& v : b.margins) v = r.f32();
  b.rest.resize(spheres);
  for (auto& s : b.rest) {
    s.center = r.vec3();
    s.radius = r.f32();
  }
  if (Status ok = validate_binding(b); !ok) return Error{"binding blob: " + ok.message()};
  return b;
}

}  // namespace spherig
