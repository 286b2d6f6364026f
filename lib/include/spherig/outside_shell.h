// The outside shell: a Monte Carlo estimate of the volume a sphere set puts outside the body
// within a given distance of its surface, drawn from the gap pass's surface samples; polish_spheres
// and descend_union price outside volume on it (built once, it can serve both).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "spherig/gap_fill.h"

namespace spherig {

// Points outside the body and their volumes: the volume outside the body within h of the
// surface that a set of spheres holds is estimated by the summed weights of the points inside it.
struct OutsideShell {
  std::vector<glm::vec3> points;
  std::vector<float> weights;  // model units³
};

// One point per sample: the sample plus a uniform offset in a ball of radius h (seeded), weighted
// by the ball's volume over the samples within h of it (an unbiased volume estimate), kept when it
// lies on the outer side of its nearest sample's triangle (ties: the lower sample index).
// Deterministic; h > 0.
OutsideShell outside_shell(const CoverageSamples& samples, float h, uint64_t seed);

}  // namespace spherig
