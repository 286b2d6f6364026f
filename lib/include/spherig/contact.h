// Contact records of the sphere collision queries and the exact narrow-phase tests that make
// them (DESIGN.md §2, self-collision). Plain data; all lengths in model units.
#pragma once

#include <cstdint>

#include <glm/vec3.hpp>

#include "spherig/sphere.h"

namespace spherig {

// Id used for "none" in region/joint fields (the world side of a character-vs-world contact).
inline constexpr uint32_t kNoId = UINT32_MAX;

// Normal used when the two centres (or a centre and the capsule axis) coincide exactly.
inline constexpr glm::vec3 kFallbackNormal{1.0f, 0.0f, 0.0f};

// A capsule: the points within `radius` of the segment [p0, p1] (p0 == p1: a sphere).
struct Capsule {
  glm::vec3 p0{0.0f};
  glm::vec3 p1{0.0f};
  float radius = 0.0f;
};

// What side b of a contact is.
enum class ContactKind : uint32_t {
  kSelf,          // b is another sphere of the character
  kWorldSphere,   // b indexes the external spheres
  kWorldCapsule,  // b indexes the external capsules
};

// One contact. Contact rule: reported iff depth >= -margin (margin of the query, default 0),
// so spheres that touch exactly (depth 0) are in contact.
struct Contact {
  uint32_t a = 0;               // character sphere id; a < b for self contacts
  uint32_t b = 0;               // sphere id (kSelf) or external id (world kinds)
  uint32_t region_a = 0;        // region of sphere a
  uint32_t region_b = kNoId;    // region of sphere b; kNoId for world contacts
  uint32_t joint_a = 0;         // joint of sphere a (caller's per-sphere joint ids)
  uint32_t joint_b = kNoId;     // joint of sphere b; kNoId for world contacts
  float depth = 0.0f;           // r_a + r_b - |c_b - c_a|: > 0 overlap, 0 touching, < 0 gap
  glm::vec3 normal{1.0f, 0.0f, 0.0f};  // unit, from a's centre towards b's (closest axis point)
  glm::vec3 point{0.0f};        // midpoint of the overlap segment along the normal
  ContactKind kind = ContactKind::kSelf;
};

// Per region pair of a self-collision query: region_a < region_b.
struct RegionPairContact {
  uint32_t region_a = 0;
  uint32_t region_b = 0;
  uint32_t count = 0;      // contacts between the two regions
  float max_depth = 0.0f;  // largest depth among them
  uint32_t deepest_a = 0;  // sphere ids (a < b) of the deepest contact; ties: first in kAll order
  uint32_t deepest_b = 0;
};

// Geometry of the contact between balls (ca, ra) and (cb, rb): depth, normal and point as in
// Contact (point = (ca + ra n + cb - rb n) / 2). Valid for any distance; ids are left alone.
void sphere_contact_geometry(const glm::vec3& ca, float ra, const glm::vec3& cb, float rb, Contact& out);
// Only the depth of that contact, bit-equal to sphere_contact_geometry's.
float sphere_contact_depth(const glm::vec3& ca, float ra, const glm::vec3& cb, float rb);

// The point of segment [p0, p1] closest to p (p0 for a degenerate segment).
glm::vec3 closest_on_segment(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p);

}  // namespace spherig
