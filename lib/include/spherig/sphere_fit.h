// One level's spheres from its ray contact points (DESIGN.md §1.5-1.9): the N_r ray slots are
// split into p consecutive arcs, and each arc's hits get one sphere by M1 (mean centre), M2
// (minimum ball, min_ball.h) or M1-A (M1 moved towards the disk centre, then shrunk).
// Pure math over arrays; no mesh, no ray casting.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "spherig/result.h"
#include "spherig/sphere.h"

namespace spherig {

enum class FitMethod : uint8_t {
  kM1,   // centre = mean of the arc's points, radius = farthest point
  kM2,   // Welzl's minimum enclosing ball
  kM1A,  // M1, then the paper's adjustment (adjust_m1); with p = 1 the arc mean is the disk
         // centre, so it equals M1 (the paper allows it for p >= 2 only)
};

// The disk a level was cast from: its centre and the orthonormal basis of its plane.
struct DiskFrame {
  glm::vec3 center{0.0f};
  glm::vec3 u0{1.0f, 0.0f, 0.0f};
  glm::vec3 u1{0.0f, 1.0f, 0.0f};
};

// Checks the fitting parameters: rays >= 3, per_level >= 1 dividing rays, pd in [0, 1).
// The message names the parameter and its value.
Status validate_fit_parameters(uint32_t rays, uint32_t per_level, double pd);

// Ray slots [first, first + count) of one arc.
struct ArcRange {
  uint32_t first = 0;
  uint32_t count = 0;
};
// Arc k of p over `rays` slots: [k*rays/p, (k+1)*rays/p). Requires p | rays and k < p.
ArcRange arc_range(uint32_t rays, uint32_t per_level, uint32_t arc);

// M1: centre = mean of `points`, radius = distance to the farthest one (rounded up so all are
// inside). Points must be finite; an empty span gives a zero sphere at the origin.
Sphere fit_m1(std::span<const glm::vec3> points);

// M1-A (paper §4.4, DESIGN §1.8), the exact rule: with N = disk.center - C split into its
// in-plane components N0 = (N.u0)u0 and N1 = (N.u1)u1, three move sequences are tried from
// the M1 sphere (C, r): [N0 + N1], [N0 then N1], [N1 then N0]. A move along direction D goes
// to C + tD, t in [0, 1], and is admissible only while every point stays within the current
// radius r of the moved centre (the sphere is translated rigidly; the admissible t form an
// interval [0, t_max] since the farthest distance is convex in t, found by bisection). Along it
// t minimises F (32-step grid, then golden-section refinement; t = 0 if nothing is better);
// then r shrinks to the farthest point. The sequence with the smallest F wins, and the result
// is kept only if its F (seed_error) is <= that of `m1`, else `m1` is returned unchanged.
// So: every point is inside, the radius never grows, F never rises. Trying both orders keeps
// the result independent of which basis vector is u0. `m1` should be fit_m1(points); u0, u1
// orthonormal (fit_arcs checks). Cost: about 500 distance evaluations per point.
Sphere adjust_m1(const Sphere& m1, std::span<const glm::vec3> points, const DiskFrame& disk);

// Seed error per METRICS.md over a sphere's defining points: f_i = r - |c - s_i| (negative =
// outside).
struct SeedError {
  double sum = 0.0;   // F
  double mean = 0.0;  // F / count; 0 when count == 0
  double min = 0.0;   // smallest f_i; 0 when count == 0
  uint32_t count = 0;
};
// F of `s` over `points`; f_i goes to per_point[i] for i < per_point.size() (may be empty).
SeedError seed_error(const Sphere& s, std::span<const glm::vec3> points, std::span<float> per_point);
// The same over the hit slots of one arc; f_i goes to per_slot[slot] for hit slots only (miss
// slots are left as the caller set them). per_slot is empty or holds slot_points.size().
SeedError seed_error(const Sphere& s, std::span<const glm::vec3> slot_points,
                     std::span<const int32_t> slot_triangles, ArcRange arc,
                     std::span<float> per_slot);

// One arc's sphere, as fit_arcs writes it.
struct ArcSphere {
  Sphere sphere;
  uint32_t arc = 0;   // k in 0..p-1
  uint32_t hits = 0;  // hit slots in the arc (the sphere's defining points)
  // Slots on the sphere that pin it: M2's support (ascending, <= 4, pass to min_ball's warm
  // start after mapping), for M1 / M1-A the farthest slot.
  std::array<uint32_t, 4> support{};
  uint32_t support_size = 0;
};

// Caller-owned scratch for fit_arcs: each span must hold >= rays / per_level entries.
struct FitScratch {
  std::span<glm::vec3> points;
  std::span<uint32_t> indices;
};

// Fits one level: slot i of `slot_points` is ray i's contact point, a hit iff
// slot_triangles[i] >= 0 (misses are skipped; an arc without hits yields no sphere). Writes
// one ArcSphere per arc with hits, in arc order, to `out` (>= per_level entries) and returns
// how many. Allocation-free. `disk` is used by kM1A only, and its basis must be orthonormal.
// Fails on mismatched sizes, bad per_level, short out/scratch, non-finite hit points.
Result<uint32_t> fit_arcs(std::span<const glm::vec3> slot_points,
                          std::span<const int32_t> slot_triangles, uint32_t per_level,
                          FitMethod method, const DiskFrame& disk, FitScratch scratch,
                          std::span<ArcSphere> out);

}  // namespace spherig
