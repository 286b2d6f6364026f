// Collision filter: hop distances by breadth-first search on the region tree, then the
// explicit lists, packed into a bit matrix (DESIGN.md §2, self-collision).
#include "spherig/collision_filter.h"

#include <string_view>

namespace spherig {
namespace {

std::string pair_text(const RegionPair& p) { return std::to_string(p.a) + ":" + std::to_string(p.b); }

Status check_list(std::span<const RegionPair> list, const char* what, uint32_t regions) {
  for (size_t i = 0; i < list.size(); ++i) {
    if (list[i].a >= regions || list[i].b >= regions)
      return Error{std::string(what) + "[" + std::to_string(i) + "] (" + pair_text(list[i]) +
                   "): region out of range (" + std::to_string(regions) + " regions)"};
  }
  return {};
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

int64_t find_name(std::span<const std::string> names, std::string_view name) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return int64_t(i);
  return -1;
}

}  // namespace

Result<CollisionFilter> CollisionFilter::create(std::span<const int32_t> region_parents,
                                                const CollisionFilterSettings& settings) {
  const uint32_t n = uint32_t(region_parents.size());
  for (uint32_t r = 0; r < n; ++r) {
    const int32_t p = region_parents[r];
    if (p < -1 || p >= int32_t(n) || p == int32_t(r))
      return Error{"region_parents[" + std::to_string(r) + "]: parent " + std::to_string(p) +
                   " is not -1 or another region in [0, " + std::to_string(n) + ")"};
  }
  for (uint32_t r = 0; r < n; ++r) {  // a walk to the root longer than n regions is a cycle
    uint32_t steps = 0;
    for (int32_t a = region_parents[r]; a >= 0; a = region_parents[a]) {
      if (++steps > n) return Error{"region_parents: cycle through region " + std::to_string(r)};
    }
  }
  if (Status s = check_list(settings.include, "include", n); !s) return Error{s.message()};
  if (Status s = check_list(settings.exclude, "exclude", n); !s) return Error{s.message()};
  for (size_t i = 0; i < settings.include.size(); ++i) {
    const RegionPair& p = settings.include[i];
    if (p.a == p.b)
      return Error{"include[" + std::to_string(i) + "] (" + pair_text(p) +
                   "): a region paired with itself (its spheres overlap by construction)"};
    for (size_t k = 0; k < settings.exclude.size(); ++k) {
      const RegionPair& q = settings.exclude[k];
      if ((q.a == p.a && q.b == p.b) || (q.a == p.b && q.b == p.a))
        return Error{"include[" + std::to_string(i) + "] (" + pair_text(p) + ") is also exclude[" +
                     std::to_string(k) + "]"};
    }
  }

  std::vector<std::vector<uint32_t>> neighbours(n);
  for (uint32_t r = 0; r < n; ++r) {
    if (region_parents[r] < 0) continue;
    neighbours[r].push_back(uint32_t(region_parents[r]));
    neighbours[uint32_t(region_parents[r])].push_back(r);
  }
  CollisionFilter f;
  f.regions_ = n;
  f.bits_.assign((size_t(n) * n + 63) / 64, 0);
  const auto set = [&f](uint32_t a, uint32_t b, bool on) {
    for (const size_t bit : {size_t(a) * f.regions_ + b, size_t(b) * f.regions_ + a}) {
      if (on) f.bits_[bit >> 6] |= uint64_t(1) << (bit & 63);
      else f.bits_[bit >> 6] &= ~(uint64_t(1) << (bit & 63));
    }
  };
  std::vector<uint32_t> hops(n), queue;
  constexpr uint32_t kFar = UINT32_MAX;
  for (uint32_t a = 0; a < n; ++a) {
    hops.assign(n, kFar);
    queue.assign(1, a);
    hops[a] = 0;
    for (size_t q = 0; q < queue.size(); ++q) {
      const uint32_t r = queue[q];
      if (hops[r] >= settings.hops) continue;  // no need to look further than the hop rule
      for (uint32_t s : neighbours[r]) {
        if (hops[s] != kFar) continue;
        hops[s] = hops[r] + 1;
        queue.push_back(s);
      }
    }
    for (uint32_t b = a + 1; b < n; ++b) set(a, b, hops[b] > settings.hops);
  }
  for (const RegionPair& p : settings.include) set(p.a, p.b, true);
  for (const RegionPair& p : settings.exclude) set(p.a, p.b, false);
  return f;
}

std::vector<RegionPair> CollisionFilter::allowed_pairs() const {
  std::vector<RegionPair> out;
  for (uint32_t a = 0; a < regions_; ++a)
    for (uint32_t b = a + 1; b < regions_; ++b)
      if (allows(a, b)) out.push_back({a, b});
  return out;
}

Result<std::vector<RegionPair>> parse_region_pairs(std::span<const std::string> pairs,
                                                   std::span<const std::string> names) {
  std::vector<RegionPair> out;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const std::string_view s = pairs[i];
    const std::string where = "pair " + std::to_string(i) + " \"" + pairs[i] + "\"";
    int64_t found_a = -1, found_b = -1;
    size_t splits = 0, colons = 0;
    std::string_view unknown;
    for (size_t c = s.find(':'); c != std::string_view::npos; c = s.find(':', c + 1)) {
      ++colons;
      const std::string_view left = trim(s.substr(0, c)), right = trim(s.substr(c + 1));
      const int64_t a = find_name(names, left), b = find_name(names, right);
      if (a >= 0 && b >= 0) {
        ++splits;
        found_a = a;
        found_b = b;
      } else if (unknown.empty()) {
        unknown = a < 0 ? left : right;
      }
    }
    if (colons == 0) return Error{where + ": expected \"region_a:region_b\""};
    if (splits > 1) return Error{where + ": ambiguous, more than one ':' splits it into two known region names"};
    if (splits == 0) return Error{where + ": unknown region name \"" + std::string(unknown) + "\""};
    out.push_back({uint32_t(found_a), uint32_t(found_b)});
  }
  return out;
}

}  // namespace spherig
