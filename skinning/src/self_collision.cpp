// Self-collision on spheres and exact ground truth under one filter (METRICS.md "Self-collision
// against exact ground truth"): the glue between the region tree, SphereCollider and
// ExactContactQuery; the geometry lives in lib/.
#include "spherig/self_collision.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "spherig/mesh_query.h"
#include "spherig/metrics.h"
#include "spherig/pose_sampler.h"
#include "spherig/skinning.h"

namespace spherig {

Result<SelfCollision> SelfCollision::create(const Character& character, const RegionMap& regions,
                                            std::span<const uint32_t> triangle_region,
                                            std::span<const uint32_t> sphere_region,
                                            std::span<const uint32_t> sphere_joint, const SelfCollisionOptions& options) {
  const uint32_t region_count = uint32_t(regions.regions.size());
  if (region_count == 0) return Error{"self collision: the character has no regions"};
  if (triangle_region.size() != character.bind_mesh.triangles.size())
    return Error{"self collision: " + std::to_string(triangle_region.size()) + " triangle regions for " +
                 std::to_string(character.bind_mesh.triangles.size()) + " triangles"};
  for (size_t t = 0; t < triangle_region.size(); ++t)
    if (triangle_region[t] >= region_count)
      return Error{"self collision: triangle " + std::to_string(t) + ": region " + std::to_string(triangle_region[t]) +
                   " out of range (" + std::to_string(region_count) + " regions)"};
  if (!(options.margin >= 0.0f) || !std::isfinite(options.margin))
    return Error{"self collision: margin must be finite and >= 0"};
  if (!(options.threshold >= 0.0f) || !std::isfinite(options.threshold))
    return Error{"self collision: threshold must be finite and >= 0"};

  std::vector<int32_t> parents(region_count);
  std::vector<std::string> names(region_count);
  for (uint32_t r = 0; r < region_count; ++r) {
    parents[r] = regions.regions[r].parent;
    names[r] = regions.regions[r].name;
  }
  auto include = parse_region_pairs(options.include, names);
  if (!include) return Error{"self collision: include: " + include.error().message};
  auto exclude = parse_region_pairs(options.exclude, names);
  if (!exclude) return Error{"self collision: exclude: " + exclude.error().message};
  CollisionFilterSettings settings;
  settings.hops = options.hops;
  settings.include = include.value();
  settings.exclude = exclude.value();
  auto filter = CollisionFilter::create(parents, settings);
  if (!filter) return Error{"self collision: filter: " + filter.error().message};

  SelfCollision out;
  out.character_ = &character;
  out.region_count_ = region_count;
  out.pairs_ = filter.value().allowed_pairs();
  out.pair_index_.assign(size_t(region_count) * region_count, UINT32_MAX);
  for (uint32_t i = 0; i < out.pairs_.size(); ++i) {
    const RegionPair& p = out.pairs_[i];
    out.pair_index_[size_t(p.a) * region_count + p.b] = out.pair_index_[size_t(p.b) * region_count + p.a] = i;
  }
  auto collider = SphereCollider::create(sphere_region, sphere_joint, std::move(filter).value());
  if (!collider) return Error{"self collision: spheres: " + collider.error().message};
  out.collider_ = std::move(collider).value();
  out.contacts_.resize(out.collider_.contact_bound());
  out.summary_.resize(out.collider_.region_pair_bound());
  out.sphere_contact_.assign(out.pairs_.size(), 0);
  out.exact_.assign(out.pairs_.size(), ExactPairContact{});

  // D and the first frame: the rest pose in model space (bind space may differ, character.h).
  Pose rest = make_pose(character);
  sample_pose(character, nullptr, 0.0f, TimeWrap::kClamp, rest);
  TriangleMesh rest_mesh = skinned_mesh(character, rest.skinning);
  out.diagonal_ = bounding_box_diagonal(rest_mesh);
  if (!(out.diagonal_ > 0.0f) || !std::isfinite(out.diagonal_))
    return Error{"self collision: the rest-pose mesh has no extent"};
  out.threshold_ = options.threshold * out.diagonal_;
  out.margin_ = options.margin * out.diagonal_;
  if (!(options.coherence >= 0.0f && options.coherence <= 1.0f))
    return Error{"self collision: coherence " + std::to_string(options.coherence) + " must be in [0, 1] (a fraction of D)"};
  if (Status s = out.collider_.set_coherence(options.coherence * out.diagonal_); !s)
    return Error{"self collision: " + s.message()};
  // Welding on the bind mesh: vertices split in the file are bit-identical there.
  auto exact = ExactContactQuery::create(character.bind_mesh, triangle_region, out.threshold_);
  if (!exact) return Error{"self collision: exact: " + exact.error().message};
  out.exact_query_.emplace(std::move(exact).value());
  out.rest_positions_ = rest_mesh.positions;
  out.sphere_region_.assign(sphere_region.begin(), sphere_region.end());
  out.positions_ = std::move(rest_mesh.positions);
  if (Status s = out.exact_query_->update(out.positions_); !s) return Error{"self collision: rest pose: " + s.message()};
  return out;
}

Result<std::vector<float>> SelfCollision::calibrate(std::span<const Sphere> rest_spheres, SurfaceOffset method,
                                                   std::span<const glm::mat4> rest_frames,
                                                   std::span<const uint32_t> frame_slots) {
  const size_t n = rest_spheres.size();
  if (n != collider_.sphere_count())
    return Error{"self collision: calibrate: " + std::to_string(n) + " spheres for " +
                 std::to_string(collider_.sphere_count())};
  for (size_t i = 0; i < n; ++i) {
    const Sphere& s = rest_spheres[i];
    if (!std::isfinite(s.center.x) || !std::isfinite(s.center.y) || !std::isfinite(s.center.z) ||
        !std::isfinite(s.radius) || s.radius < 0.0f)
      return Error{"self collision: calibrate: sphere " + std::to_string(i) + ": not finite or negative radius"};
  }
  const bool directional = method == SurfaceOffset::kDirection;
  if (directional) {
    if (frame_slots.size() != n)
      return Error{"self collision: calibrate: " + std::to_string(frame_slots.size()) + " frame slots for " +
                   std::to_string(n) + " spheres"};
    for (size_t i = 0; i < n; ++i)
      if (frame_slots[i] >= rest_frames.size())
        return Error{"self collision: calibrate: sphere " + std::to_string(i) + ": frame slot " +
                     std::to_string(frame_slots[i]) + " out of range (" + std::to_string(rest_frames.size()) +
                     " frames)"};
  }
  const uint32_t grid = kContactOffsetGrid, bins = directional ? grid * grid : 1;
  std::vector<float> offsets(n * bins, 0.0f);
  if (method != SurfaceOffset::kNone) {
    TriangleMesh rest{character_->bind_mesh};
    rest.positions = rest_positions_;
    auto mq = MeshQuery::build(rest);
    if (!mq) return Error{"self collision: calibrate: " + mq.error().message};
    // Probe directions: 256 Fibonacci points, or (direction offsets) kBinSamples² per bin in the
    // sphere's frame, with their bin.
    std::vector<glm::vec3> unit;
    std::vector<uint32_t> unit_bin;
    if (directional) {
      for (uint32_t b = 0; b < bins; ++b)
        for (uint32_t v = 0; v < kBinSamples; ++v)
          for (uint32_t u = 0; u < kBinSamples; ++u) {
            unit.push_back(bin_direction(b, grid, (float(u) + 0.5f) / kBinSamples, (float(v) + 0.5f) / kBinSamples));
            unit_bin.push_back(b);
          }
    } else {
      unit.resize(256);
      fibonacci_points(unit);
      unit_bin.assign(unit.size(), 0);
    }
    std::vector<glm::vec3> probes;
    std::vector<uint32_t> probe_bin;
    std::vector<float> distance, signed_offset, sorted, bin_e;
    std::vector<uint8_t> inside, in_tested;
    for (size_t i = 0; i < n; ++i) {
      const Sphere& s = rest_spheres[i];
      const glm::mat3 frame = directional ? glm::mat3(rest_frames[frame_slots[i]]) : glm::mat3(1.0f);
      probes.clear();
      probe_bin.clear();
      in_tested.clear();
      for (size_t k = 0; k < unit.size(); ++k) {
        const glm::vec3 p = s.center + s.radius * (directional ? glm::normalize(frame * unit[k]) : unit[k]);
        // Inside another sphere of its region or of a region never tested against it (the
        // joint's neighbour): not on the body's surface. Spheres of tested regions do not
        // hide a probe: an overlap with them at rest is what the offset must see.
        bool covered = false, tested = false;
        for (size_t j = 0; j < n && !covered; ++j) {
          if (j == i || !(glm::distance(p, rest_spheres[j].center) < rest_spheres[j].radius)) continue;
          if (filter().allows(sphere_region_[i], sphere_region_[j])) tested = true;
          else covered = true;
        }
        if (covered) continue;
        probes.push_back(p);
        probe_bin.push_back(unit_bin[k]);
        in_tested.push_back(tested);
      }
      if (probes.empty()) {
        std::fill_n(offsets.begin() + i * bins, bins, 0.5f * threshold_);
        continue;
      }
      distance.resize(probes.size());
      inside.resize(probes.size());
      mq.value().distances(probes, distance);
      mq.value().inside(probes, inside);
      signed_offset.resize(probes.size());
      float overlap_max = -INFINITY;  // over the probes inside a tested region's sphere at rest
      for (size_t k = 0; k < probes.size(); ++k) {
        signed_offset[k] = inside[k] ? -distance[k] : distance[k];
        if (in_tested[k]) overlap_max = std::max(overlap_max, signed_offset[k]);
      }
      sorted = signed_offset;
      std::sort(sorted.begin(), sorted.end());
      float e = 0.0f;
      switch (method) {
        case SurfaceOffset::kMean: {
          double sum = 0.0;
          for (float v : sorted) sum += v;
          e = float(sum / double(sorted.size()));
          break;
        }
        case SurfaceOffset::kP90:
        case SurfaceOffset::kDirection: e = sorted[(sorted.size() - 1) * 9 / 10]; break;
        case SurfaceOffset::kMax: e = sorted.back(); break;
        case SurfaceOffset::kNone: break;
      }
      // Overlaps with tested regions already present at rest are contacts only if the
      // surfaces meet there: take them at their worst.
      e = std::max(e, overlap_max);
      if (!directional) {
        offsets[i] = 0.5f * threshold_ - e;
        continue;
      }
      // Per bin, the largest surface offset of its exposed probes (an overlap at rest included):
      // the side of the sphere that faces a contact in that direction, but no more than the
      // sphere's own rule above (its worst tenth of probes are outliers there as here). Bins
      // with no exposed probe (inside the region's other spheres) keep that rule.
      bin_e.assign(bins, -INFINITY);
      for (size_t k = 0; k < probes.size(); ++k) bin_e[probe_bin[k]] = std::max(bin_e[probe_bin[k]], signed_offset[k]);
      for (uint32_t b = 0; b < bins; ++b) offsets[i * bins + b] = 0.5f * threshold_ - (bin_e[b] == -INFINITY ? e : std::min(bin_e[b], e));
    }
  }
  Status st = directional ? collider_.set_direction_offsets(offsets, grid, frame_slots) : collider_.set_offsets(offsets);
  if (!st) return Error{"self collision: calibrate: " + st.message()};
  return offsets;
}

Status SelfCollision::query_spheres(std::span<const Sphere> spheres, ContactMode mode,
                                    std::span<const glm::mat4> frames) {
  if (mode == ContactMode::kAny) return Error{"self collision: query_spheres needs kAll or kDeepestPerRegionPair"};
  ContactQuery query;
  query.mode = mode;
  query.margin = margin_;
  query.frames = frames;
  auto counts = collider_.collide_self(spheres, query, contacts_, summary_);
  if (!counts) return Error{counts.error().message};
  counts_ = counts.value();
  std::fill(sphere_contact_.begin(), sphere_contact_.end(), uint8_t{0});
  for (const RegionPairContact& s : summary()) {
    const uint32_t i = pair_index_[size_t(s.region_a) * region_count_ + s.region_b];
    if (i != UINT32_MAX && s.count > 0) sphere_contact_[i] = 1;
  }
  return {};
}

Status SelfCollision::pose_mesh(std::span<const glm::mat4> skinning) {
  if (skinning.size() != character_->slots.size())
    return Error{"self collision: " + std::to_string(skinning.size()) + " skinning matrices for " +
                 std::to_string(character_->slots.size()) + " slots"};
  skin_positions(*character_, skinning, positions_);
  return exact_query_->update(positions_);
}

Status SelfCollision::query_exact(ExactContactMode mode) { return exact_query_->query(pairs_, exact_, mode); }

ItemCounts SelfCollision::count_items() const {
  ItemCounts c;
  c.items = pairs_.size();
  for (size_t i = 0; i < pairs_.size(); ++i) {
    const bool s = sphere_contact_[i] != 0, e = exact_[i].contact;
    c.tp += s && e;
    c.fp += s && !e;
    c.fn += !s && e;
  }
  return c;
}

Result<std::vector<uint32_t>> map_sphere_regions(std::span<const uint32_t> file_regions,
                                                 std::span<const std::string> names, const RegionMap& regions) {
  std::vector<uint32_t> to_map(names.size(), UINT32_MAX);
  for (size_t n = 0; n < names.size(); ++n) {
    for (uint32_t r = 0; r < regions.regions.size(); ++r)
      if (regions.regions[r].name == names[n]) to_map[n] = r;
    if (to_map[n] == UINT32_MAX) return Error{"region \"" + names[n] + "\" is not a region of this character"};
  }
  std::vector<uint32_t> out(file_regions.size());
  for (size_t k = 0; k < file_regions.size(); ++k) {
    if (file_regions[k] >= names.size())
      return Error{"sphere " + std::to_string(k) + ": region " + std::to_string(file_regions[k]) + " out of range"};
    out[k] = to_map[file_regions[k]];
  }
  return out;
}

}  // namespace spherig
