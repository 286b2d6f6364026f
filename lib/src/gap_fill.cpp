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

Result<GapFillStats> close_gaps(const TriangleMesh& /*mesh*/, const RayCaster& caster, const MeshQuery& query,
                                const CoverageSamples& samples, const GapFillOptions& options, SphereSet& set) {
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
  auto covered_share = [&] {
    return n == 0 ? 1.0 : double(std::count_if(gap.begin(), gap.end(), [&](float g) { return g <= options.epsilon; })) / double(n);
  };

  GapFillStats stats;
  stats.coverage_before = covered_share();
  std::vector<char> skip(n, 0);  // samples that cannot get a sphere (open mesh, full region)
  const float diag_hint = std::max(options.epsilon, 1e-6f);
  double coverage = stats.coverage_before;
  while (coverage < options.coverage_target &&
         (options.max_spheres == 0 || set.spheres.size() < options.max_spheres)) {
    // Worst-covered sample first; ties by index, so the order is deterministic.
    size_t worst = n;
    for (size_t i = 0; i < n; ++i)
      if (!skip[i] && gap[i] > options.epsilon && (worst == n || gap[i] > gap[worst])) worst = i;
    if (worst == n) break;
    const uint32_t region = samples.regions[worst];
    if (region_full(region)) {
      for (size_t i = 0; i < n; ++i)
        if (samples.regions[i] == region) skip[i] = 1;
      continue;
    }
    const glm::vec3 p = samples.points[worst], nrm = samples.normals[worst];
    // The opposite wall along the inward normal bounds the ball by half the chord.
    Ray ray{p - nrm * (diag_hint * 1e-3f), -nrm};
    RayHit hit;
    caster.cast(kAnyRegion, std::span(&ray, 1), std::span(&hit, 1), RayBatching::kSingle);
    if (!hit.hit()) {
      skip[worst] = 1;
      ++stats.unfixable;
      continue;
    }
    const float r = medial_radius(query, p, nrm, 0.5f * hit.distance);
    if (!(r > 0.0f)) {
      skip[worst] = 1;
      ++stats.unfixable;
      continue;
    }
    FittedSphere fs;
    fs.sphere = {p - nrm * r, r};
    fs.region = region;
    fs.level = kGapLevel;
    fs.method = FitMethod::kM1;
    fs.first_contact = uint32_t(set.contacts.size());
    // Defining points: p, then covered samples of the same region spread over the ball
    // (every k-th in index order), so a refit from them rebuilds the ball.
    std::vector<uint32_t> inside;
    for (size_t i = 0; i < n; ++i)
      if (i != worst && samples.regions[i] == region && gap_of(samples.points[i], fs.sphere) <= options.epsilon)
        inside.push_back(uint32_t(i));
    set.contacts.push_back(samples.samples[worst]);
    const size_t keep = std::min<size_t>(inside.size(), options.max_contacts > 0 ? options.max_contacts - 1 : 0);
    for (size_t k = 0; k < keep; ++k) set.contacts.push_back(samples.samples[inside[k * inside.size() / keep]]);
    fs.contact_count = uint32_t(set.contacts.size()) - fs.first_contact;
    set.spheres.push_back(fs);
    if (region >= region_count.size()) region_count.resize(region + 1, 0);
    ++region_count[region];
    ++stats.added;
    for (size_t i = 0; i < n; ++i) gap[i] = std::min(gap[i], gap_of(samples.points[i], fs.sphere));
    // The touched sample is covered by construction; guard against float rounding anyway.
    gap[worst] = std::min(gap[worst], 0.0f);
    coverage = covered_share();
  }
  stats.coverage_after = coverage;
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
  while (max_spheres > 0 && total > max_spheres)
    if (!remove_weakest([](size_t) { return true; })) break;
  if (removed == 0) return 0;

  SphereSet kept;
  for (size_t k = 0; k < set.spheres.size(); ++k) {
    if (!alive[k]) continue;
    FittedSphere fs = set.spheres[k];
    const auto points = set.contacts_of(k);
    fs.first_contact = uint32_t(kept.contacts.size());
    kept.contacts.insert(kept.contacts.end(), points.begin(), points.end());
    kept.spheres.push_back(fs);
  }
  set = std::move(kept);
  return removed;
}

}  // namespace spherig
