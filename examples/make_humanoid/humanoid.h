// The project's own default character (data/humanoid.glb), generated deterministically: an
// implicit body meshed by marching tetrahedra and decimated, a 19-joint skeleton, distance-based skin
// weights and four clips. Everything is a pure function of the constants in these sources.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "make_humanoid/body_shape.h"
#include "make_humanoid/clips.h"
#include "make_humanoid/skeleton.h"
#include "make_humanoid/skin_weights.h"
#include "spherig/mesh.h"

namespace spherig::humanoid {

struct Humanoid {
  Skeleton skeleton;
  TriangleMesh mesh;               // rest pose, metres, counter-clockwise from outside
  std::vector<glm::vec3> normals;  // unit, from the implicit body's gradient
  SkinWeights weights;
  std::vector<Clip> clips;
};

// Grid spacing of the mesher (metres), fine enough for the thin hands.
constexpr double kGridSpacing = 0.01;
// Vertices after decimation (about twice as many triangles).
constexpr size_t kVertexCount = 10000;
// Tangential relaxation sweeps after decimation.
constexpr int kRelaxIterations = 5;

// Builds the whole character. Same result, bit for bit, on every run.
Humanoid make_humanoid();

}  // namespace spherig::humanoid
