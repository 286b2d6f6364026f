// Sphere collision queries (DESIGN.md §2): region boxes refitted per frame as the top level of
// a two-level box hierarchy (van den Bergen, JGT 1997); exact sphere–sphere narrow phase.
#include "spherig/sphere_collider.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

namespace spherig {
namespace {

// Contact order: (a, kind, b).
bool contact_less(const Contact& x, const Contact& y) {
  if (x.a != y.a) return x.a < y.a;
  if (x.kind != y.kind) return x.kind < y.kind;
  return x.b < y.b;
}

// Keeps the smallest `capacity` contacts in contact order: appends until full, then keeps a
// max-heap of the span and replaces its top when a smaller contact comes.
class ContactSink {
 public:
  explicit ContactSink(std::span<Contact> out) : out_(out) {}
  void push(const Contact& c) {
    ++found_;
    if (size_ < out_.size()) {
      out_[size_++] = c;
      return;
    }
    if (out_.empty()) return;
    if (!heap_) {
      std::make_heap(out_.begin(), out_.end(), contact_less);
      heap_ = true;
    }
    if (!contact_less(c, out_.front())) return;
    std::pop_heap(out_.begin(), out_.end(), contact_less);
    out_.back() = c;
    std::push_heap(out_.begin(), out_.end(), contact_less);
  }
  // Sorts what was kept; returns how many.
  uint32_t finish() {
    if (heap_) std::sort_heap(out_.begin(), out_.end(), contact_less);
    else std::sort(out_.begin(), out_.begin() + size_, contact_less);
    return uint32_t(size_);
  }
  uint32_t found() const { return found_; }

 private:
  std::span<Contact> out_;
  size_t size_ = 0;
  uint32_t found_ = 0;
  bool heap_ = false;
};

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

Status check_spheres(std::span<const Sphere> s, const char* what) {
  for (size_t i = 0; i < s.size(); ++i) {
    if (!finite(s[i].center) || !std::isfinite(s[i].radius) || s[i].radius < 0.0f)
      return Error{std::string(what) + "[" + std::to_string(i) + "]: centre must be finite and radius finite and >= 0"};
  }
  return {};
}

Status check_query(std::span<const Sphere> spheres, size_t expected, const ContactQuery& q) {
  if (spheres.size() != expected)
    return Error{"spheres: " + std::to_string(spheres.size()) + " given, the collider was made for " +
                 std::to_string(expected)};
  if (!std::isfinite(q.margin) || q.margin < 0.0f)
    return Error{"query.margin: must be finite and >= 0, got " + std::to_string(q.margin)};
  return check_spheres(spheres, "spheres");
}

// Box slack so that rounding in the box bounds never culls a pair the exact test
// (d² <= (r_a + r_b + margin)²) accepts; the exact test decides.
float slack(float c, float r, float margin) { return 1e-5f * (std::fabs(c) + r + margin); }

}  // namespace

Result<SphereCollider> SphereCollider::create(std::span<const uint32_t> sphere_regions,
                                              std::span<const uint32_t> sphere_joints, CollisionFilter filter,
                                              BroadPhase broad_phase) {
  const size_t n = sphere_regions.size();
  if (sphere_joints.size() != n)
    return Error{"sphere_joints: " + std::to_string(sphere_joints.size()) + " ids for " + std::to_string(n) + " spheres"};
  if (n > kMaxColliderSpheres)
    return Error{"sphere_regions: " + std::to_string(n) + " spheres, at most " + std::to_string(kMaxColliderSpheres)};
  const uint32_t regions = filter.region_count();
  std::vector<uint64_t> per_region(regions, 0);
  for (size_t i = 0; i < n; ++i) {
    if (sphere_regions[i] >= regions)
      return Error{"sphere_regions[" + std::to_string(i) + "]: region " + std::to_string(sphere_regions[i]) +
                   " out of range (the filter has " + std::to_string(regions) + " regions)"};
    ++per_region[sphere_regions[i]];
  }
  SphereCollider c;
  c.broad_phase_ = broad_phase;
  c.regions_.assign(sphere_regions.begin(), sphere_regions.end());
  c.joints_.assign(sphere_joints.begin(), sphere_joints.end());
  c.pair_slot_.assign(size_t(regions) * regions, kNoId);
  uint64_t bound = 0;
  for (uint32_t a = 0; a < regions; ++a) {
    for (uint32_t b = a + 1; b < regions; ++b) {
      if (!filter.allows(a, b) || per_region[a] == 0 || per_region[b] == 0) continue;
      const uint32_t slot = uint32_t(c.pair_regions_.size());
      c.pair_slot_[size_t(a) * regions + b] = c.pair_slot_[size_t(b) * regions + a] = slot;
      c.pair_regions_.push_back({a, b});
      bound += per_region[a] * per_region[b];
    }
  }
  c.contact_bound_ = uint32_t(bound);  // <= n(n-1)/2 < 2^31 for n <= kMaxColliderSpheres
  c.filter_ = std::move(filter);
  c.region_offsets_.assign(regions + 1, 0);
  for (uint32_t r = 0; r < regions; ++r) c.region_offsets_[r + 1] = c.region_offsets_[r] + uint32_t(per_region[r]);
  c.members_.resize(n);
  std::vector<uint32_t> fill(c.region_offsets_.begin(), c.region_offsets_.end() - 1);
  for (uint32_t i = 0; i < n; ++i) c.members_[fill[c.regions_[i]]++] = i;
  c.box_items_.resize(n);
  c.boxes_.resize(regions);
  c.side_a_.resize(n);
  c.side_b_.resize(n);
  c.pairs_.assign(c.pair_regions_.size(), PairState{0, 0.0f, 0, 0});
  c.touched_.reserve(c.pair_regions_.size());
  return c;
}

Result<ContactCounts> SphereCollider::collide_self(std::span<const Sphere> spheres, const ContactQuery& query,
                                                   std::span<Contact> contacts,
                                                   std::span<RegionPairContact> summary) {
  if (Status s = check_query(spheres, regions_.size(), query); !s) return Error{s.message()};
  const uint32_t n = sphere_count();
  const uint32_t regions = filter_.region_count();
  const float margin = query.margin;
  ContactSink sink(contacts);
  bool stop = false;
  // Exact test: d² <= (r_i + r_j + margin)².
  const auto touch = [margin](const glm::vec3& ci, float ri, const glm::vec3& cj, float rj) {
    const glm::vec3 v = cj - ci;
    const float reach = ri + rj + margin;
    return glm::dot(v, v) <= reach * reach;
  };
  // Records a contact (ids in any order) whose regions have summary slot `slot`.
  const auto record = [&](uint32_t i, uint32_t j, uint32_t slot) {
    const uint32_t a = std::min(i, j), b = std::max(i, j);
    Contact c;
    sphere_contact_geometry(spheres[a].center, spheres[a].radius, spheres[b].center, spheres[b].radius, c);
    PairState& p = pairs_[slot];
    if (p.count == 0) {
      touched_.push_back(slot);
      p = {0, c.depth, a, b};
    } else if (c.depth > p.max_depth || (c.depth == p.max_depth && (a < p.a || (a == p.a && b < p.b)))) {
      p.max_depth = c.depth;
      p.a = a;
      p.b = b;
    }
    ++p.count;
    if (query.mode == ContactMode::kDeepestPerRegionPair) return;
    c.a = a;
    c.b = b;
    c.region_a = regions_[a];
    c.region_b = regions_[b];
    c.joint_a = joints_[a];
    c.joint_b = joints_[b];
    sink.push(c);
    if (query.mode == ContactMode::kAny) stop = true;
  };

  const auto overlap = [](const glm::vec3& alo, const glm::vec3& ahi, const glm::vec3& blo, const glm::vec3& bhi) {
    return alo.x <= bhi.x && blo.x <= ahi.x && alo.y <= bhi.y && blo.y <= ahi.y && alo.z <= bhi.z && blo.z <= ahi.z;
  };
  if (broad_phase_ == BroadPhase::kRegionBoxes) {
    for (uint32_t r = 0; r < regions; ++r) {
      Box& box = boxes_[r];
      box = {glm::vec3(FLT_MAX), glm::vec3(-FLT_MAX)};
      for (uint32_t k = region_offsets_[r]; k < region_offsets_[r + 1]; ++k) {
        const uint32_t id = members_[k];
        const Sphere& s = spheres[id];
        const float h = s.radius + 0.5f * margin +
                        slack(std::max({std::fabs(s.center.x), std::fabs(s.center.y), std::fabs(s.center.z)}), s.radius, margin);
        BoxItem& item = box_items_[k];
        item = {s.center - h, s.center + h, s.center, s.radius, id};
        box.lo = glm::min(box.lo, item.lo);
        box.hi = glm::max(box.hi, item.hi);
      }
    }
    for (uint32_t slot = 0; slot < pair_regions_.size() && !stop; ++slot) {
      const uint32_t ra = pair_regions_[slot].a, rb = pair_regions_[slot].b;
      const Box &ba = boxes_[ra], &bb = boxes_[rb];
      if (!overlap(ba.lo, ba.hi, bb.lo, bb.hi)) continue;
      // Only spheres reaching into the other region's box can touch one of its spheres.
      uint32_t na = 0, nb = 0;
      for (uint32_t k = region_offsets_[ra]; k < region_offsets_[ra + 1]; ++k)
        if (overlap(box_items_[k].lo, box_items_[k].hi, bb.lo, bb.hi)) side_a_[na++] = k;
      if (na == 0) continue;
      for (uint32_t k = region_offsets_[rb]; k < region_offsets_[rb + 1]; ++k)
        if (overlap(box_items_[k].lo, box_items_[k].hi, ba.lo, ba.hi)) side_b_[nb++] = k;
      for (uint32_t i = 0; i < na && !stop; ++i) {
        const BoxItem& p = box_items_[side_a_[i]];
        for (uint32_t j = 0; j < nb && !stop; ++j) {
          const BoxItem& q = box_items_[side_b_[j]];
          if (touch(p.center, p.radius, q.center, q.radius)) record(p.id, q.id, slot);
        }
      }
    }
  } else if (broad_phase_ == BroadPhase::kAllPairs) {
    for (uint32_t i = 0; i < n && !stop; ++i) {
      const uint32_t* row = &pair_slot_[size_t(regions_[i]) * regions];
      for (uint32_t j = i + 1; j < n && !stop; ++j)
        if (const uint32_t slot = row[regions_[j]];
            slot != kNoId && touch(spheres[i].center, spheres[i].radius, spheres[j].center, spheres[j].radius))
          record(i, j, slot);
    }
  }

  ContactCounts counts;
  std::sort(touched_.begin(), touched_.end());  // slots are in (region_a, region_b) order
  counts.region_pairs_found = query.mode == ContactMode::kAny ? 0 : uint32_t(touched_.size());
  if (query.mode == ContactMode::kDeepestPerRegionPair) {
    counts.contacts_found = uint32_t(touched_.size());
    for (uint32_t slot : touched_) {
      if (counts.contacts == contacts.size()) break;
      const PairState& p = pairs_[slot];
      Contact& c = contacts[counts.contacts++];
      c = Contact{};
      sphere_contact_geometry(spheres[p.a].center, spheres[p.a].radius, spheres[p.b].center, spheres[p.b].radius, c);
      c.a = p.a;
      c.b = p.b;
      c.region_a = regions_[p.a];
      c.region_b = regions_[p.b];
      c.joint_a = joints_[p.a];
      c.joint_b = joints_[p.b];
    }
  } else {
    counts.contacts = sink.finish();
    counts.contacts_found = sink.found();
  }
  for (uint32_t slot : touched_) {
    PairState& p = pairs_[slot];
    if (query.mode != ContactMode::kAny && counts.region_pairs < summary.size())
      summary[counts.region_pairs++] = {pair_regions_[slot].a, pair_regions_[slot].b, p.count, p.max_depth, p.a, p.b};
    p.count = 0;
  }
  touched_.clear();
  return counts;
}

Result<ContactCounts> SphereCollider::collide_world(std::span<const Sphere> spheres,
                                                    std::span<const Sphere> world_spheres,
                                                    std::span<const Capsule> world_capsules,
                                                    const ContactQuery& query, std::span<Contact> contacts) const {
  if (Status s = check_query(spheres, regions_.size(), query); !s) return Error{s.message()};
  if (query.mode == ContactMode::kDeepestPerRegionPair)
    return Error{"query.mode: kDeepestPerRegionPair is for self queries only"};
  if (Status s = check_spheres(world_spheres, "world_spheres"); !s) return Error{s.message()};
  for (size_t i = 0; i < world_capsules.size(); ++i) {
    const Capsule& c = world_capsules[i];
    if (!finite(c.p0) || !finite(c.p1) || !std::isfinite(c.radius) || c.radius < 0.0f)
      return Error{"world_capsules[" + std::to_string(i) + "]: ends must be finite and radius finite and >= 0"};
  }
  ContactCounts counts;
  if (spheres.empty()) return counts;
  const float margin = query.margin;
  glm::vec3 lo{FLT_MAX}, hi{-FLT_MAX};  // character bounds, widened by the margin and slack
  for (const Sphere& s : spheres) {
    lo = glm::min(lo, s.center - s.radius);
    hi = glm::max(hi, s.center + s.radius);
  }
  const glm::vec3 extent = glm::max(glm::abs(lo), glm::abs(hi));
  const float pad = margin + slack(std::max({extent.x, extent.y, extent.z}), 0.0f, margin);
  lo -= pad;
  hi += pad;
  const auto culled = [&](const glm::vec3& blo, const glm::vec3& bhi) {
    return glm::any(glm::lessThan(bhi, lo)) || glm::any(glm::greaterThan(blo, hi));
  };
  const auto emit = [&](uint32_t a, uint32_t b, ContactKind kind, const glm::vec3& cb, float rb) {
    const glm::vec3 v = cb - spheres[a].center;
    const float reach = spheres[a].radius + rb + margin;
    if (glm::dot(v, v) > reach * reach) return false;
    ++counts.contacts_found;
    if (counts.contacts < contacts.size()) {
      Contact& c = contacts[counts.contacts++];
      c = Contact{};
      sphere_contact_geometry(spheres[a].center, spheres[a].radius, cb, rb, c);
      c.a = a;
      c.b = b;
      c.region_a = regions_[a];
      c.joint_a = joints_[a];
      c.kind = kind;
    }
    return query.mode == ContactMode::kAny;
  };
  // Obstacles passing the cull, tested per character sphere so the output is in (a, kind, b) order.
  for (uint32_t a = 0; a < spheres.size(); ++a) {
    for (uint32_t k = 0; k < world_spheres.size(); ++k) {
      const Sphere& w = world_spheres[k];
      if (culled(w.center - w.radius, w.center + w.radius)) continue;
      if (emit(a, k, ContactKind::kWorldSphere, w.center, w.radius)) return counts;
    }
    for (uint32_t k = 0; k < world_capsules.size(); ++k) {
      const Capsule& w = world_capsules[k];
      if (culled(glm::min(w.p0, w.p1) - w.radius, glm::max(w.p0, w.p1) + w.radius)) continue;
      if (emit(a, k, ContactKind::kWorldCapsule, closest_on_segment(w.p0, w.p1, spheres[a].center), w.radius))
        return counts;
    }
  }
  return counts;
}

}  // namespace spherig
