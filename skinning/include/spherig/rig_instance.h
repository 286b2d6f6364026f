// RigInstance: one animated character at runtime, driven by the engine's joint matrices
// (docs/api.md). Each frame: the engine writes one matrix per rig joint into
// joint_matrices(), update() skins the bound vertices, refits every sphere (closed form,
// sphere_refit.h, or rigid) and runs the self-collision query (sphere_collider.h); the
// spheres and contacts are then read from spheres() / contacts() / summary().
//
// Needs only a SphereRig (sphere_rig.h): no glTF, no tinygltf. Everything is sized at
// create(): update() allocates nothing (and uses up to 16 KB of stack for its scratch).
// Distinct instances share nothing mutable, so different threads may update different
// instances at once (crowd.h does); one instance is not thread-safe. Instances move and copy (a copy keeps every buffer's size, so its frames
// allocate nothing either, and it shares only the rig); the rig must outlive them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "spherig/collision_filter.h"
#include "spherig/contact.h"
#include "spherig/result.h"
#include "spherig/sphere.h"
#include "spherig/sphere_collider.h"
#include "spherig/sphere_refit.h"
#include "spherig/sphere_rig.h"

namespace spherig {

// What the engine's matrices are (sphere_rig.h, "Joint matrices").
enum class JointSpace : uint8_t {
  kSkinning,  // world(joint) * inverse_bind: bind space to model space (a GPU skinning palette)
  kWorld,     // the joint's model-space matrix; the rig's inverse binds are applied
};

enum class RigRefit : uint8_t {
  kClosed,  // closed-form refit of each sphere on its skinned points (sphere_refit.h)
  kRigid,   // baseline: each rest sphere moved by its joint's skinning matrix
};

struct RigOptions {
  JointSpace space = JointSpace::kSkinning;
  RigRefit refit = RigRefit::kClosed;
  bool keep_skinned = false;               // keep the skinned bound vertices for skinned_vertices()
  bool query = true;                       // run the self-collision query in update()
  ContactMode contacts = ContactMode::kDeepestPerRegionPair;  // sphere_collider.h; as SelfCollision
  float margin = 0.0f;                     // contact margin, fraction of rig.diagonal (>= 0)
  bool offsets = true;                     // apply rig.contact_offsets (false: contact iff overlap)
  // Skin of the sphere query's candidate list kept between frames, fraction of rig.diagonal ([0, 1];
  // SphereCollider::set_coherence: same contacts, faster when frames come in order); 0: off.
  float coherence = 0.0f;
  uint32_t hops = kDefaultFilterHops;      // region pairs within this many tree edges are not tested
  std::vector<std::string> include;        // "a:b" region names tested even within `hops`
  std::vector<std::string> exclude;        // "a:b" region names never tested
};

// Cache-line aligned, and every per-frame buffer lives in one block of whole cache lines, so
// instances updated on different threads never share a line.
class alignas(64) RigInstance {
 public:
  // Sizes every buffer for `rig`; joint_matrices() starts as identities (the bind pose).
  // Errors: an invalid rig (validate_rig), a negative or non-finite margin, a coherence outside
  // [0, 1], an unknown region name in include/exclude, and those of CollisionFilter /
  // SphereCollider creation.
  static Result<RigInstance> create(const SphereRig& rig, const RigOptions& options = {});
  RigInstance(RigInstance&&) noexcept = default;
  RigInstance& operator=(RigInstance&&) noexcept = default;
  RigInstance(const RigInstance&) = default;
  RigInstance& operator=(const RigInstance&) = default;

  // This frame's input, one matrix per rig joint (rig.joint_names order), in options().space.
  // Write it before update(); it keeps its values across frames.
  std::span<glm::mat4> joint_matrices() { return view(matrices_); }

  // One frame from joint_matrices(): refit, then the query when options().query. Allocates
  // nothing. Errors (the outputs are then unspecified until a later update succeeds): non-finite matrices or skinned
  // points (the message names the sphere), those of SphereCollider::collide_self.
  Status update();
  // Copies `matrices` (size joint_count()) into joint_matrices(), then update().
  Status update(std::span<const glm::mat4> matrices);
  // The last update()'s result (ok before the first).
  const Status& status() const { return status_; }

  // Forgets the previous frame's minimum-ball warm starts and the query's candidate list (e.g.
  // after a cut to another clip), as CharacterRefit::reset does; the same frames after the same
  // resets give the same bits.
  void reset();

  // Outputs of the last update(), in model units and model space.
  std::span<const Sphere> spheres() const { return view(spheres_); }  // binding (sphere) order
  std::span<const Contact> contacts() const { return view(contacts_).first(counts_.contacts); }
  std::span<const RegionPairContact> summary() const { return view(summary_).first(counts_.region_pairs); }
  const ContactCounts& counts() const { return counts_; }
  // The bound vertices skinned this frame (binding.vertices order); empty unless
  // options().keep_skinned (otherwise they are scratch of update()) and in rigid mode.
  std::span<const glm::vec3> skinned_vertices() const {
    return options_.keep_skinned ? view(skinned_) : std::span<const glm::vec3>{};
  }

  const SphereRig& rig() const { return *rig_; }
  const RigOptions& options() const { return options_; }
  const SphereCollider& collider() const { return collider_; }
  uint32_t joint_count() const { return uint32_t(matrices_.size); }

 private:
  struct alignas(64) CacheLine {
    std::byte bytes[64];
  };
  // Buffers that one update() writes before reading and forgets afterwards (the world-to-skinning
  // products, rigid transforms, skinned vertices unless kept, defining points, min-ball scratch)
  // live in this many bytes of update()'s stack when they fit: a crowd's threads then reuse their
  // own cache-hot scratch instead of streaming every instance's through memory (docs/api.md).
  static constexpr size_t kStackBytes = 16384;
  // Where one buffer lives: byte offset (a multiple of 64) in block_ or in update()'s stack
  // area, and element count.
  template <typename T>
  struct Slice {
    size_t offset = 0, size = 0;
    bool stack = false;
  };
  template <typename T>
  std::span<T> view(Slice<T> s) {
    return {std::launder(reinterpret_cast<T*>(reinterpret_cast<std::byte*>(block_.data()) + s.offset)), s.size};
  }
  template <typename T>
  std::span<const T> view(Slice<T> s) const {
    return {std::launder(reinterpret_cast<const T*>(reinterpret_cast<const std::byte*>(block_.data()) + s.offset)),
            s.size};
  }
  // A scratch buffer of update(): in its stack area `stack` or in block_.
  template <typename T>
  std::span<T> view(Slice<T> s, std::byte* stack) {
    return s.stack ? std::span<T>(reinterpret_cast<T*>(stack + s.offset), s.size) : view(s);
  }

  RigInstance() = default;
  Status run();

  const SphereRig* rig_ = nullptr;
  RigOptions options_;
  float margin_ = 0.0f;  // model units
  SphereCollider collider_;
  // The per-frame buffers, in the order update() touches them; only those the options need
  // (skinning_: kWorld; transforms_: kRigid; skinned_ to support_: kClosed) and contacts_ only
  // as long as the contact mode can fill (kAll: contact_bound, kAny: 1, deepest: one per pair).
  // skinning_, transforms_, skinned_ (unless kept), points_ and scratch_ are update()'s scratch.
  std::vector<CacheLine> block_;
  Slice<glm::mat4> matrices_, skinning_, transforms_;
  Slice<glm::vec3> skinned_, points_;
  Slice<uint32_t> scratch_;
  Slice<RefitSupport> support_;
  Slice<Sphere> spheres_;
  Slice<Contact> contacts_;
  Slice<RegionPairContact> summary_;
  ContactCounts counts_;
  Status status_;
};

}  // namespace spherig
