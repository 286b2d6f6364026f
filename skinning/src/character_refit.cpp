// Per-frame runtime of a bound sphere set: pose → subset LBS → closed-form refit → optional
// Ceres refinement, or the rigid baseline (DESIGN.md §2).
#include "spherig/character_refit.h"

#include <algorithm>
#include <string>
#include <utility>

namespace spherig {

Result<CharacterRefit> CharacterRefit::create(const Character& character, const CharacterFit& fit,
                                              const CharacterRefitOptions& options) {
  auto binding = bind_spheres(character.bind_mesh, fit.body.set);
  if (!binding) return binding.error();
  return create(character, std::move(binding).value(), fit.sphere_joint, options);
}

Result<CharacterRefit> CharacterRefit::create(const Character& character, SphereBinding binding,
                                              std::span<const uint32_t> sphere_joint,
                                              const CharacterRefitOptions& options) {
  if (Status s = validate_binding(binding); !s) return Error{s.message()};
  for (uint32_t v : binding.vertices)
    if (v >= character.vertex_count())
      return Error{"binding: vertex " + std::to_string(v) + " out of range (the character has " +
                   std::to_string(character.vertex_count()) + " vertices; was it bound to another mesh?)"};
  const uint32_t spheres = binding.sphere_count();
  if (sphere_joint.size() != spheres)
    return Error{"binding: " + std::to_string(sphere_joint.size()) + " sphere joints for " + std::to_string(spheres) +
                 " spheres"};
  if (options.mode == RefitMode::kCeres && !(options.refine.diagonal > 0.0f))
    return Error{"refit: ceres mode needs refine.diagonal > 0"};

  CharacterRefit out;
  out.character_ = &character;
  out.options_ = options;
  // Rigid mode moves a sphere with the first skin slot of its joint.
  out.sphere_slot_.resize(spheres);
  for (uint32_t k = 0; k < spheres; ++k) {
    const std::optional<uint32_t> slot = first_slot(character, sphere_joint[k]);
    if (!slot)
      return Error{"spheres[" + std::to_string(k) + "]: joint node " + std::to_string(sphere_joint[k]) +
                   " is not a skinning joint"};
    out.sphere_slot_[k] = *slot;
  }
  out.buffers_ = std::make_unique<RefitBuffers>(binding);
  out.refiner_ = std::make_unique<SphereRefiner>(binding);
  out.pose_ = make_pose(character);
  out.skin_ = pack_skin(character, binding.vertices);
  out.skinned_.resize(binding.vertices.size());
  out.transforms_.resize(spheres);
  out.closed_.resize(spheres);
  out.spheres_.resize(spheres);
  out.previous_.resize(spheres);
  out.status_.assign(spheres, RefineStatus::kClosedFormKept);
  out.binding_ = std::move(binding);
  return out;
}

void CharacterRefit::reset() {
  for (RefitSupport& s : buffers_->support) s = RefitSupport{};
  has_previous_ = false;
}

Status CharacterRefit::update(const Clip* clip, float time, TimeWrap wrap) {
  sample_pose(*character_, clip, time, wrap, pose_);
  return update(pose_.skinning);
}

Status CharacterRefit::update(std::span<const glm::mat4> skinning) {
  if (skinning.size() != character_->slots.size()) return Error{"refit: skinning matrices do not match the slots"};
  const uint32_t spheres = binding_.sphere_count();
  if (options_.mode == RefitMode::kRigid) {
    for (uint32_t k = 0; k < spheres; ++k) transforms_[k] = skinning[sphere_slot_[k]];
    rigid_spheres(binding_, transforms_, spheres_);
    return {};
  }
  skin_packed(skin_, skinning, skinned_);
  if (Status s = refit_spheres(binding_, skinned_, buffers_->state(), closed_); !s) return s;
  if (options_.mode == RefitMode::kClosed) {
    std::copy(closed_.begin(), closed_.end(), spheres_.begin());
    return {};
  }
  const std::span<const Sphere> previous = has_previous_ ? std::span<const Sphere>(previous_) : std::span<const Sphere>();
  if (Status s = refiner_->refine(binding_, buffers_->points, closed_, previous, options_.refine, spheres_, status_); !s)
    return s;
  std::copy(spheres_.begin(), spheres_.end(), previous_.begin());
  has_previous_ = true;
  return {};
}

}  // namespace spherig
