// The outside shell: a Monte Carlo estimate of the volume a sphere set puts outside the body
// within a given distance of its surface, drawn from the gap pass's surface samples (internal to
// lib/: polish_spheres and descend_union price outside volume on it).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "sample_grid.h"
#include "spherig/gap_fill.h"

namespace spherig {

// Points outside the body and their volumes: the volume outside the body within h of the
// surface that a set of spheres holds is estimated by the summed weights of the points inside it.
struct OutsideShell {
  std::vector<glm::vec3> points;
  std::vector<float> weights;  // model units³
};

// One point per sample (`grid` holds samples.points): the sample plus a uniform offset in a
// ball of radius h (seeded), weighted by the ball's volume over the samples within h of it (an
// unbiased volume estimate), kept when it lies on the outer side of its nearest sample's triangle.
OutsideShell outside_shell(const CoverageSamples& samples, const SampleGrid& grid, float h, uint64_t seed);

}  // namespace spherig
