// CharacterRefit: the per-frame runtime of a bound sphere set (DESIGN.md §2 "Per-frame refit",
// "Ceres refinement"). Built once from a character and a binding; each frame samples the pose,
// skins only the bound vertices (subset LBS), refits every sphere closed-form and optionally
// refines it with Ceres, or moves the rest spheres rigidly with their dominant joint.
//
// Everything a frame needs (pose, skinned subset, refit state, solvers, outputs) is sized at
// construction: update() allocates nothing. The character must outlive the CharacterRefit.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "spherig/ceres_refine.h"
#include "spherig/character.h"
#include "spherig/character_fit.h"
#include "spherig/pose_sampler.h"
#include "spherig/result.h"
#include "spherig/skinning.h"
#include "spherig/sphere.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_refit.h"

namespace spherig {

enum class RefitMode : uint8_t {
  kClosed,  // closed-form refit by each sphere's CentreRule (sphere_refit.h)
  kCeres,   // closed form, then the bounded Ceres refinement (ceres_refine.h)
  kRigid,   // baseline: rest sphere moved by its dominant joint's skinning matrix
};

struct CharacterRefitOptions {
  RefitMode mode = RefitMode::kClosed;
  // kCeres only. refine.diagonal is D (model units, > 0); max_iterations and time_cap_ms bound
  // the work per frame (spheres not refined keep the closed form).
  RefineOptions refine;
};

class CharacterRefit {
 public:
  // Binds `fit`'s spheres to `character`'s bind mesh and sizes every buffer. Errors: those of
  // bind_spheres, a sphere_joint list of the wrong size or naming a node that no skin slot uses.
  static Result<CharacterRefit> create(const Character& character, const CharacterFit& fit,
                                       const CharacterRefitOptions& options);
  // The same from a ready binding (e.g. deserialised from a .sphb file) and the skeleton node
  // each sphere follows in rigid mode. Errors: an invalid binding, a bound vertex id out of the
  // character's range, sphere_joint of the wrong size or naming no skinning joint.
  static Result<CharacterRefit> create(const Character& character, SphereBinding binding,
                                       std::span<const uint32_t> sphere_joint, const CharacterRefitOptions& options);

  // One frame: samples `clip` at `time` (nullptr: the rest pose) into pose(), then refits.
  // Allocates nothing. Errors: those of refit_spheres / refine (non-finite skinned points).
  Status update(const Clip* clip, float time, TimeWrap wrap = TimeWrap::kClamp);
  // One frame from given skinning matrices (one per character slot, e.g. an engine's pose).
  Status update(std::span<const glm::mat4> skinning);

  // Forgets the previous frame (M2 warm starts, Ceres smoothness): call between clips.
  void reset();

  std::span<const Sphere> spheres() const { return spheres_; }  // this frame, binding order
  std::span<const Sphere> closed_form() const { return closed_; }  // before refinement (kCeres)
  // The frame's defining points (binding order; filled in kClosed and kCeres modes).
  std::span<const glm::vec3> points() const { return buffers_->points; }
  std::span<const RefineStatus> refine_status() const { return status_; }  // kCeres only
  const Pose& pose() const { return pose_; }  // the last sampled pose (update(clip, time))
  const SphereBinding& binding() const { return binding_; }
  std::span<const uint32_t> sphere_slots() const { return sphere_slot_; }  // rigid: skin slot per sphere
  const CharacterRefitOptions& options() const { return options_; }
  void set_options(const CharacterRefitOptions& options) { options_ = options; }

 private:
  CharacterRefit() = default;

  const Character* character_ = nullptr;
  CharacterRefitOptions options_;
  SphereBinding binding_;
  std::vector<uint32_t> sphere_slot_;
  // unique_ptr: RefitBuffers has no default constructor and must keep its address stable.
  std::unique_ptr<RefitBuffers> buffers_;
  std::unique_ptr<SphereRefiner> refiner_;
  Pose pose_;
  PackedSkin skin_;                     // the bound vertices' influences, packed
  std::vector<glm::vec3> skinned_;      // per bound vertex
  std::vector<glm::mat4> transforms_;   // rigid: per sphere
  std::vector<Sphere> closed_, spheres_, previous_;
  std::vector<RefineStatus> status_;
  bool has_previous_ = false;
};

}  // namespace spherig
