// Per-frame closed-form refit (DESIGN.md §2): M1 mean, M2 minimum ball (Welzl, warm-started from
// last frame's support, min_ball.h), M1-A as a fixed affine combination, gap spheres tangent at
// their touched sample; radius to the farthest point. Rule details in sphere_binding.h.
#include "spherig/sphere_refit.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "refit_kernel.h"
#include "spherig/min_ball.h"

namespace spherig {

using glm::dvec3;

namespace detail {
namespace {

// Square roots of two lanes at once: one SSE2 instruction (the refit is bound by the square-root
// unit, and a packed root costs what a scalar one does), correctly rounded, so the bits of
// std::sqrt; no errno check either. Scalar elsewhere.
struct Roots {
  double a, b;
};
Roots sqrt2(double a, double b) {
#if defined(__SSE2__)
  const __m128d r = _mm_sqrt_pd(_mm_set_pd(b, a));
  return {_mm_cvtsd_f64(r), _mm_cvtsd_f64(_mm_unpackhi_pd(r, r))};
#else
  return {std::sqrt(a), std::sqrt(b)};
#endif
}

// 1 / sqrt of two lanes, the bits of 1.0 / std::sqrt (packed division as well).
Roots inverse_sqrt2(double a, double b) {
#if defined(__SSE2__)
  const __m128d r = _mm_div_pd(_mm_set1_pd(1.0), _mm_sqrt_pd(_mm_set_pd(b, a)));
  return {_mm_cvtsd_f64(r), _mm_cvtsd_f64(_mm_unpackhi_pd(r, r))};
#else
  return {1.0 / std::sqrt(a), 1.0 / std::sqrt(b)};
#endif
}

}  // namespace

bool rule_centre(const SphereBinding& binding, uint32_t k, std::span<const glm::vec3> skinned,
                 std::span<const glm::vec3> points, std::span<uint32_t> scratch, RefitSupport& support,
                 dvec3& centre) {
  const uint32_t first = binding.first_point(k);
  switch (binding.rules[k]) {
    case CentreRule::kMean: {
      dvec3 sum(0.0);
      for (const glm::vec3& p : points) sum += dvec3(p);
      centre = sum / double(points.size());
      return true;
    }
    case CentreRule::kMinBall: {
      auto ball = min_ball(points, std::span<const uint32_t>(support.index.data(), support.size),
                           scratch.first(points.size()));
      if (!ball) return false;
      support.index = ball.value().support;
      support.size = ball.value().support_size;
      centre = dvec3(ball.value().sphere.center);
      return true;
    }
    case CentreRule::kAffine: {
      dvec3 sum(0.0);
      for (uint32_t i = 0; i < points.size(); ++i)
        sum += double(binding.point_centre_weights[first + i]) * dvec3(points[i]);
      centre = sum;
      return true;
    }
    case CentreRule::kTangent: {
      const glm::uvec3 t = binding.point_slots[first];
      const dvec3 a(skinned[t.x]), b(skinned[t.y]), c(skinned[t.z]);
      const dvec3 n = glm::cross(b - a, c - a);
      const double len = glm::length(n);
      // A triangle collapsed in this frame has no normal: keep the rest offset from the sample.
      centre = dvec3(points[0]);
      if (len > 0.0) centre -= (double(binding.depths[k]) / len) * n;
      return true;
    }
  }
  return false;
}

glm::dmat3 offset_frame(const SphereBinding& binding, uint32_t k, std::span<const glm::vec3> skinned,
                        std::span<const glm::vec3> points) {
  const glm::uvec3 t = binding.point_slots[binding.first_point(k)];
  const bool spread = binding.frames[k] == OffsetFrame::kPoints;
  const dvec3 a(spread ? points[0] : skinned[t.x]);
  const dvec3 e = dvec3(spread ? points[1] : skinned[t.y]) - a, f = dvec3(spread ? points[2] : skinned[t.z]) - a;
  const dvec3 n = glm::cross(e, f);
  // normalize(v) is v * (1 / sqrt(dot(v, v))) in GLM and sqrt(q) > 0 iff q > 0: one square root
  // per vector instead of two, the same bits.
  const double e2 = glm::dot(e, e), n2 = glm::dot(n, n);
  if (!(e2 > 0.0) || !(n2 > 0.0)) return glm::dmat3(1.0);
  const Roots inv = inverse_sqrt2(e2, n2);
  const dvec3 x = e * inv.a, z = n * inv.b;
  return glm::dmat3(x, glm::cross(z, x), z);
}

glm::vec3 offset_centre(const SphereBinding& binding, uint32_t k, const dvec3& rule, const glm::dmat3& frame) {
  const dvec3 c = rule + frame * dvec3(binding.centre_offsets[k]) + dvec3(binding.centre_residuals[k]);
  // volatile: keep the float round trip (see float_sphere.cpp).
  volatile float x = float(c.x), y = float(c.y), z = float(c.z);
  return {x, y, z};
}

double farthest(const SphereBinding& binding, uint32_t k, const glm::vec3& centre,
                std::span<const glm::vec3> points) {
  const uint32_t first = binding.first_point(k);
  const dvec3 c(centre);
  // One square root per point (two at a time) and no branch on the slack (sqrt(d2) - 0 is
  // sqrt(d2) exactly): most points have slack, in no predictable order.
  const float* slack = binding.point_slack.data() + first;
  auto d2 = [&](uint32_t i) {
    const dvec3 d = dvec3(points[i]) - c;
    return glm::dot(d, d);
  };
  double far = 0.0;
  const uint32_t n = uint32_t(points.size());
  for (uint32_t i = 0; i < n; i += 2) {
    const uint32_t j = i + 1 < n ? i + 1 : i;  // an odd count repeats its last point
    const Roots r = sqrt2(d2(i), d2(j));
    far = std::max(far, r.a - double(slack[i]));
    far = std::max(far, r.b - double(slack[j]));
  }
  return far;
}

float offset_radius(const SphereBinding& binding, uint32_t k, double far) {
  const double r = far + double(binding.margins[k]);
  const float out = float(r);
  // Round up without a branch or a libm call: r >= 0, so the next float up is the next bit
  // pattern (NaN and infinity stay as they are: NaN < r and inf < r are false).
  return std::bit_cast<float>(std::bit_cast<uint32_t>(out) + uint32_t(double(out) < r));
}

}  // namespace detail

void evaluate_points(const SphereBinding& binding, std::span<const glm::vec3> skinned,
                     std::span<glm::vec3> points) {
  const uint32_t n = binding.point_count();
  for (uint32_t i = 0; i < n; ++i) {
    const glm::uvec3 s = binding.point_slots[i];
    const glm::vec3 w = binding.point_weights[i];
    // A point snapped to a vertex (BindOptions::snap_to_vertices, most of them) is that vertex:
    // 1 p + 0 p + 0 p gives p's bits for finite p (signed zeros included).
    if (s.x == s.y && s.x == s.z && w == glm::vec3(1.0f, 0.0f, 0.0f)) points[i] = skinned[s.x];
    else points[i] = w.x * skinned[s.x] + w.y * skinned[s.y] + w.z * skinned[s.z];
  }
}

// flatten: the kernel's pieces (shared with bind_spheres, so out of line) are inlined here; as
// calls they cost a third of the per-sphere time.
[[gnu::flatten]] Status refit_spheres(const SphereBinding& binding, std::span<const glm::vec3> skinned,
                                      RefitState state, std::span<Sphere> out) {
  const uint32_t spheres = binding.sphere_count();
  if (skinned.size() != binding.vertices.size())
    return Error{"refit: " + std::to_string(skinned.size()) + " skinned positions for " +
                 std::to_string(binding.vertices.size()) + " bound vertices"};
  if (state.points.size() < binding.point_count() || state.scratch.size() < binding.max_points ||
      state.support.size() < spheres)
    return Error{"refit: state buffers too small (use RefitBuffers(binding))"};
  if (out.size() < spheres)
    return Error{"refit: out holds " + std::to_string(out.size()) + " spheres, need " + std::to_string(spheres)};
  if (binding.frames.size() != spheres)
    return Error{"refit: binding.frames holds " + std::to_string(binding.frames.size()) + " entries for " +
                 std::to_string(spheres) + " spheres"};
  evaluate_points(binding, skinned, state.points);
  for (uint32_t k = 0; k < spheres; ++k) {
    const auto points = std::span<const glm::vec3>(state.points).subspan(binding.first_point(k), binding.point_count(k));
    dvec3 rule;
    if (!detail::rule_centre(binding, k, skinned, points, state.scratch, state.support[k], rule))
      return Error{"refit: spheres[" + std::to_string(k) + "]: non-finite points"};
    Sphere s;
    s.center = detail::offset_centre(binding, k, rule, detail::offset_frame(binding, k, skinned, points));
    s.radius = detail::offset_radius(binding, k, detail::farthest(binding, k, s.center, points));
    if (!std::isfinite(s.radius) || !std::isfinite(s.center.x) || !std::isfinite(s.center.y) ||
        !std::isfinite(s.center.z))
      return Error{"refit: spheres[" + std::to_string(k) + "]: non-finite points"};
    out[k] = s;
  }
  return {};
}

void rigid_spheres(const SphereBinding& binding, std::span<const glm::mat4> transforms,
                   std::span<Sphere> out) {
  for (uint32_t k = 0; k < binding.sphere_count(); ++k) {
    const glm::mat4& m = transforms[k];
    const Sphere& rest = binding.rest[k];
    const float scale = std::max({glm::length(glm::vec3(m[0])), glm::length(glm::vec3(m[1])),
                                  glm::length(glm::vec3(m[2]))});
    out[k].center = glm::vec3(m * glm::vec4(rest.center, 1.0f));
    out[k].radius = rest.radius * scale;
  }
}

}  // namespace spherig
