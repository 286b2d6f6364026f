// One character at runtime from a SphereRig: engine matrices → subset LBS → closed-form refit
// (or rigid) → sphere self-collision, all in buffers sized at create().
#include "spherig/rig_instance.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "spherig/skinning.h"

namespace spherig {

Result<RigInstance> RigInstance::create(const SphereRig& rig, const RigOptions& options) {
  if (Status s = validate_rig(rig); !s) return Error{s.message()};
  if (!(options.margin >= 0.0f) || !std::isfinite(options.margin))
    return Error{"rig instance: margin must be finite and >= 0"};
  if (!(options.coherence >= 0.0f && options.coherence <= 1.0f))
    return Error{"rig instance: coherence must be in [0, 1] (a fraction of the diagonal)"};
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
    // Direction offsets turn with each sphere's joint: the frames of the query are the skinning
    // matrices. The table stays the rig's (an instance already requires the rig to outlive it).
    Status s = rig.contact_offset_grid ? collider.value().set_direction_offsets(
                                             rig.contact_offsets, rig.contact_offset_grid, rig.sphere_joints, true)
                                       : collider.value().set_offsets(rig.contact_offsets);
    if (!s) return Error{"rig instance: contact offsets: " + s.message()};
  }
  if (Status s = collider.value().set_coherence(options.coherence * rig.diagonal); !s)
    return Error{"rig instance: " + s.message()};

  RigInstance out;
  out.rig_ = &rig;
  out.options_ = options;
  out.margin_ = options.margin * rig.diagonal;
  out.collider_ = std::move(collider).value();
  const SphereBinding& b = rig.binding;
  const bool rigid = options.refit == RigRefit::kRigid;
  const size_t contacts = options.contacts == ContactMode::kAll   ? out.collider_.contact_bound()
                          : options.contacts == ContactMode::kAny ? std::min<size_t>(1, out.collider_.contact_bound())
                                                                  : out.collider_.region_pair_bound();
  size_t bytes = 0, stack = 0;
  const auto place = [&bytes, &stack]<typename T>(Slice<T>& slice, size_t n, bool scratch) {
    const size_t need = (n * sizeof(T) + sizeof(CacheLine) - 1) / sizeof(CacheLine) * sizeof(CacheLine);
    if (scratch && stack + need <= kStackBytes) {
      slice = {stack, n, true};
      stack += need;
    } else {
      slice = {bytes, n, false};
      bytes += need;
    }
  };
  place(out.matrices_, rig.joint_count(), false);
  place(out.skinning_, options.space == JointSpace::kWorld ? rig.joint_count() : 0, true);
  place(out.transforms_, rigid ? b.sphere_count() : 0, true);
  place(out.skinned_, rigid ? 0 : b.vertices.size(), !options.keep_skinned);
  place(out.points_, rigid ? 0 : b.point_count(), true);
  place(out.scratch_, rigid ? 0 : b.max_points, true);
  place(out.support_, rigid ? 0 : b.sphere_count(), false);
  place(out.spheres_, b.sphere_count(), false);
  place(out.contacts_, contacts, false);
  place(out.summary_, out.collider_.region_pair_bound(), false);
  out.block_.resize(bytes / sizeof(CacheLine));
  // Start the block's elements' lifetimes (it holds only bytes until now); update() writes its
  // scratch before reading it.
  const auto start = [&out]<typename T>(Slice<T> slice, const T& value) {
    if (!slice.stack)
      std::uninitialized_fill_n(reinterpret_cast<T*>(reinterpret_cast<std::byte*>(out.block_.data()) + slice.offset),
                                slice.size, value);
  };
  start(out.matrices_, glm::mat4(1.0f));
  start(out.skinning_, glm::mat4(1.0f));
  start(out.transforms_, glm::mat4(1.0f));
  start(out.skinned_, glm::vec3(0.0f));
  start(out.points_, glm::vec3(0.0f));
  start(out.scratch_, 0u);
  start(out.support_, RefitSupport{});
  start(out.spheres_, Sphere{});
  start(out.contacts_, Contact{});
  start(out.summary_, RegionPairContact{});
  return out;
}

void RigInstance::reset() {
  const std::span<RefitSupport> support = view(support_);
  std::fill(support.begin(), support.end(), RefitSupport{});
  collider_.forget_coherence();
}

Status RigInstance::update(std::span<const glm::mat4> matrices) {
  if (matrices.size() != matrices_.size)
    return status_ = Error{"rig instance: " + std::to_string(matrices.size()) + " joint matrices for " +
                           std::to_string(matrices_.size) + " joints"};
  std::copy(matrices.begin(), matrices.end(), view(matrices_).begin());
  return update();
}

Status RigInstance::update() {
  status_ = run();
  return status_;
}

Status RigInstance::run() {
  const SphereRig& rig = *rig_;
  alignas(CacheLine) std::byte stack[kStackBytes];  // scratch slices (create() placed them)
  const std::span<const glm::mat4> matrices = view(matrices_);
  std::span<const glm::mat4> skinning = matrices;
  if (options_.space == JointSpace::kWorld) {
    // The formula of pose_sampler.h, so world matrices give the same bits as its palette.
    const std::span<glm::mat4> out = view(skinning_, stack);
    for (size_t j = 0; j < matrices.size(); ++j) out[j] = matrices[j] * rig.inverse_binds[j];
    skinning = out;
  }
  const std::span<Sphere> spheres = view(spheres_);
  if (options_.refit == RigRefit::kRigid) {
    const std::span<glm::mat4> transforms = view(transforms_, stack);
    for (size_t k = 0; k < spheres.size(); ++k) transforms[k] = skinning[rig.sphere_joints[k]];
    rigid_spheres(rig.binding, transforms, spheres);
    for (size_t k = 0; k < spheres.size(); ++k) {
      const Sphere& s = spheres[k];
      if (!std::isfinite(s.center.x) || !std::isfinite(s.center.y) || !std::isfinite(s.center.z) ||
          !std::isfinite(s.radius))
        return Error{"rig instance: spheres[" + std::to_string(k) + "]: non-finite after the rigid move"};
    }
  } else {
    const std::span<glm::vec3> skinned = view(skinned_, stack);
    skin_points(rig.bind_positions, rig.influences, rig.joints, rig.weights, skinning, skinned);
    const RefitState state{view(points_, stack), view(scratch_, stack), view(support_)};
    if (Status s = refit_spheres(rig.binding, skinned, state, spheres); !s) return s;
  }
  counts_ = ContactCounts{};
  if (!options_.query) return {};
  ContactQuery query;
  query.mode = options_.contacts;
  query.margin = margin_;
  query.frames = skinning;
  auto counts = collider_.collide_self(spheres, query, view(contacts_), view(summary_));
  if (!counts) return Error{counts.error().message};
  counts_ = counts.value();
  return {};
}

}  // namespace spherig
