// Skin weights of the default character from its implicit body: each vertex follows the joints
// whose body blocks are nearest, with an exponential fall-off that blends across every joint.
#pragma once

#include <vector>

#include <glm/vec4.hpp>

#include "make_humanoid/body_shape.h"
#include "spherig/mesh.h"

namespace spherig::humanoid {

// Up to four influences per vertex; unused slots have joint 0 and weight 0.
struct SkinWeights {
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;  // sum to 1 in float, largest first
};

// Weights for every vertex of `mesh` (rest pose of `shape`). `falloff` (metres) sets how
// fast a joint's weight drops with the distance to its nearest block; blends span a few falloffs.
SkinWeights compute_skin_weights(const TriangleMesh& mesh, const BodyShape& shape, double falloff = 0.01);

}  // namespace spherig::humanoid
