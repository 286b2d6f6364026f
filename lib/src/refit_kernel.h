// Internal: the refit of one bound sphere, shared by bind_spheres (which picks the offsets so
// the bind pose reproduces the rest sphere) and refit_spheres (every frame).
#pragma once

#include <span>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "spherig/sphere_binding.h"
#include "spherig/sphere_refit.h"

namespace spherig::detail {

// The centre of sphere k by its rule, before centre_offsets[k], in double. `points` are its
// points, `skinned` the bound vertices (kTangent reads its first point's triangle). kMinBall
// warm-starts from `support` and updates it. False on a min_ball failure (non-finite points).
bool rule_centre(const SphereBinding& binding, uint32_t k, std::span<const glm::vec3> skinned,
                 std::span<const glm::vec3> points, std::span<uint32_t> scratch, RefitSupport& support,
                 glm::dvec3& centre);

// The frame sphere k's centre offset turns with (its OffsetFrame: the triangle under its first
// point, from the skinned bound vertices, or its first three `points`): edge, in-plane normal
// to it, face normal; identity when those three positions have collapsed.
glm::dmat3 offset_frame(const SphereBinding& binding, uint32_t k, std::span<const glm::vec3> skinned,
                        std::span<const glm::vec3> points);

// The float centre float(rule + frame · centre_offsets[k]) (a real float round trip).
glm::vec3 offset_centre(const SphereBinding& binding, uint32_t k, const glm::dvec3& rule, const glm::dmat3& frame);

// max_i(|c - s_i| - slack_i) over sphere k's points, in double.
double farthest(const SphereBinding& binding, uint32_t k, const glm::vec3& centre,
                std::span<const glm::vec3> points);

// round_up(far + margins[k]) to float.
float offset_radius(const SphereBinding& binding, uint32_t k, double far);

}  // namespace spherig::detail
