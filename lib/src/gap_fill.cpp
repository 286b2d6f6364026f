// Gap closing and sphere budgets. The paper (DESIGN.md §1.10, its Figure 23) leaves surface
// between levels and at region ends uncovered and only raises PD against it; here every
// uncovered sample gets a locally maximal inscribed ball touching it — the medial ball of the
// sample, found by growing the ball along the inward normal while it stays inside — which
// covers the surface around the sample while adding little volume outside the body.
#include "spherig/gap_fill.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <glm/geometric.hpp>

#include "spherig/mesh_query.h"
#include "spherig/ray_caster.h"

namespace spherig {
namespace {

float gap_of(const glm::vec3& p, const Sphere& s) { return glm::distance(p, s.center) - s.radius; }

// Radius of the largest ball touching p with centre on p - r·n that stays inside the surface,
// by bisection on r in [0, r_max]: a ball is inside when its centre is at least r from the
// surface (within a relative tolerance, p itself being on the surface).
float medial_radius(const MeshQuery& query, const glm::vec3& p, const glm::vec3& n, float r_max) {
  float lo = 0.0f, hi = r_max;
  if (query.distance(p - n * hi) >= hi * 0.999f) return hi;
  for (int i = 0; i < 24; ++i) {
    const float mid = 0.5f * (lo + hi);
    if (query.distance(p - n * mid) >= mid * 0.999f) lo = mid;
    else hi = mid;
  }
  return lo;
}

}  // namespace

Result<CoverageSamples> coverage_samples(const TriangleMesh& mesh, std::span<const uint32_t> labels,
                                         uint32_t count, uint64_t seed) {
  if (labels.size() != mesh.triangles.size())
    return Error{"coverage samples: " + std::to_string(labels.size()) + " labels for " +
                 std::to_string(mesh.triangles.size()) + " triangles"};
  auto drawn = sample_surface(mesh, count, seed);
  if (!drawn) return drawn.error();
  CoverageSamples out;
  out.samples = std::move(drawn).value();
  out.points.resize(out.samples.size());
  evaluate_samples(mesh.positions, mesh.triangles, out.samples, out.points);
  out.normals.reserve(out.samples.size());
  out.regions.reserve(out.samples.size());
  for (const SurfaceSample& s : out.samples) {
    const glm::uvec3 t = mesh.triangles[s.triangle];
    const glm::vec3 n = glm::cross(mesh.positions[t.y] - mesh.positions[t.x], mesh.positions[t.z] - mesh.positions[t.x]);
    out.normals.push_back(glm::normalize(n));  // sampled triangles have non-zero area
    out.regions.push_back(labels[s.triangle]);
  }
  return out;
}

double sample_coverage(std::span<const glm::vec3> points, std::span<const FittedSphere> spheres, float epsilon) {
  if (points.empty()) return 1.0;
  size_t covered = 0;
  for (const glm::vec3& p : points)
    for (const FittedSphere& s : spheres)
      if (gap_of(p, s.sphere) <= epsilon) { ++covered; break; }
  return double(covered) / double(points.size());
}

Result<GapFillStats> close_gaps(const RayCaster& caster, const MeshQuery& query, const CoverageSamples& samples,
                                const GapFillOptions& options, const SphereSet& spares, SphereSet& set) {
  const size_t n = samples.points.size();
  std::vector<float> gap(n, std::numeric_limits<float>::infinity());
  for (size_t i = 0; i < n; ++i)
    for (const FittedSphere& s : set.spheres) gap[i] = std::min(gap[i], gap_of(samples.points[i], s.sphere));
  std::vector<uint32_t> region_count;
  for (const FittedSphere& s : set.spheres) {
    if (s.region >= region_count.size()) region_count.resize(s.region + 1, 0);
    ++region_count[s.region];
  }
  auto region_full = [&](uint32_t r) {
    const uint32_t budget = r < options.region_budget.size() ? options.region_budget[r] : 0;
    return budget > 0 && r < region_count.size() && region_count[r] >= budget;
  };
  size_t covered = size_t(std::count_if(gap.begin(), gap.end(), [&](float g) { return g <= options.epsilon; }));
  auto share = [&] { return n == 0 ? 1.0 : double(covered) / double(n); };
  auto budget_left = [&] { return options.max_spheres == 0 || set.spheres.size() < options.max_spheres; };
  // A candidate is a medial ball grown from sample `seed`, or spare sphere seed - n.
  struct Candidate {
    Sphere sphere;
    size_t seed;
    uint32_t region;
    uint32_t gain;
  };
  auto covers = [&](const Sphere& s) {
    uint32_t g = 0;
    for (size_t i = 0; i < n; ++i)
      if (gap[i] > options.epsilon && gap_of(samples.points[i], s) <= options.epsilon) ++g;
    return g;
  };

  GapFillStats stats;
  stats.coverage_before = share();
  std::vector<char> tried(n, 0);  // samples that already seeded a candidate
  const float nudge = std::max(options.epsilon, 1e-6f) * 1e-3f;
  bool first_round = true;
  while (share() < options.coverage_target && budget_left()) {
    // Candidates: the spare spheres (first round), and the medial ball of every k-th
    // uncovered sample not tried before.
    std::vector<Candidate> candidates;
    if (first_round)
      for (size_t k = 0; k < spares.spheres.size(); ++k)
        candidates.push_back({spares.spheres[k].sphere, n + k, spares.spheres[k].region,
                              covers(spares.spheres[k].sphere)});
    first_round = false;
    std::vector<size_t> seeds;
    for (size_t i = 0; i < n; ++i)
      if (gap[i] > options.epsilon && !tried[i] && !region_full(samples.regions[i])) seeds.push_back(i);
    if (seeds.empty() && candidates.empty()) break;
    const size_t stride = std::max<size_t>(1, (seeds.size() + options.candidates - 1) / options.candidates);
    for (size_t k = 0; k < seeds.size(); k += stride) {
      const size_t i = seeds[k];
      tried[i] = 1;
      const glm::vec3 p = samples.points[i], nrm = samples.normals[i];
      Ray ray{p - nrm * nudge, -nrm};
      RayHit hit;
      caster.cast(kAnyRegion, std::span(&ray, 1), std::span(&hit, 1), RayBatching::kSingle);
      if (!hit.hit()) {
        ++stats.unfixable;
        continue;
      }
      const float r = medial_radius(query, p, nrm, 0.5f * hit.distance);
      if (!(r > 0.0f)) {
        ++stats.unfixable;
        continue;
      }
      const Sphere s{p - nrm * r, r};
      candidates.push_back({s, i, samples.regions[i], covers(s)});
    }
    // Lazy greedy set cover: gains only shrink as spheres are added, so a candidate whose
    // recomputed gain still tops the stale gains of the others is the best one.
    auto better = [](const Candidate& a, const Candidate& b) {
      return a.gain < b.gain || (a.gain == b.gain && a.seed > b.seed);
    };
    std::make_heap(candidates.begin(), candidates.end(), better);
    bool accepted = false;
    while (!candidates.empty() && share() < options.coverage_target && budget_left()) {
      std::pop_heap(candidates.begin(), candidates.end(), better);
      Candidate c = candidates.back();
      candidates.pop_back();
      if (region_full(c.region)) continue;
      c.gain = covers(c.sphere);
      if (c.gain == 0) continue;
      if (!candidates.empty() && better(c, candidates.front())) {
        candidates.push_back(c);
        std::push_heap(candidates.begin(), candidates.end(), better);
        continue;
      }
      FittedSphere fs;
      if (c.seed >= n) {
        // A spare keeps its own level, arc and defining points.
        const size_t k = c.seed - n;
        fs = spares.spheres[k];
        fs.first_contact = uint32_t(set.contacts.size());
        const auto points = spares.contacts_of(k);
        set.contacts.insert(set.contacts.end(), points.begin(), points.end());
      } else {
        // Defining points: the seed and the covered samples of its region nearest to it. Near
        // the seed the surface is tangent to the ball, so holding them grows the radius only
        // by about (spacing)²/2r, and never past ε.
        fs.sphere = c.sphere;
        fs.region = c.region;
        fs.level = kGapLevel;
        fs.method = FitMethod::kM1;
        fs.first_contact = uint32_t(set.contacts.size());
        std::vector<std::pair<float, uint32_t>> near;
        const glm::vec3 seed_point = samples.points[c.seed];
        for (size_t i = 0; i < n; ++i)
          if (i != c.seed && samples.regions[i] == fs.region && gap_of(samples.points[i], c.sphere) <= options.epsilon)
            near.emplace_back(glm::distance(samples.points[i], seed_point), uint32_t(i));
        const size_t keep = std::min<size_t>(near.size(), options.max_contacts > 0 ? options.max_contacts - 1 : 0);
        std::partial_sort(near.begin(), near.begin() + keep, near.end());
        std::vector<uint32_t> defining{uint32_t(c.seed)};
        for (size_t k = 0; k < keep; ++k) defining.push_back(near[k].second);
        for (uint32_t i : defining) {
          set.contacts.push_back(samples.samples[i]);
          fs.sphere.radius = std::max(fs.sphere.radius, glm::distance(fs.sphere.center, samples.points[i]));
        }
        fs.contact_count = uint32_t(defining.size());
      }
      set.spheres.push_back(fs);
      if (fs.region >= region_count.size()) region_count.resize(fs.region + 1, 0);
      ++region_count[fs.region];
      ++stats.added;
      accepted = true;
      for (size_t i = 0; i < n; ++i) {
        const bool was = gap[i] <= options.epsilon;
        gap[i] = std::min(gap[i], gap_of(samples.points[i], fs.sphere));
        if (!was && gap[i] <= options.epsilon) ++covered;
      }
    }
    if (!accepted && seeds.size() <= options.candidates) break;
  }
  stats.coverage_after = share();
  return stats;
}

uint32_t enforce_budget(const CoverageSamples& samples, float epsilon, uint32_t max_spheres,
                        std::span<const uint32_t> region_budget, SphereSet& set) {
  const size_t n = samples.points.size();
  std::vector<char> alive(set.spheres.size(), 1);
  std::vector<uint32_t> cover_count(n, 0);
  std::vector<std::vector<uint32_t>> covers(set.spheres.size());
  for (size_t k = 0; k < set.spheres.size(); ++k)
    for (size_t i = 0; i < n; ++i)
      if (gap_of(samples.points[i], set.spheres[k].sphere) <= epsilon) {
        covers[k].push_back(uint32_t(i));
        ++cover_count[i];
      }
  auto sole_cover = [&](size_t k) {
    return std::count_if(covers[k].begin(), covers[k].end(), [&](uint32_t i) { return cover_count[i] == 1; });
  };
  std::vector<uint32_t> per_region;
  for (const FittedSphere& s : set.spheres) {
    if (s.region >= per_region.size()) per_region.resize(s.region + 1, 0);
    ++per_region[s.region];
  }
  size_t total = set.spheres.size();
  uint32_t removed = 0;
  auto remove_weakest = [&](auto eligible) {
    size_t best = set.spheres.size();
    long best_score = 0;
    for (size_t k = set.spheres.size(); k-- > 0;) {
      if (!alive[k] || !eligible(k)) continue;
      const long score = sole_cover(k);
      if (best == set.spheres.size() || score < best_score) { best = k; best_score = score; }
    }
    if (best == set.spheres.size()) return false;
    alive[best] = 0;
    for (uint32_t i : covers[best]) --cover_count[i];
    --per_region[set.spheres[best].region];
    --total;
    ++removed;
    return true;
  };
  for (uint32_t r = 0; r < per_region.size(); ++r) {
    const uint32_t budget = r < region_budget.size() ? region_budget[r] : 0;
    while (budget > 0 && per_region[r] > budget)
      if (!remove_weakest([&](size_t k) { return set.spheres[k].region == r; })) break;
  }
  // The total budget never takes a region's last sphere (a body part without spheres would never
  // collide); validate_body_fit refuses totals below the number of regions.
  while (max_spheres > 0 && total > max_spheres)
    if (!remove_weakest([&](size_t k) { return per_region[set.spheres[k].region] > 1; })) break;
  if (removed == 0) return 0;

  std::vector<uint32_t> kept;
  for (uint32_t k = 0; k < set.spheres.size(); ++k)
    if (alive[k]) kept.push_back(k);
  set = set.select(kept);
  return removed;
}

}  // namespace spherig
