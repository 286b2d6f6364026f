// Disk traversal of one region (DESIGN.md §1.1–1.4, paper §4.1): a disk of N_r rays moves by
// δ along the traversal axis v; at each level its rays record the surrounding region Φ_h
// (contact point, triangle, barycentrics) and the disk is re-centred on Φ_h's mean.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "spherig/mesh.h"
#include "spherig/ray_caster.h"
#include "spherig/result.h"

namespace spherig {

// Orthonormal, right-handed frame of a disk: u0 × u1 = v, rays turn from u0 towards u1.
struct DiskBasis {
  glm::vec3 u0{1.0f, 0.0f, 0.0f};
  glm::vec3 u1{0.0f, 1.0f, 0.0f};
  glm::vec3 v{0.0f, 0.0f, 1.0f};
};

struct DiskTraversalParams {
  glm::vec3 start{0.0f};    // first disk centre: inside the region, at its low end
  glm::vec3 axis{0.0f, 1.0f, 0.0f};  // traversal direction v, any non-zero length
  float length = 0.0f;      // model units to traverse along v, > 0
  float delta = 0.0f;       // step δ between levels, > 0 (see default_delta)
  uint32_t rays = 80;       // N_r, in [3, 65536]
  // Optional direction of ray 0, projected onto the disk plane; zero picks u0 automatically
  // (see disk_basis). Must not be parallel to v.
  glm::vec3 first_ray{0.0f};
  RayBatching batching = RayBatching::kPacket16;
};

// One ray's record at one level. On a miss only `triangle` (kNoTriangle) is meaningful.
struct DiskHit {
  glm::vec3 point{0.0f};   // origin + distance·direction (barycentric rebuild agrees to rounding)
  uint32_t triangle = kNoTriangle;
  float u = 0.0f, v = 0.0f;  // barycentrics: point = (1-u-v)·p0 + u·p1 + v·p2
  float distance = 0.0f;     // from the level's origin
  bool hit() const { return triangle != kNoTriangle; }
};

struct DiskLevel {
  uint32_t index = 0;       // h
  float position = 0.0f;    // h·δ: distance of the level plane from `start` along v
  glm::vec3 origin{0.0f};   // where this level's rays start
  glm::vec3 centre{0.0f};   // re-centred: mean of the level's contact points, in the level plane
  uint32_t hits = 0;        // rays that hit; N_r − hits missed
};

struct DiskTraversal {
  DiskBasis basis;
  uint32_t rays_per_level = 0;
  float delta = 0.0f;
  std::vector<DiskLevel> levels;
  std::vector<DiskHit> hits;          // level h, ray i at [h·rays_per_level + i]
  std::vector<glm::vec3> centreline;  // levels[h].centre for every level that hit something
  uint32_t misses = 0;                // over all levels
  bool fell_off_region = false;       // the last level had no hit (it is kept, with its misses)

  // The rays of level h, ordered by ray index.
  std::span<const DiskHit> level_hits(uint32_t h) const {
    return std::span<const DiskHit>(hits).subspan(size_t(h) * rays_per_level, rays_per_level);
  }
};

// The disk frame for axis v (non-zero, finite). Without a hint, u0 = normalize(v × e) with e
// the world axis least aligned with v (lowest index on ties); with a hint, u0 is the hint
// minus its v component, normalised. u1 = v × u0. Errors on a bad axis or a hint parallel to v.
Result<DiskBasis> disk_basis(glm::vec3 axis, glm::vec3 hint = glm::vec3(0.0f));

// Direction of ray i of n: cos(iα)·u0 + sin(iα)·u1, α = 2π/n (counter-clockwise seen from +v).
glm::vec3 disk_ray_direction(const DiskBasis& basis, uint32_t i, uint32_t n);

// Runs the traversal in `region` of `caster`. Levels sit at h·δ for h = 0 .. floor(length/δ)
// (a relative 1e-5 slack absorbs float rounding, so length = 10δ gives 11 levels); the walk
// stops early after a level with no hit. Level h casts from its origin; the next origin is the
// level's centre moved to the next level plane, so re-centring never changes the spacing δ.
// A level with some misses re-centres on the hits it has. Errors: invalid parameters, an
// unknown region, more than 2^22 rays in total. Misses are results, never errors.
Result<DiskTraversal> traverse_disk(const RayCaster& caster, uint32_t region, const DiskTraversalParams& params);

// A step that follows the triangle size (paper §4.1): the mean edge length of the region's
// triangles, clamped to [extent/64, extent/8] so a region gets between about 8 and 64 levels
// whatever its tessellation. `extent` is the region's length along the axis (> 0). Errors on
// no triangles, an index out of range or a bad extent.
Result<float> default_delta(const TriangleMesh& mesh, std::span<const uint32_t> region_triangles, float extent);

}  // namespace spherig
