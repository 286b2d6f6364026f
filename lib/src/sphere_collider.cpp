// Sphere collision queries (DESIGN.md §2): region boxes refitted per frame as the top level of
// a two-level box hierarchy (van den Bergen, JGT 1997); exact sphere–sphere narrow phase.
#include "spherig/sphere_collider.h"

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstring>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>
#if defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace spherig {
namespace {

// Lexicographic order of spheres by centre, then radius: the geometry, not the index.
bool sphere_before(const Sphere& p, const Sphere& q) {
  if (p.center.x != q.center.x) return p.center.x < q.center.x;
  if (p.center.y != q.center.y) return p.center.y < q.center.y;
  if (p.center.z != q.center.z) return p.center.z < q.center.z;
  return p.radius < q.radius;
}

// Pair (a, b) before pair (c, d) by their spheres' geometry, each pair's lesser sphere first:
// a tie in depth then picks the same contact whatever order the spheres are given in.
bool pair_before(std::span<const Sphere> s, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  const Sphere* p0 = &s[a];
  const Sphere* p1 = &s[b];
  const Sphere* q0 = &s[c];
  const Sphere* q1 = &s[d];
  if (sphere_before(*p1, *p0)) std::swap(p0, p1);
  if (sphere_before(*q1, *q0)) std::swap(q0, q1);
  if (sphere_before(*p0, *q0)) return true;
  if (sphere_before(*q0, *p0)) return false;
  return sphere_before(*p1, *q1);
}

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
  return {};
}

// Four floats in one register (GCC/Clang vector extension; SSE on x86-64): a sphere is
// (x, y, z, r), a box corner is (x, y, z, unused).
using F4 = float __attribute__((vector_size(16)));
using I4 = int32_t __attribute__((vector_size(16)));
static_assert(sizeof(Sphere) == sizeof(F4));

F4 load4(const float* p) {
  F4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
void store4(float* p, F4 v) { std::memcpy(p, &v, sizeof v); }
F4 min4(F4 a, F4 b) { return a < b ? a : b; }
F4 max4(F4 a, F4 b) { return a > b ? a : b; }
F4 splat4(float x) { return F4{x, x, x, x}; }
F4 abs4(F4 a) { return F4(I4(a) & 0x7fffffff); }  // the sign bit cleared (of a zero too)
// Bit k set when lane k of comparison mask m is (all ones): one instruction with SSE.
uint32_t mask4(I4 m) {
#if defined(__SSE__)
  return uint32_t(_mm_movemask_ps(__m128(m)));
#else
  return uint32_t((m[0] & 1) | (m[1] & 2) | (m[2] & 4) | (m[3] & 8));
#endif
}
// Boxes [alo, ahi] and [blo, bhi] overlap (lanes x, y, z).
bool overlap4(F4 alo, F4 ahi, F4 blo, F4 bhi) { return (mask4((alo <= bhi) & (blo <= ahi)) & 7u) == 7u; }

// Validity of sphere rows (x, y, z, r) read one at a time: every v - v is 0 exactly when v is
// finite (inf - inf and NaN give NaN), and the smallest radius must be >= 0.
struct RowValidity {
  F4 nonfinite = {}, smallest = splat4(FLT_MAX);
  void add(F4 v) {
    nonfinite += v - v;
    smallest = min4(smallest, v);
  }
  bool ok() const { return mask4(nonfinite == 0.0f) == 15u && smallest[3] >= 0.0f; }
};

// Relative box slack: wider than the rounding of c ± h (per lane, relative to |c| + h), so
// that a box never culls a pair the exact test (d² <= (reach_a + reach_b)² in float) accepts;
// the exact test decides.
constexpr float kSlack = 1e-5f;

}  // namespace

namespace {

// direction_bin's body, forced inline into the pair test (a call per side costs as much as the
// arithmetic; GCC -O2 keeps these as calls otherwise).
[[gnu::always_inline]] inline uint32_t bin_of(const glm::vec3& v, uint32_t grid) {
  const float l1 = std::abs(v.x) + std::abs(v.y) + std::abs(v.z);
  if (!(l1 > 0.0f) || !(l1 <= FLT_MAX)) return 0;
  float px = v.x / l1, py = v.y / l1;
  if (v.z < 0.0f) {  // the lower half folds over the square's corners
    const float ax = std::abs(px), ay = std::abs(py);
    px = px >= 0.0f ? 1.0f - ay : ay - 1.0f;
    py = py >= 0.0f ? 1.0f - ax : ax - 1.0f;
  }
  const float g = float(grid);
  const uint32_t i = std::min(uint32_t(std::max((px + 1.0f) * 0.5f * g, 0.0f)), grid - 1);
  const uint32_t j = std::min(uint32_t(std::max((py + 1.0f) * 0.5f * g, 0.0f)), grid - 1);
  return j * grid + i;
}

}  // namespace

uint32_t direction_bin(const glm::vec3& v, uint32_t grid) { return bin_of(v, grid); }

glm::vec3 bin_direction(uint32_t bin, uint32_t grid, float u, float v) {
  const float px = 2.0f * (float(bin % grid) + u) / float(grid) - 1.0f;
  const float py = 2.0f * (float(bin / grid) + v) / float(grid) - 1.0f;
  const float z = 1.0f - std::abs(px) - std::abs(py);
  if (z >= 0.0f) return glm::normalize(glm::vec3(px, py, z));
  const float x = px >= 0.0f ? 1.0f - std::abs(py) : std::abs(py) - 1.0f;
  const float y = py >= 0.0f ? 1.0f - std::abs(px) : std::abs(px) - 1.0f;
  return glm::normalize(glm::vec3(x, y, z));
}

namespace {

// The rows of m⁻¹ · det (the cross products of m's columns), then det: 10 floats.
void inverse_rows(const glm::mat4& m, float* out) {
  const glm::vec3 c0(m[0]), c1(m[1]), c2(m[2]);
  const glm::vec3 r0 = glm::cross(c1, c2), r1 = glm::cross(c2, c0), r2 = glm::cross(c0, c1);
  const float rows[10] = {r0.x, r0.y, r0.z, r1.x, r1.y, r1.z, r2.x, r2.y, r2.z, glm::dot(c0, r0)};
  std::memcpy(out, rows, sizeof rows);
}

// inverse_rows as 16 floats for vector code: the 3 columns of the rows, each times the sign of
// det (a negation: exact), then a lane mask that is all ones unless det is 0 or NaN.
void inverse_columns(const glm::mat4& m, float* out) {
  float r[10];
  inverse_rows(m, r);
  const float s = r[9] < 0.0f ? -1.0f : 1.0f;
  const I4 keep = I4{} + ((r[9] < 0.0f || r[9] > 0.0f) ? -1 : 0);
  const F4 cols[4] = {F4{s * r[0], s * r[3], s * r[6], 0.0f}, F4{s * r[1], s * r[4], s * r[7], 0.0f},
                      F4{s * r[2], s * r[5], s * r[8], 0.0f}, F4(keep)};
  std::memcpy(out, cols, sizeof cols);
}

// apply_rows from inverse_columns' floats, bit for bit: per lane the same products and sums
// in the same order ((x + y) + z, as glm::dot), negated when det < 0, zero when det is 0.
[[gnu::always_inline]] inline F4 apply_columns(const float* cols, F4 vx, F4 vy, F4 vz) {
  const F4 w = (load4(cols) * vx + load4(cols + 4) * vy) + load4(cols + 8) * vz;
  return F4(I4(w) & I4(load4(cols + 12)));
}

// to_frame from inverse_rows' floats.
[[gnu::always_inline]] inline glm::vec3 apply_rows(const float* rows, const glm::vec3& v) {
  const glm::vec3 w(glm::dot(glm::vec3(rows[0], rows[1], rows[2]), v), glm::dot(glm::vec3(rows[3], rows[4], rows[5]), v),
                    glm::dot(glm::vec3(rows[6], rows[7], rows[8]), v));
  const float det = rows[9];
  return det < 0.0f ? -w : det > 0.0f ? w : glm::vec3(0.0f);
}

// Which of a sphere's 5 offset bounds holds the bin of frame direction w: 0 to 3 by the signs
// of x and y (1: x >= 0, 2: y >= 0), the quadrant of the octahedral square whose bins it can
// fall in; 4 (all bins) when a negative x or y is so small against |w|₁ that direction_bin's
// quotient may be -0, which the fold of the lower half sends to the positive side.
[[gnu::always_inline]] inline uint32_t quadrant(const glm::vec3& w) {
  const float tiny = (std::abs(w.x) + std::abs(w.y) + std::abs(w.z)) * 0x1p-100f;
  if ((w.x < 0.0f && !(w.x < -tiny)) || (w.y < 0.0f && !(w.y < -tiny))) return 4;
  return (w.x < 0.0f ? 0u : 1u) + (w.y < 0.0f ? 0u : 2u);
}

}  // namespace

glm::vec3 to_frame(const glm::mat4& m, const glm::vec3& v) {
  float rows[10];
  inverse_rows(m, rows);
  return apply_rows(rows, v);
}

// What a self query writes: contacts in kAll order (truncating) and how many it found.
struct SphereCollider::Sink {
  std::span<const Sphere> spheres;
  std::span<Contact> contacts;
  ContactMode mode;
  const glm::mat4* frames = nullptr;  // with direction offsets
  float half_margin = 0.0f;
  uint32_t written = 0, found = 0;
};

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
  c.offsets_.assign(n, 0.0f);
  c.region_begin_.resize(regions);
  c.region_end_.resize(regions);
  uint32_t padded = 0;
  for (uint32_t r = 0; r < regions; ++r) {
    c.region_begin_[r] = padded;
    c.region_end_[r] = padded + uint32_t(per_region[r]);
    padded += (uint32_t(per_region[r]) + 3) & ~3u;
  }
  c.members_.assign(padded, kNoId);
  std::vector<uint32_t> fill = c.region_begin_;
  for (uint32_t i = 0; i < n; ++i) c.members_[fill[c.regions_[i]]++] = i;  // ascending ids per region
  std::vector<uint32_t> pair_slot(size_t(regions) * regions, kNoId);  // region × region -> slot
  uint64_t bound = 0;
  for (uint32_t a = 0; a < regions; ++a) {
    for (uint32_t b = a + 1; b < regions; ++b) {
      if (!filter.allows(a, b) || per_region[a] == 0 || per_region[b] == 0) continue;
      const uint32_t slot = uint32_t(c.pair_regions_.size());
      pair_slot[size_t(a) * regions + b] = pair_slot[size_t(b) * regions + a] = slot;
      c.pair_regions_.push_back({a, b});
      c.slot_ranges_.push_back({c.region_begin_[a], c.region_end_[a], c.region_begin_[b],
                                c.region_begin_[b] + ((c.region_end_[b] - c.region_begin_[b] + 3) & ~3u)});
      bound += per_region[a] * per_region[b];
    }
  }
  c.contact_bound_ = uint32_t(bound);  // <= n(n-1)/2 < 2^31 for n <= kMaxColliderSpheres
  c.filter_ = std::move(filter);
  // Padding regions: lo +inf, hi -inf.
  const uint32_t blocks = (regions + 3) / 4;
  for (uint32_t a = 0; a < regions; ++a)
    for (uint32_t k = (a + 1) / 4; k < blocks; ++k) {
      CullTest t{a, k, 0, kNoId};
      for (uint32_t lane = 0; lane < 4; ++lane) {
        const uint32_t b = 4 * k + lane;
        if (b <= a || b >= regions) continue;
        const uint32_t slot = pair_slot[size_t(a) * regions + b];
        if (slot == kNoId) continue;
        t.mask |= 1u << lane;
        t.first_slot = std::min(t.first_slot, slot);
      }
      if (t.mask != 0) c.cull_tests_.push_back(t);  // blocks without a tested partner: none
    }
  c.region_splats_.assign(24 * size_t(regions), 0.0f);
  c.region_boxes_.assign(24 * size_t(blocks), 0.0f);
  for (uint32_t k = 0; k < blocks; ++k)
    for (uint32_t lane = 0; lane < 4; ++lane)
      for (uint32_t axis = 0; axis < 3; ++axis) {
        c.region_boxes_[24 * size_t(k) + 4 * axis + lane] = INFINITY;
        c.region_boxes_[24 * size_t(k) + 4 * (3 + axis) + lane] = -INFINITY;
      }
  c.member_offset_.assign(4 * size_t(padded), -0.0f);
  for (size_t k = 0; k < padded; ++k) c.member_offset_[4 * k + 3] = 0.0f;
  // Padding never touches: inf - x = inf, and reach -inf makes every sum negative.
  c.x_.assign(padded, INFINITY);
  c.y_.assign(padded, INFINITY);
  c.z_.assign(padded, INFINITY);
  c.reach_.assign(padded, -INFINITY);
  c.packed_.assign(4 * size_t(padded), 0.0f);
  c.soa_ready_.assign(regions, 0);
  c.pairs_.assign(c.pair_regions_.size(), PairState{0, 0.0f, 0, 0});
  c.touched_.assign(c.pair_regions_.size(), 0);
  return c;
}

Status SphereCollider::set_offsets(std::span<const float> offsets) {
  if (offsets.size() != regions_.size())
    return Error{"offsets: " + std::to_string(offsets.size()) + " given for " + std::to_string(regions_.size()) +
                 " spheres"};
  for (size_t i = 0; i < offsets.size(); ++i)
    if (!std::isfinite(offsets[i])) return Error{"offsets[" + std::to_string(i) + "]: must be finite"};
  offsets_.assign(offsets.begin(), offsets.end());
  max_abs_offset_ = 0.0f;
  for (float o : offsets_) max_abs_offset_ = std::max(max_abs_offset_, std::abs(o));
  list_valid_ = false;
  for (size_t k = 0; k < members_.size(); ++k) member_offset_[4 * k + 3] = members_[k] == kNoId ? 0.0f : offsets_[members_[k]];
  grid_ = 0;
  table_.clear();
  borrowed_table_ = {};
  frame_slots_.clear();
  quadrant_max_.clear();
  smallest_offset_.clear();
  frame_bound_ = 0;
  frame_rows_.clear();
  frame_stamp_.clear();
  return {};
}

Status SphereCollider::set_direction_offsets(std::span<const float> table, uint32_t grid,
                                             std::span<const uint32_t> frame_slots, bool borrow) {
  const size_t n = regions_.size();
  if (grid == 0 || grid > kMaxOffsetGrid)
    return Error{"direction offsets: grid " + std::to_string(grid) + ", expected 1 to " + std::to_string(kMaxOffsetGrid)};
  const size_t bins = size_t(grid) * grid;
  if (table.size() != n * bins)
    return Error{"direction offsets: " + std::to_string(table.size()) + " given for " + std::to_string(n) +
                 " spheres of " + std::to_string(bins) + " bins"};
  if (frame_slots.size() != n)
    return Error{"direction offsets: " + std::to_string(frame_slots.size()) + " frame slots for " + std::to_string(n) +
                 " spheres"};
  // The broad phase and the vector sweep test with each sphere's largest offset: a superset.
  std::vector<float> largest(n, -INFINITY);
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < bins; ++k) {
      const float o = table[i * bins + k];
      if (!std::isfinite(o)) return Error{"direction offsets[" + std::to_string(i * bins + k) + "]: must be finite"};
      largest[i] = std::max(largest[i], o);
    }
  if (Status s = set_offsets(largest); !s) return s;
  grid_ = grid;
  if (borrow) borrowed_table_ = table;
  else table_.assign(table.begin(), table.end());
  frame_slots_.assign(frame_slots.begin(), frame_slots.end());
  for (uint32_t f : frame_slots_) frame_bound_ = std::max(frame_bound_, f + 1);
  // A non-negative x gives a column >= grid / 2 (the quotient is >= 0, folded or not), a
  // negative one <= grid / 2; rows likewise with y. Bin 0 (the zero or a non-finite
  // direction) is in every quadrant.
  quadrant_max_.assign(5 * n, 0.0f);
  smallest_offset_.assign(n, 0.0f);
  const uint32_t half = grid / 2;
  for (size_t i = 0; i < n; ++i) {
    const float* own = &table[i * bins];
    smallest_offset_[i] = *std::min_element(own, own + bins);
    for (uint32_t q = 0; q < 4; ++q) {
      const uint32_t c0 = q & 1 ? half : 0, c1 = q & 1 ? grid - 1 : std::min(half, grid - 1);
      const uint32_t r0 = q & 2 ? half : 0, r1 = q & 2 ? grid - 1 : std::min(half, grid - 1);
      float m = own[0];
      for (uint32_t r = r0; r <= r1; ++r)
        for (uint32_t c = c0; c <= c1; ++c) m = std::max(m, own[r * grid + c]);
      quadrant_max_[5 * i + q] = m;
    }
    quadrant_max_[5 * i + 4] = largest[i];
  }
  frame_rows_.assign(16 * size_t(frame_bound_), 0.0f);
  frame_stamp_.assign(frame_bound_, 0);
  query_stamp_ = 0;
  return {};
}

const float* SphereCollider::frame_rows(uint32_t f, const Sink& sink) {
  float* rows = &frame_rows_[16 * size_t(f)];
  if (frame_stamp_[f] != query_stamp_) {
    inverse_columns(sink.frames[f], rows);
    frame_stamp_[f] = query_stamp_;
  }
  return rows;
}

bool SphereCollider::touch_directional(uint32_t a, uint32_t b, const Sink& sink) {
  const Sphere& sa = sink.spheres[a];
  const Sphere& sb = sink.spheres[b];
  const glm::vec3 v = sb.center - sa.center;
  const float d2 = glm::dot(v, v);
  // A pair within reach under each sphere's smallest offset is within it under any bins' (the
  // same monotonic argument as the quadrant bound below): no frame, no bin needed.
  const float least = (sa.radius + smallest_offset_[a] + sink.half_margin) + (sb.radius + smallest_offset_[b] + sink.half_margin);
  if (least >= 0.0f && d2 <= least * least) return true;
  const size_t bins = size_t(grid_) * grid_;
  const std::span<const float> table = direction_offsets();
  const F4 vx = splat4(v.x), vy = splat4(v.y), vz = splat4(v.z);
  const F4 wa4 = apply_columns(frame_rows(frame_slots_[a], sink), vx, vy, vz);
  const F4 wb4 = apply_columns(frame_rows(frame_slots_[b], sink), -vx, -vy, -vz);
  const glm::vec3 wa(wa4[0], wa4[1], wa4[2]), wb(wb4[0], wb4[1], wb4[2]);
  // First each side's bound over the quadrant of its direction: >= its bin's offset, so this
  // sum is >= the rule's (float addition is monotonic) and a pair it rejects, the rule does.
  const float qa = quadrant_max_[5 * size_t(a) + quadrant(wa)], qb = quadrant_max_[5 * size_t(b) + quadrant(wb)];
  const float bound = (sa.radius + qa + sink.half_margin) + (sb.radius + qb + sink.half_margin);
  if (!(bound >= 0.0f && d2 <= bound * bound)) return false;
  const float oa = table[a * bins + bin_of(wa, grid_)];
  const float ob = table[b * bins + bin_of(wb, grid_)];
  // Each side's r + o + margin / 2, as the sweep's reach.
  const float sum = (sa.radius + oa + sink.half_margin) + (sb.radius + ob + sink.half_margin);
  return sum >= 0.0f && d2 <= sum * sum;
}

template <bool kCollect>
bool SphereCollider::sweep(uint32_t slot, bool cull, Sink& sink) {
  const SlotRange& s = slot_ranges_[slot];
  const uint32_t rb = pair_regions_[slot].b;
  const float* x = x_.data();
  const float* y = y_.data();
  const float* z = z_.data();
  const float* reach = reach_.data();
  const float* packed = packed_.data();
  if (!soa_ready_[rb]) {  // the higher side as structure of arrays (its padding is set at create)
    for (uint32_t k = s.b0; k < region_end_[rb]; ++k) {
      const F4 p = load4(packed + 4 * size_t(k));
      x_[k] = p[0], y_[k] = p[1], z_[k] = p[2], reach_[k] = p[3];
    }
    soa_ready_[rb] = 1;
  }
  const float* box = &region_boxes_[24 * size_t(rb / 4) + rb % 4];
  const F4 other_lo = {box[0], box[4], box[8], 0.0f}, other_hi = {box[12], box[16], box[20], 0.0f};
  for (uint32_t i = s.a0; i < s.a1; ++i) {
    const F4 v = load4(packed + 4 * size_t(i));
    if (cull) {  // this sphere's box, widened like the region boxes
      const F4 h = splat4(std::max(v[3], 0.0f));
      const F4 half = h + kSlack * (abs4(v) + h);
      if (!overlap4(v - half, v + half, other_lo, other_hi)) continue;
    }
    // Exact test against the whole other side, four at a time (the side is padded); the
    // lanes that hit, in id order.
    const F4 xi = splat4(v[0]), yi = splat4(v[1]), zi = splat4(v[2]), ri = splat4(v[3]);
    for (uint32_t j0 = s.b0; j0 < s.b1; j0 += 4) {
      const F4 dx = load4(x + j0) - xi, dy = load4(y + j0) - yi, dz = load4(z + j0) - zi, sum = load4(reach + j0) + ri;
      for (uint32_t hit = mask4((dx * dx + dy * dy + dz * dz <= sum * sum) & (sum >= 0.0f)); hit != 0; hit &= hit - 1) {
        const uint32_t j = j0 + uint32_t(std::countr_zero(hit));
        const uint32_t a = std::min(members_[i], members_[j]), b = std::max(members_[i], members_[j]);
        if constexpr (kCollect) {
          if (list_size_ == list_.size()) return false;
          list_[list_size_++] = {slot, a, b};
        } else {
          if (grid_ != 0 && !touch_directional(a, b, sink)) continue;
          if (!record(slot, a, b, sink)) return false;
        }
      }
    }
  }
  return true;
}

bool SphereCollider::record(uint32_t slot, uint32_t a, uint32_t b, Sink& sink) {
  const Sphere& sa = sink.spheres[a];
  const Sphere& sb = sink.spheres[b];
  const bool deepest_only = sink.mode == ContactMode::kDeepestPerRegionPair;
  Contact c;  // only its depth when only the deepest is wanted (its geometry comes at the end)
  if (deepest_only) c.depth = sphere_contact_depth(sa.center, sa.radius, sb.center, sb.radius);
  else sphere_contact_geometry(sa.center, sa.radius, sb.center, sb.radius, c);
  PairState& p = pairs_[slot];
  if (p.count == 0) {
    touched_[touched_count_++] = slot;
    p = {0, c.depth, a, b};
  } else if (c.depth > p.max_depth || (c.depth == p.max_depth && pair_before(sink.spheres, a, b, p.a, p.b))) {
    p = {p.count, c.depth, a, b};
  }
  ++p.count;
  if (deepest_only) return true;
  ++sink.found;
  if (sink.written < sink.contacts.size()) {
    c.a = a, c.b = b, c.region_a = regions_[a], c.region_b = regions_[b];
    c.joint_a = joints_[a], c.joint_b = joints_[b];
    sink.contacts[sink.written++] = c;
  }
  return sink.mode != ContactMode::kAny;
}

// Forced inline: the query from scratch keeps one copy of it (as before it was split out).
[[gnu::always_inline]] inline Status SphereCollider::gather(std::span<const Sphere> spheres, float reach_pad) {
  const uint32_t regions = filter_.region_count();
  // Gather by region into 4-float rows (x, y, z, reach), validating without branches (centre
  // in ±FLT_MAX, radius in [0, FLT_MAX]: NaN fails both) and boxing each region.
  const Sphere* in = spheres.data();
  const uint32_t* members = members_.data();
  const float* member_offset = member_offset_.data();
  float* __restrict packed = packed_.data();
  float* __restrict boxes = region_boxes_.data();
  float* __restrict splats = region_splats_.data();
  const F4 margin4 = {-0.0f, -0.0f, -0.0f, reach_pad};  // x + -0 = x for every x
  RowValidity valid;
  for (uint32_t r = 0; r < regions; ++r) {
    F4 lo = splat4(FLT_MAX), hi = splat4(-FLT_MAX);
    for (uint32_t k = region_begin_[r], end = region_end_[r]; k < end; ++k) {
      const F4 v = load4(&in[members[k]].center.x);
      valid.add(v);
      const F4 p = (v + load4(member_offset + 4 * size_t(k))) + margin4;  // reach = (r + o) + pad
      store4(packed + 4 * size_t(k), p);
      const F4 h = max4(splat4(p[3]), F4{});
      lo = min4(lo, v - h);
      hi = max4(hi, v + h);
    }
    const F4 slack = kSlack * max4(abs4(lo), abs4(hi));  // |c| + h per lane, over the region
    lo -= slack;
    hi += slack;
    float* box = boxes + 24 * size_t(r / 4) + r % 4;
    box[0] = lo[0], box[4] = lo[1], box[8] = lo[2], box[12] = hi[0], box[16] = hi[1], box[20] = hi[2];
    float* splat = splats + 24 * size_t(r);
    store4(splat, splat4(lo[0])), store4(splat + 4, splat4(lo[1])), store4(splat + 8, splat4(lo[2]));
    store4(splat + 12, splat4(hi[0])), store4(splat + 16, splat4(hi[1])), store4(splat + 20, splat4(hi[2]));
  }
  if (!valid.ok()) return check_spheres(spheres, "spheres");
  std::memset(soa_ready_.data(), 0, soa_ready_.size());
  return {};
}

template <bool kCollect>
bool SphereCollider::sweep_pairs(Sink& sink) {
  if (broad_phase_ == BroadPhase::kAllowedPairs) {
    for (uint32_t slot = 0; slot < pair_regions_.size(); ++slot)
      if (!sweep<kCollect>(slot, false, sink)) return false;
    return true;
  }
  // Each region's box against the 4-region blocks above it that hold a tested partner: the
  // overlapping partners, in (a, b) order = slot order (a block's partners have consecutive slots).
  const float* splats = region_splats_.data();
  const float* boxes = region_boxes_.data();
  for (const CullTest& t : cull_tests_) {
    const float* a = splats + 24 * size_t(t.a);
    const float* b = boxes + 24 * size_t(t.block);
    const I4 m = (load4(a) <= load4(b + 12)) & (load4(b) <= load4(a + 12)) & (load4(a + 4) <= load4(b + 16)) &
                 (load4(b + 4) <= load4(a + 16)) & (load4(a + 8) <= load4(b + 20)) & (load4(b + 8) <= load4(a + 20));
    for (uint32_t hit = mask4(m) & t.mask; hit != 0; hit &= hit - 1) {
      const uint32_t below = t.mask & ((1u << std::countr_zero(hit)) - 1);
      if (!sweep<kCollect>(t.first_slot + uint32_t(std::popcount(below)), true, sink)) return false;
    }
  }
  return true;
}

Status SphereCollider::set_coherence(float skin) {
  if (!std::isfinite(skin) || skin < 0.0f)
    return Error{"coherence: skin must be finite and >= 0, got " + std::to_string(skin)};
  skin_ = skin;
  forget_coherence();
  const size_t n = regions_.size();
  // Room for the pairs within reach + 2 skin: the contact bound, up to 32 per sphere (a longer
  // list is dropped and the query runs from scratch).
  list_.resize(skin > 0.0f ? std::min<size_t>(contact_bound_, 64 + 32 * n) : 0);
  list_spheres_.resize(skin > 0.0f ? 4 * n : 0);
  return {};
}

SphereCollider::ListCheck SphereCollider::check_list(std::span<const Sphere> spheres, float half_margin) const {
  if (!list_valid_ || half_margin != list_half_margin_) return ListCheck::kBroken;
  if (spheres.empty()) return ListCheck::kSame;
  // One pass: validity as in gather, and per lane the range of the displacements (x, y, z, r).
  const float* in = &spheres.data()->center.x;
  const float* ref = list_spheres_.data();
  RowValidity valid;
  F4 lo = splat4(INFINITY), hi = splat4(-INFINITY);
  for (size_t i = 0, n = spheres.size(); i < n; ++i) {
    const F4 v = load4(in + 4 * i);
    valid.add(v);
    const F4 d = v - load4(ref + 4 * i);
    lo = min4(lo, d);
    hi = max4(hi, d);
  }
  if (!valid.ok()) return ListCheck::kBroken;  // gather reports it
  if (mask4(lo == 0.0f) == 15u && mask4(hi == 0.0f) == 15u) return ListCheck::kSame;
  // Shifted by the midpoint of the centre ranges, every centre moved by at most half the range
  // vector, so a pair's distance changed by at most its length; each reach grew by at most the
  // largest radius growth. The slack covers this frame's rounding at coordinates up to the
  // list's extent plus the largest displacement.
  const F4 w = hi - lo, big = max4(abs4(lo), abs4(hi));
  const float shift = std::max({big[0], big[1], big[2], big[3]});
  const float moved = 0.5f * std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) + std::max(hi[3], 0.0f);
  return moved + kSlack * (list_extent_ + shift) <= 0.999f * skin_ ? ListCheck::kMoved : ListCheck::kBroken;
}

Status SphereCollider::build_list(std::span<const Sphere> spheres, float half_margin) {
  list_valid_ = false;
  list_size_ = 0;
  // Reach widened by the skin and by a slack over the rounding of the build and of the queries
  // that keep the list (coordinates up to the extent).
  F4 big = {};
  for (const Sphere& s : spheres) big = max4(big, abs4(load4(&s.center.x)));
  const float extent = std::max({big[0], big[1], big[2]}) + big[3] + max_abs_offset_ + half_margin;
  const float pad = skin_ + kSlack * (4.0f * extent + skin_);
  if (Status s = gather(spheres, half_margin + pad); !s) return s;
  Sink sink{spheres, {}, ContactMode::kAll};
  if (!sweep_pairs<true>(sink)) return {};  // no room: this query runs from scratch
  ++builds_;
  list_valid_ = true;
  list_half_margin_ = half_margin;
  list_extent_ = extent;
  if (!spheres.empty()) std::memcpy(list_spheres_.data(), spheres.data(), spheres.size_bytes());
  return {};
}

Result<ContactCounts> SphereCollider::collide_self(std::span<const Sphere> spheres, const ContactQuery& query,
                                                   std::span<Contact> contacts,
                                                   std::span<RegionPairContact> summary) {
  if (Status s = check_query(spheres, regions_.size(), query); !s) return Error{s.message()};
  if (grid_ != 0 && query.frames.size() < frame_bound_)
    return Error{"query.frames: " + std::to_string(query.frames.size()) + " given, the direction offsets use " +
                 std::to_string(frame_bound_)};
  const float half_margin = 0.5f * query.margin;
  bool listed = false;
  if (skin_ > 0.0f && broad_phase_ != BroadPhase::kAllPairs) {
    const ListCheck check = check_list(spheres, half_margin);
    if (check != ListCheck::kBroken) {
      if (check == ListCheck::kMoved) ++list_uses_;  // a repeat of the build's frame is no use
      listed = true;
    } else {
      // A list that served no later frame, or found no room, costs more than it saves: the next
      // builds wait 1, 2, 4, then 8 queries (from scratch) until a list serves again.
      const auto back_off = [this] {
        wait_ = backoff_;
        backoff_ = std::min(2 * backoff_, kMaxBackoff);
      };
      if (list_valid_) {
        if (list_uses_ == 0)
          back_off();
        else
          backoff_ = 1;
      }
      list_valid_ = false;
      if (wait_ > 0) {
        --wait_;
      } else {
        if (Status s = build_list(spheres, half_margin); !s) return Error{s.message()};
        list_uses_ = 0;
        listed = list_valid_;
        if (!listed) back_off();
      }
    }
  }
  if (!listed)
    if (Status s = gather(spheres, half_margin); !s) return Error{s.message()};
  if (grid_ != 0 && ++query_stamp_ == 0) {  // wrapped: forget every stamp
    std::fill(frame_stamp_.begin(), frame_stamp_.end(), 0u);
    query_stamp_ = 1;
  }

  Sink sink{spheres, contacts, query.mode, query.frames.data(), half_margin};
  if (listed) {
    // The listed pairs, a superset of this frame's contacts in kAll order, under the sweep's
    // test on the same floats: the sum of each side's r + o + margin / 2 (commutative, so
    // bit-equal) and the squared distance (its sign does not matter).
    const float* offsets = offsets_.data();
    for (uint32_t k = 0; k < list_size_; ++k) {
      const ListedPair& p = list_[k];
      const Sphere& sa = spheres[p.a];
      const Sphere& sb = spheres[p.b];
      const float dx = sb.center.x - sa.center.x, dy = sb.center.y - sa.center.y, dz = sb.center.z - sa.center.z;
      const float sum = ((sa.radius + offsets[p.a]) + half_margin) + ((sb.radius + offsets[p.b]) + half_margin);
      if (!(dx * dx + dy * dy + dz * dz <= sum * sum && sum >= 0.0f)) continue;
      if (grid_ != 0 && !touch_directional(p.a, p.b, sink)) continue;
      if (!record(p.slot, p.a, p.b, sink)) break;
    }
  } else if (broad_phase_ == BroadPhase::kAllPairs) {
    // Reference: every pair of every allowed region pair, straight from the spheres.
    const auto stopped = [&sink] { return sink.mode == ContactMode::kAny && sink.found > 0; };
    for (uint32_t slot = 0; slot < pair_regions_.size() && !stopped(); ++slot) {
      const SlotRange& s = slot_ranges_[slot];
      for (uint32_t i = s.a0; i < s.a1 && !stopped(); ++i)
        for (uint32_t j = s.b0; j < s.b1 && !stopped(); ++j) {
          if (members_[j] == kNoId) continue;
          const uint32_t a = std::min(members_[i], members_[j]), b = std::max(members_[i], members_[j]);
          if (grid_ != 0) {
            if (!touch_directional(a, b, sink)) continue;
          } else {
            const glm::vec3 v = spheres[b].center - spheres[a].center;
            // The sweep's sum: each side's r + o + margin / 2, added (commutative: bit-equal).
            const float sum =
                (spheres[a].radius + offsets_[a] + half_margin) + (spheres[b].radius + offsets_[b] + half_margin);
            if (sum < 0.0f || glm::dot(v, v) > sum * sum) continue;
          }
          record(slot, a, b, sink);  // a kAny stop is seen by stopped()
        }
    }
  } else {
    sweep_pairs<false>(sink);
  }

  // touched_ is in slot order = (region_a, region_b) order.
  const std::span<const uint32_t> touched = std::span(touched_).first(touched_count_);
  ContactCounts counts;
  if (query.mode == ContactMode::kDeepestPerRegionPair) {
    counts.contacts_found = touched_count_;
    for (uint32_t slot : touched) {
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
    counts.contacts = sink.written;
    counts.contacts_found = sink.found;
  }
  counts.region_pairs_found = query.mode == ContactMode::kAny ? 0 : touched_count_;
  for (uint32_t slot : touched) {
    PairState& p = pairs_[slot];
    if (query.mode != ContactMode::kAny && counts.region_pairs < summary.size())
      summary[counts.region_pairs++] = {pair_regions_[slot].a, pair_regions_[slot].b, p.count, p.max_depth, p.a, p.b};
    p.count = 0;
  }
  touched_count_ = 0;
  return counts;
}

Result<ContactCounts> SphereCollider::collide_world(std::span<const Sphere> spheres,
                                                    std::span<const Sphere> world_spheres,
                                                    std::span<const Capsule> world_capsules,
                                                    const ContactQuery& query, std::span<Contact> contacts) const {
  if (Status s = check_query(spheres, regions_.size(), query); !s) return Error{s.message()};
  if (query.mode == ContactMode::kDeepestPerRegionPair)
    return Error{"query.mode: kDeepestPerRegionPair is for self queries only"};
  if (Status s = check_spheres(spheres, "spheres"); !s) return Error{s.message()};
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
  const float pad = margin + kSlack * (std::max({extent.x, extent.y, extent.z}) + margin);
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
