// SphereBinding: the runtime form of a fitted sphere set (DESIGN.md §2 "Binding"). Each sphere
// is tied to the mesh vertices under its defining points, (triangle, barycentric) pairs, and
// keeps its rest-pose relation to them, so that the per-frame refit (sphere_refit.h) touches only
// these flat arrays and reproduces the rest sphere at the bind pose.
//
// Refit rule of one sphere with points s_i (rebuilt from the skinned vertices):
//   centre c = float(rule(s) + F · centre_offset + centre_residual), where rule is its CentreRule
//   and F the orthonormal frame of its OffsetFrame (the triangle under its first point, or its
//   first three points), so the offset turns with the body;
//   radius r = round_up(max_i(|c - s_i| - slack_i) + margin).
// So every bound point is inside (or within the overhang it had at rest), at every frame,
// whatever the deformation.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "spherig/mesh.h"
#include "spherig/result.h"
#include "spherig/sphere.h"
#include "spherig/sphere_set.h"

namespace spherig {

// How a sphere's centre follows its points.
enum class CentreRule : uint8_t {
  kMean = 0,     // M1: the mean of the points
  kMinBall = 1,  // M2: the centre of their minimum ball (Welzl, warm-started per frame)
  kAffine = 2,   // M1-A: a fixed convex combination sum_i w_i s_i (w_i >= 0, sum w_i = 1) that,
                 // with the offset, gives the adjusted rest centre; replaces per-frame adjust_m1
                 // (see sphere_refit.h)
  kTangent = 3,  // gap spheres: depth along the inward unit normal of the first point's
                 // triangle below the first point (the touched sample), i.e. the medial ball
                 // stays tangent where it was grown; its other points only bound the radius
};

// What a sphere's centre offset turns with. Both frames are (edge a→b, in-plane normal to it,
// face normal) of three positions a, b, c.
enum class OffsetFrame : uint8_t {
  kTriangle = 0,  // the corners of the mesh triangle under the first point (one triangle: it
                  // turns with whatever joint mix skins those three vertices)
  kPoints = 1,    // the sphere's points 0, 1, 2: with a point limit, the first and the two that
                  // farthest-point sampling adds first, so the frame spans the sphere, not one
                  // triangle of it; with every contact kept (limit 0), three neighbours of the ring
};

// Flat arrays (SoA). Spheres keep the SphereSet's order; their points are consecutive.
struct SphereBinding {
  // Per unique vertex: mesh vertex id, strictly ascending. The refit's input is the skinned
  // position of vertices[j] at index j.
  std::vector<uint32_t> vertices;

  // Per defining point, in sphere order.
  std::vector<glm::uvec3> point_slots;      // the triangle's corners as indices into `vertices`
  std::vector<glm::vec3> point_weights;     // barycentric weights (1 - u - v, u, v)
  std::vector<float> point_centre_weights;  // affine weight in the centre (kAffine), else 0
  std::vector<float> point_slack;           // allowed distance outside: the point's overhang
                                            // over its rest sphere (>= 0; see bind_spheres)

  // Per sphere.
  std::vector<uint32_t> sphere_offsets;  // sphere k owns points [offsets[k], offsets[k+1])
  std::vector<CentreRule> rules;
  std::vector<OffsetFrame> frames;        // kPoints only for spheres with >= 3 points
  std::vector<glm::vec3> centre_offsets;  // remainder added to the rule's centre, in the sphere's
                                          // frames[k] (rounding, or the part of an M1-A centre
                                          // outside the points' affine hull)
  std::vector<glm::vec3> centre_residuals;  // bind-space rounding remainder added last (does not
                                          // turn; ~1 ulp): ulps of a turned offset cannot hit
                                          // every float centre exactly (coordinates near 0)
  std::vector<float> depths;              // kTangent: centre depth; 0 otherwise
  std::vector<float> margins;             // >= 0, added to the farthest-point radius
  std::vector<Sphere> rest;               // the rest spheres (rigid baseline, checks)

  uint32_t max_points = 0;  // most points of one sphere (scratch size of the refit)

  uint32_t sphere_count() const { return uint32_t(rules.size()); }
  uint32_t point_count() const { return uint32_t(point_slots.size()); }
  // Points [first, first + count) of sphere k.
  uint32_t first_point(uint32_t k) const { return sphere_offsets[k]; }
  uint32_t point_count(uint32_t k) const { return sphere_offsets[k + 1] - sphere_offsets[k]; }
};

// Which of a sphere's defining points the binding keeps. A frame costs in proportion to the
// bound vertices, so the default binds a few well-spread points per sphere instead of all of
// them (a level ring has ~50 contacts, a gap sphere up to 16 covered samples): the first kept
// point is the contact whose triangle gives the kTriangle offset frame (a gap sphere's touched
// sample; else the contact farthest from the rest centre), the others are added by farthest-point
// sampling. The rest sphere is still reproduced at the bind pose (the margin holds what the
// left-out points needed there); under deformation only the kept points are guaranteed inside.
struct BindOptions {
  uint32_t level_points = 4;     // most points kept per level sphere; 0 = all its contacts
                                 // (6 until session 3: 4 keeps the play goals, see docs/refit.md)
  uint32_t gap_points = 2;       // most per gap sphere (the touched sample first); 0 = all
  bool snap_to_vertices = true;  // kept points after the first are bound to the corner of
                                 // their triangle with the largest barycentric weight (one
                                 // skinned vertex instead of three); the first keeps its
                                 // triangle (the offset frame and a gap sphere's normal)
  bool min_ball_per_frame = false;  // M2 spheres: Welzl on their points every frame (kMinBall),
                                    // else the affine rule (kAffine, as M1-A), which costs a
                                    // weighted sum instead of ~60 % of the closed-form refit
  bool point_frame = false;  // level spheres with >= 3 kept points (not collinear at rest) turn
                             // their offset with OffsetFrame::kPoints; gap spheres keep the
                             // triangle (their tangent rule's normal). Off by default: on
                             // CesiumMan it lowers the worst Hausdorff and costs some worst
                             // coverage (docs/refit.md "Session 7")
};

// Every contact bound through its whole triangle, M2 by Welzl per frame (the session-1 binding;
// the reference the reduced default is measured against).
inline constexpr BindOptions kEveryContact{0, 0, false, true};

// Builds the binding of `set` on `bind_mesh` (the mesh the set was fitted to, bind pose).
// Level spheres get the rule of their method (M2: see min_ball_per_frame), gap spheres (level
// kGapLevel) kTangent. A bound
// point's slack is how far it lies outside its rest sphere (a gap sphere's covered sample, a
// snapped vertex, a trimmed sphere's contact), else 0. The offsets and margin are chosen so
// that refit_spheres at the bind pose gives `set`'s spheres bit-exact.
// Errors (naming the sphere / contact): a sphere without points, a contact triangle or vertex
// out of range, non-finite data, a gap sphere whose touched triangle has zero area.
Result<SphereBinding> bind_spheres(const TriangleMesh& bind_mesh, const SphereSet& set,
                                   const BindOptions& options = {});

// Checks array sizes and ranges (what deserialize_binding and refit_spheres rely on).
Status validate_binding(const SphereBinding& binding);

// Compact binary form: "SPHB", format version, counts, the arrays in declaration order,
// little-endian, then an FNV-1a 64 checksum of everything before it.
inline constexpr uint32_t kBindingFormatVersion = 4;  // 2: offsets in the triangle frame; 3: residuals;
                                                      // 4: a frame kind per sphere
std::vector<uint8_t> serialize_binding(const SphereBinding& binding);
// Reads serialize_binding's output; rejects a wrong magic, version, size (truncated or
// trailing bytes), checksum or an invalid binding, with a message saying which.
Result<SphereBinding> deserialize_binding(std::span<const uint8_t> bytes);

}  // namespace spherig
