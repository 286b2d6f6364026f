// TriangleMesh: the indexed triangle soup every lib/ module reads. Arrays in, arrays out.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace spherig {

// Indexed triangles in model units. Triangles index `positions`; winding is counter-clockwise
// seen from outside (glTF convention).
struct TriangleMesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::uvec3> triangles;
};

}  // namespace spherig
