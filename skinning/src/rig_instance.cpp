// One character at runtime from a SphereRig: engine matrices → subset LBS → closed-form refit
// (or rigid) → sphere self-collision, all in buffers sized at create().
#include "spherig/rig_instance.h"

#include <algorithm>
#include <cmath>

#include "spherig/skinning.h"

namespace spherig {

Result<RigInstance> RigInstance::create(const SphereRig& rig, const RigOptions& options) {
  if (Status s = validate_rig(rig); !s) return Error{s.message()};
  if (!(options.margin >= 0.0f) || !std::isfinite(options.margin))
    return Error{"rig instance: margin must be finite and >= 0"};
  auto include = parse_region_pairs(options.include, rig.region_names);
  if (!include) return Error{"rig instance: include: " + include.error().message};
  auto exclude = parse_region_pairs(options.exclude, rig.region_names);
  if (!exclude) return Error{"rig instance: exclude: " + exclude.error().message};
  CollisionFilterSettings settings;
  settings.hops = options.hops;
  settings.include = include.value();
  settings.exclude = exclude.value();
  auto filter = CollisionFilter::create(rig.region_parents, settings);
  if (!filter) return Error{"rig instance: filter: " + filter.error().message};
  auto collider = SphereCollider::create(rig.sphere_regions, rig.sphere_joints, std::move(filter).value());
  if (!collider) return Error{"rig instance: spheres: " + collider.error().message};
  if (options.offsets && !rig.contact_offsets.empty()) {
    // Direction offsets turn with each sphere's joint: the frames of the query are the skinning matrices.
    Status s = rig.contact_offset_grid ? collider.value().set_direction_offsets(
                                             rig.contact_offsets, rig.contact_offset_grid, rig.sphere_joints)
                                       : collider.value().set_offsets(rig.contact_offsets);
    if (!s) return Error{"rig instance: contact offsets: " + s.message()};
  }

  RigInstance out;
  out.rig_ = &rig;
  out.options_ = options;
  out.margin_ = options.margin * rig.diagonal;
  out.collider_ = std::move(collider).value();
  const SphereBinding& b = rig.binding;
  out.matrices_.assign(rig.joint_count(), glm::mat4(1.0f));
  if (options.space == JointSpace::kWorld) out.skinning_.resize(rig.joint_count());
  if (options.refit == RigRefit::kRigid) {
    out.transforms_.resize(b.sphere_count());
  } else {
    out.skinned_.resize(b.vertices.size());
    out.points_.resize(b.point_count());
    out.scratch_.resize(b.max_points);
    out.support_.resize(b.sphere_count());
  }
  out.spheres_.resize(b.sphere_count());
  out.contacts_.resize(out.collider_.contact_bound());
  out.summary_.resize(out.collider_.region_pair_bound());
  return out;
}

void RigInstance::reset() { std::fill(support_.begin(), support_.end(), RefitSupport{}); }

Status RigInstance::update(std::span<const glm::mat4> matrices) {
  if (matrices.size() != matrices_.size())
    return status_ = Error{"rig instance: " + std::to_string(matrices.size()) + " joint matrices for " +
                           std::to_string(matrices_.size()) + " joints"};
  std::copy(matrices.begin(), matrices.end(), matrices_.begin());
  return update();
}

Status RigInstance::update() {
  status_ = run();
  return status_;
}

Status RigInstance::run() {
  const SphereRig& rig = *rig_;
  std::span<const glm::mat4> skinning = matrices_;
  if (options_.space == JointSpace::kWorld) {
    // The formula of pose_sampler.h, so world matrices give the same bits as its palette.
    for (size_t j = 0; j < matrices_.size(); ++j) skinning_[j] = matrices_[j] * rig.inverse_binds[j];
    skinning = skinning_;
  }
  if (options_.refit == RigRefit::kRigid) {
    for (size_t k = 0; k < spheres_.size(); ++k) transforms_[k] = skinning[rig.sphere_joints[k]];
    rigid_spheres(rig.binding, transforms_, spheres_);
    for (size_t k = 0; k < spheres_.size(); ++k) {
      const Sphere& s = spheres_[k];
      if (!std::isfinite(s.center.x) || !std::isfinite(s.center.y) || !std::isfinite(s.center.z) ||
          !std::isfinite(s.radius))
        return Error{"rig instance: spheres[" + std::to_string(k) + "]: non-finite after the rigid move"};
    }
  } else {
    skin_points(rig.bind_positions, rig.influences, rig.joints, rig.weights, skinning, skinned_);
    if (Status s = refit_spheres(rig.binding, skinned_, RefitState{points_, scratch_, support_}, spheres_); !s)
      return s;
  }
  counts_ = ContactCounts{};
  if (!options_.query) return {};
  ContactQuery query;
  query.mode = options_.contacts;
  query.margin = margin_;
  query.frames = skinning;
  auto counts = collider_.collide_self(spheres_, query, contacts_, summary_);
  if (!counts) return Error{counts.error().message};
  counts_ = counts.value();
  return {};
}

}  // namespace spherig
