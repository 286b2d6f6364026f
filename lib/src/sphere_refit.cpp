// Per-frame closed-form refit (DESIGN.md §2): M1 mean, M2 minimum ball (Welzl, warm-started from
// last frame's support, min_ball.h), M1-A as a fixed affine combination, gap spheres tangent at
// their touched sample; radius to the farthest point. Rule details in sphere_binding.h.
#include "spherig/sphere_refit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include "refit_kernel.h"
#include "spherig/min_ball.h"

namespace spherig {

using glm::dvec3;

namespace detail {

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

glm::dmat3 offset_frame(const SphereBinding& binding, uint32_t k, std::span<const glm::vec3> skinned) {
  const glm::uvec3 t = binding.point_slots[binding.first_point(k)];
  const dvec3 a(skinned[t.x]), e = dvec3(skinned[t.y]) - a, f = dvec3(skinned[t.z]) - a;
  const dvec3 n = glm::cross(e, f);
  // normalize(v) is v * (1 / sqrt(dot(v, v))) in GLM and sqrt(q) > 0 iff q > 0: one square root
  // per vector instead of two, the same bits.
  const double e2 = glm::dot(e, e), n2 = glm::dot(n, n);
  if (!(e2 > 0.0) || !(n2 > 0.0)) return glm::dmat3(1.0);
  const dvec3 x = e * (1.0 / std::sqrt(e2)), z = n * (1.0 / std::sqrt(n2));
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
  // sqrt is correctly rounded, hence monotonic: the points without slack (most) need one square
  // root of their largest squared distance, the same bits as the largest distance.
  double far = 0.0, far2 = 0.0;
  for (uint32_t i = 0; i < points.size(); ++i) {
    const dvec3 d = dvec3(points[i]) - c;
    const double d2 = glm::dot(d, d), slack = double(binding.point_slack[first + i]);
    if (slack == 0.0) far2 = std::max(far2, d2);
    else far = std::max(far, std::sqrt(d2) - slack);
  }
  return std::max(far, std::sqrt(far2));
}

float offset_radius(const SphereBinding& binding, uint32_t k, double far) {
  const double r = far + double(binding.margins[k]);
  float out = float(r);
  if (double(out) < r) out = std::nextafter(out, std::numeric_limits<float>::infinity());
  return out;
}

}  // namespace detail

void evaluate_points(const SphereBinding& binding, std::span<const glm::vec3> skinned,
                     std::span<glm::vec3> points) {
  const uint32_t n = binding.point_count();
  for (uint32_t i = 0; i < n; ++i) {
    const glm::uvec3 s = binding.point_slots[i];
    const glm::vec3 w = binding.point_weights[i];
    points[i] = w.x * skinned[s.x] + w.y * skinned[s.y] + w.z * skinned[s.z];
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
  evaluate_points(binding, skinned, state.points);
  for (uint32_t k = 0; k < spheres; ++k) {
    const auto points = std::span<const glm::vec3>(state.points).subspan(binding.first_point(k), binding.point_count(k));
    dvec3 rule;
    if (!detail::rule_centre(binding, k, skinned, points, state.scratch, state.support[k], rule))
      return Error{"refit: spheres[" + std::to_string(k) + "]: non-finite points"};
    Sphere s;
    s.center = detail::offset_centre(binding, k, rule, detail::offset_frame(binding, k, skinned));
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
