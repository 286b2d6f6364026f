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
#include <tuple>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "spherig/mesh_query.h"
#include "spherig/outside_shell.h"
#include "spherig/ray_caster.h"
#include "spherig/sphere_trim.h"
#include "sample_grid.h"

namespace spherig {
namespace {

// Edge, in-plane normal to it and face normal of triangle t at `positions` (identity when it
// has collapsed): the frame a tangent-rule sphere's offset turns with (sphere_binding.h).
glm::dmat3 triangle_frame(const std::vector<glm::vec3>& positions, const glm::uvec3& t) {
  const glm::dvec3 a(positions[t.x]), e = glm::dvec3(positions[t.y]) - a, f = glm::dvec3(positions[t.z]) - a;
  const glm::dvec3 n = glm::cross(e, f);
  if (!(glm::dot(e, e) > 0.0) || !(glm::dot(n, n) > 0.0)) return glm::dmat3(1.0);
  const glm::dvec3 x = glm::normalize(e), z = glm::normalize(n);
  return glm::dmat3(x, glm::cross(z, x), z);
}

// The centre of a sphere grown from `touched` on `bind` once it follows the touched triangle
// to `posed` (same triangles): c + (p' - p) + (F' - F) F^T (c - p), which is F' F^T (c - p) + p'
// and exactly c when nothing moved.
glm::vec3 posed_centre(const TriangleMesh& bind, const TriangleMesh& posed, const SurfaceSample& touched,
                       const glm::vec3& centre) {
  const glm::uvec3 t = bind.triangles[touched.triangle];
  const glm::dvec3 p(sample_point(bind, touched)), q(sample_point(posed, touched));
  const glm::dmat3 from = triangle_frame(bind.positions, t), to = triangle_frame(posed.positions, t);
  const glm::dvec3 local = glm::transpose(from) * (glm::dvec3(centre) - p);
  return glm::vec3(glm::dvec3(centre) + (q - p) + (to - from) * local);
}

// True if posed_overhang_bound(s) <= cap on every posed copy; a bounded distance search says
// "too near" without the exact distance, and only a centre far enough in needs the inside test.
bool posed_within(const TriangleMesh& bind, std::span<const MeshQuery> posed, const SurfaceSample& touched,
                  const Sphere& s, float cap) {
  for (const MeshQuery& q : posed) {
    const glm::vec3 c = posed_centre(bind, q.mesh(), touched, s.center);
    if (s.radius > cap) {
      const float need = s.radius - cap;
      if (q.distance(c, need) < need || !q.inside(c)) return false;
    } else if (!q.inside(c) && s.radius + q.distance(c) > cap) {
      return false;
    }
  }
  return true;
}

// The largest r' <= r (bisection) whose ball tangent at the seed (centre p - n r') keeps
// posed_within cap; 0 when even the smallest does not.
float posed_radius(const TriangleMesh& bind, std::span<const MeshQuery> posed, const SurfaceSample& touched,
                   const glm::vec3& p, const glm::vec3& n, float r, float cap) {
  auto fits = [&](float x) { return posed_within(bind, posed, touched, Sphere{p - n * x, x}, cap); };
  if (fits(r)) return r;
  float lo = 0.0f, hi = r;
  for (int i = 0; i < 12; ++i) {
    const float mid = 0.5f * (lo + hi);
    if (fits(mid)) lo = mid;
    else hi = mid;
  }
  return lo;
}

// Radius of the largest ball touching p with centre on p - r·n that stays inside the surface,
// by bisection on r in [0, r_max]: a ball is inside when its centre is at least r from the
// surface (within a relative tolerance, p itself being on the surface).
float medial_radius(const MeshQuery& query, const glm::vec3& p, const glm::vec3& n, float r_max) {
  // Only whether the surface is nearer than the threshold matters: bounded searches. The
  // triangle that came too near a larger ball mostly does so for the next one too, and then
  // the search (which would find it or a nearer one) is not needed.
  uint32_t intruder = MeshQuery::kNoTriangle;
  auto clear = [&](float r) {
    const glm::vec3 c = p - n * r;
    const float bound = r * 0.999f;
    if (intruder != MeshQuery::kNoTriangle && query.triangle_distance(c, intruder) < bound) return false;
    const MeshQuery::Nearest nearest = query.nearest(c, bound);
    if (nearest.distance < bound) intruder = nearest.triangle;
    return nearest.distance >= bound;
  };
  float lo = 0.0f, hi = r_max;
  if (clear(hi)) return hi;
  for (int i = 0; i < 24; ++i) {
    const float mid = 0.5f * (lo + hi);
    if (clear(mid)) lo = mid;
    else hi = mid;
  }
  return lo;
}

// posed_overhang_bound's largest value over the posed copies (-inf for none).
float worst_posed_overhang(const TriangleMesh& bind, std::span<const MeshQuery> posed, const SurfaceSample& touched,
                           const Sphere& s) {
  float worst = -std::numeric_limits<float>::infinity();
  for (const MeshQuery& q : posed) worst = std::max(worst, posed_overhang_bound(bind, touched, s, q));
  return worst;
}

}  // namespace

float posed_overhang_bound(const TriangleMesh& bind_mesh, const SurfaceSample& touched, const Sphere& s,
                           const MeshQuery& posed) {
  return overhang_bound(posed, Sphere{posed_centre(bind_mesh, posed.mesh(), touched, s.center), s.radius});
}

Status check_samples_on(const CoverageSamples& samples, const TriangleMesh& mesh, const char* who) {
  for (const SurfaceSample& s : samples.samples)
    if (s.triangle >= mesh.triangles.size())
      return Error{std::string(who) + ": sample on triangle " + std::to_string(s.triangle) + " of a mesh with " +
                   std::to_string(mesh.triangles.size())};
  return {};
}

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
                                const GapFillOptions& options, const SphereSet& spares, SphereSet& set,
                                MedialCache* cache) {
  const size_t n = samples.points.size();
  const SampleGrid grid(samples.points, 4.0f * std::max(options.epsilon, 1e-6f));
  // Only whether a gap is within epsilon matters: samples no sphere reaches stay at infinity.
  std::vector<float> gap(n, std::numeric_limits<float>::infinity());
  for (const FittedSphere& s : set.spheres)
    grid.visit(s.sphere.center, kReachPad * (s.sphere.radius + options.epsilon),
               [&](uint32_t i, const glm::vec3& p) { gap[i] = std::min(gap[i], gap_of(p, s.sphere)); });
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
  // A candidate is a medial ball grown from sample `seed` (inflated by options.inflation[variant]),
  // or spare sphere seed - n. Its score is the samples it would newly cover minus the price of
  // the volume it puts outside the body, which does not change as spheres are added: scores
  // only fall, as lazy greedy needs.
  struct Candidate {
    Sphere sphere;
    size_t seed;
    uint32_t variant;
    uint32_t region;
    uint32_t gain;
    float cost;
    float score() const { return float(gain) - cost; }
  };
  // The samples uncovered at the start of a round (rebuilt each round; gaps only shrink).
  auto uncovered = [&](uint32_t i) { return gap[i] > options.epsilon; };
  SampleGrid open = grid.subset(uncovered);
  auto covers = [&](const Sphere& s) {
    uint32_t g = 0;
    open.visit(s.center, s.radius + options.epsilon, [&](uint32_t i, const glm::vec3& p) {
      if (uncovered(i) && gap_of(p, s) <= options.epsilon) ++g;
    });
    return g;
  };
  // The volume outside the body, per sample: where the sphere crosses the surface, its depth
  // above a sample inside it; summed, times the area per sample, that is the volume of its caps.
  // make appends the candidates of one centre and several radii (variants first_variant, ...),
  // all scored in one visit: the distance to a sample, the float gap_of starts from, is taken
  // once, and samples outside a ball add nothing to its depth. The costs do not depend on the
  // covering (`costs`: NaN until known); once known, only the open samples are visited.
  std::vector<uint32_t> gains;
  std::vector<double> depths;
  auto make = [&](std::vector<Candidate>& out, const glm::vec3& centre, std::span<const float> radii, size_t seed,
                  uint32_t first_variant, uint32_t region, std::span<float> costs) {
    if (radii.empty()) return;
    gains.assign(radii.size(), 0);
    const float reach = *std::max_element(radii.begin(), radii.end()) + options.epsilon;
    if (std::none_of(costs.begin(), costs.end(), [](float c) { return std::isnan(c); })) {
      open.visit(centre, reach, [&](uint32_t, const glm::vec3& p) {
        const float distance = glm::distance(p, centre);
        for (size_t v = 0; v < radii.size(); ++v)
          if (distance - radii[v] <= options.epsilon) ++gains[v];
      });
    } else {
      depths.assign(radii.size(), 0.0);
      grid.visit(centre, reach, [&](uint32_t i, const glm::vec3& p) {
        const float distance = glm::distance(p, centre);
        const bool is_open = uncovered(i);
        for (size_t v = 0; v < radii.size(); ++v) {
          const float d = distance - radii[v];
          if (is_open && d <= options.epsilon) ++gains[v];
          depths[v] += std::max(0.0f, -d);
        }
      });
      for (size_t v = 0; v < radii.size(); ++v)
        costs[v] = options.outside_price > 0.0f ? float(depths[v] * options.outside_price) : 0.0f;
    }
    for (size_t v = 0; v < radii.size(); ++v)
      out.push_back(Candidate{{centre, radii[v]}, seed, first_variant + uint32_t(v), region, gains[v], costs[v]});
  };
  std::vector<float> radii;

  GapFillStats stats;
  stats.coverage_before = share();
  std::vector<char> tried(n, 0);  // samples that already seeded a candidate
  // The medial ball of a sample and the candidates' costs depend on nothing that changes
  // between calls.
  MedialCache own;
  const uint32_t variants = uint32_t(options.inflation.size());
  std::vector<float>& medial = (cache ? *cache : own).radius;
  std::vector<float>& cost = (cache ? *cache : own).cost;
  std::vector<float>& posed_bound = (cache ? *cache : own).posed;
  if (medial.size() != n) medial.assign(n, std::numeric_limits<float>::quiet_NaN());
  if (!options.posed.empty() && posed_bound.size() != n) posed_bound.assign(n, 0.0f);
  if (cost.size() != n * variants + spares.spheres.size())
    cost.assign(n * variants + spares.spheres.size(), std::numeric_limits<float>::quiet_NaN());
  const float nudge = std::max(options.epsilon, 1e-6f) * 1e-3f;
  bool first_round = true;
  while (share() < options.coverage_target && budget_left()) {
    // Candidates: the spare spheres (first round), and the medial ball of every k-th
    // uncovered sample not tried before.
    std::vector<Candidate> candidates;
    if (!first_round) open = grid.subset(uncovered);
    if (first_round)
      for (size_t k = 0; k < spares.spheres.size(); ++k)
        make(candidates, spares.spheres[k].sphere.center, std::span(&spares.spheres[k].sphere.radius, 1), n + k, 0,
             spares.spheres[k].region, std::span(cost).subspan(n * variants + k, 1));
    first_round = false;
    std::vector<size_t> seeds;
    for (size_t i = 0; i < n; ++i)
      if (gap[i] > options.epsilon && !tried[i] && !region_full(samples.regions[i])) seeds.push_back(i);
    if (seeds.empty() && candidates.empty()) break;
    const size_t stride = std::max<size_t>(1, (seeds.size() + options.candidates - 1) / options.candidates);
    const float widest = options.inflation.empty() ? 0.0f : *std::max_element(options.inflation.begin(), options.inflation.end());
    for (size_t k = 0; k < seeds.size(); k += stride) {
      size_t i = seeds[k];
      tried[i] = 1;
      for (uint32_t shift = 0; shift <= options.shifts; ++shift) {
        const glm::vec3 p = samples.points[i], nrm = samples.normals[i];
        float r = medial[i];
        if (std::isnan(r)) {
          Ray ray{p - nrm * nudge, -nrm};
          RayHit hit;
          caster.cast(kAnyRegion, std::span(&ray, 1), std::span(&hit, 1), RayBatching::kSingle);
          r = medial[i] = hit.hit() ? medial_radius(query, p, nrm, 0.5f * hit.distance) : 0.0f;
          if (!options.posed.empty() && r > 0.0f) {
            const SurfaceSample& touched = samples.samples[i];
            r = medial[i] = posed_radius(query.mesh(), options.posed, touched, p, nrm, r, options.max_posed_overhang);
            posed_bound[i] = worst_posed_overhang(query.mesh(), options.posed, touched, Sphere{p - nrm * r, r});
          }
        }
        if (!(r > 0.0f)) {
          stats.unfixable += shift == 0 ? 1 : 0;
          break;
        }
        radii.clear();
        for (uint32_t v = 0; v < variants; ++v) radii.push_back(r + options.inflation[v]);
        if (options.posed.empty()) {
          make(candidates, p - nrm * r, radii, i, shift * variants, samples.regions[i],
               std::span(cost).subspan(i * variants, variants));
        } else {
          // An inflation moves no centre: it adds itself to the posed bound.
          for (uint32_t v = 0; v < variants; ++v)
            if (posed_bound[i] + options.inflation[v] <= options.max_posed_overhang)
              make(candidates, p - nrm * r, std::span(&radii[v], 1), i, shift * variants + v, samples.regions[i],
                   std::span(cost).subspan(i * variants + v, 1));
        }
        if (shift == options.shifts) break;
        // Shift the seed to the middle of the uncovered patch around it (the sample nearest
        // the patch's centroid), where the ball covers more of the patch.
        const float reach = std::min(r, std::sqrt(2.0f * r * (options.epsilon + widest)));
        glm::dvec3 sum(0.0);
        uint32_t count = 0;
        auto in_patch = [&](uint32_t j) {
          return gap[j] > options.epsilon && samples.regions[j] == samples.regions[i] &&
                 glm::dot(samples.normals[j], nrm) > 0.7f && glm::distance(samples.points[j], p) <= reach;
        };
        open.visit(p, reach, [&](uint32_t j) {
          if (in_patch(j)) { sum += glm::dvec3(samples.points[j]); ++count; }
        });
        if (count < 2) break;
        const glm::vec3 middle(sum / double(count));
        size_t best = i;
        float best_d = glm::distance(p, middle);
        open.visit(p, reach, [&](uint32_t j) {
          const float d = glm::distance(samples.points[j], middle);
          if (in_patch(j) && (d < best_d || (d == best_d && j < best))) { best = j; best_d = d; }
        });
        if (best == i) break;
        i = best;
      }
    }
    // Lazy greedy set cover: gains only shrink as spheres are added, so a candidate whose
    // recomputed gain still tops the stale gains of the others is the best one.
    auto better = [](const Candidate& a, const Candidate& b) {
      const float sa = a.score(), sb = b.score();
      return sa < sb || (sa == sb && (a.seed > b.seed || (a.seed == b.seed && a.variant > b.variant)));
    };
    std::make_heap(candidates.begin(), candidates.end(), better);
    bool accepted = false;
    while (!candidates.empty() && share() < options.coverage_target && budget_left()) {
      std::pop_heap(candidates.begin(), candidates.end(), better);
      Candidate c = candidates.back();
      candidates.pop_back();
      if (region_full(c.region)) continue;
      c.gain = covers(c.sphere);
      if (c.gain == 0 || !(c.score() > 0.0f)) continue;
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
        grid.visit(c.sphere.center, c.sphere.radius + options.epsilon, [&](uint32_t i) {
          if (i != c.seed && samples.regions[i] == fs.region && gap_of(samples.points[i], c.sphere) <= options.epsilon)
            near.emplace_back(glm::distance(samples.points[i], seed_point), i);
        });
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
      grid.visit(fs.sphere.center, fs.sphere.radius + options.epsilon, [&](uint32_t i, const glm::vec3& p) {
        const bool was = gap[i] <= options.epsilon;
        gap[i] = std::min(gap[i], gap_of(p, fs.sphere));
        if (!was && gap[i] <= options.epsilon) ++covered;
      });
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
  const SampleGrid grid(samples.points, 4.0f * std::max(epsilon, 1e-6f));
  for (size_t k = 0; k < set.spheres.size(); ++k) {
    const Sphere& s = set.spheres[k].sphere;
    grid.visit(s.center, kReachPad * (s.radius + epsilon), [&](uint32_t i, const glm::vec3& p) {
      if (gap_of(p, s) <= epsilon) {
        covers[k].push_back(i);
        ++cover_count[i];
      }
    });
  }
  // Samples that each sphere alone covers, kept up to date on removals: a removal leaves a
  // sample it covered to the one sphere left covering it, if one is (found by the sample's
  // list of covering spheres).
  std::vector<long> sole(set.spheres.size(), 0);
  for (size_t k = 0; k < set.spheres.size(); ++k)
    for (uint32_t i : covers[k]) sole[k] += cover_count[i] == 1 ? 1 : 0;
  std::vector<uint32_t> first_cover(n + 1, 0), covered_by;
  for (const auto& c : covers)
    for (uint32_t i : c) ++first_cover[i + 1];
  for (size_t i = 0; i < n; ++i) first_cover[i + 1] += first_cover[i];
  covered_by.resize(first_cover[n]);
  {
    std::vector<uint32_t> next(first_cover.begin(), first_cover.end() - 1);
    for (uint32_t k = 0; k < covers.size(); ++k)
      for (uint32_t i : covers[k]) covered_by[next[i]++] = k;
  }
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
      const long score = sole[k];
      if (best == set.spheres.size() || score < best_score) { best = k; best_score = score; }
    }
    if (best == set.spheres.size()) return false;
    alive[best] = 0;
    for (uint32_t i : covers[best])
      if (--cover_count[i] == 1)
        for (uint32_t c = first_cover[i]; c < first_cover[i + 1]; ++c)
          if (alive[covered_by[c]]) ++sole[covered_by[c]];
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

uint32_t tighten_radii(const TriangleMesh& mesh, const CoverageSamples& samples, float epsilon, float keep,
                       SphereSet& set) {
  const size_t n = samples.points.size();
  std::vector<uint32_t> cover_count(n, 0);
  const SampleGrid grid(samples.points, 4.0f * std::max(epsilon, 1e-6f));
  for (const FittedSphere& fs : set.spheres)
    grid.visit(fs.sphere.center, fs.sphere.radius + epsilon, [&](uint32_t i) {
      if (gap_of(samples.points[i], fs.sphere) <= epsilon) ++cover_count[i];
    });
  uint32_t shrunk = 0;
  for (size_t k = 0; k < set.spheres.size(); ++k) {
    Sphere& s = set.spheres[k].sphere;
    // The radius must keep every defining point inside and every sample that only this
    // sphere covers within `keep`.
    float need = 0.0f;
    for (const SurfaceSample& c : set.contacts_of(k)) {
      need = std::max(need, glm::distance(s.center, sample_point(mesh, c)));
    }
    grid.visit(s.center, s.radius + epsilon, [&](uint32_t i) {
      if (cover_count[i] == 1 && gap_of(samples.points[i], s) <= epsilon)
        need = std::max(need, glm::distance(s.center, samples.points[i]) - keep);
    });
    if (!(need < s.radius)) continue;
    const Sphere before = s;
    s.radius = need;
    grid.visit(before.center, before.radius + epsilon, [&](uint32_t i) {
      if (gap_of(samples.points[i], before) <= epsilon && gap_of(samples.points[i], s) > epsilon) --cover_count[i];
    });
    ++shrunk;
  }
  return shrunk;
}

Result<PolishStats> polish_spheres(const MeshQuery& query, const CoverageSamples& samples,
                                   const PolishOptions& options, SphereSet& set, const OutsideShell* shell_in) {
  const TriangleMesh& mesh = query.mesh();
  if (Status ok = check_samples_on(samples, mesh, "polish"); !ok) return Error{ok.message()};
  const size_t n = samples.points.size();
  PolishStats stats;
  if (n == 0 || set.spheres.empty()) return stats;
  const float eps = options.epsilon, h = std::max(options.max_overhang, 1e-6f);
  const SampleGrid grid(samples.points, 4.0f * std::max(eps, 1e-6f));

  const OutsideShell built = shell_in ? OutsideShell{} : outside_shell(samples, h, options.seed);
  const OutsideShell& outside = shell_in ? *shell_in : built;
  const std::vector<glm::vec3>& shell = outside.points;
  const std::vector<float>& weight = outside.weights;
  const SampleGrid shell_grid(shell, 4.0f * std::max(eps, 1e-6f));

  std::vector<uint32_t> cover(n, 0), inside(shell.size(), 0);
  for (const FittedSphere& fs : set.spheres) {
    grid.visit(fs.sphere.center, fs.sphere.radius + eps, [&](uint32_t i, const glm::vec3& p) {
      if (gap_of(p, fs.sphere) <= eps) ++cover[i];
    });
    shell_grid.visit(fs.sphere.center, fs.sphere.radius, [&](uint32_t q, const glm::vec3& p) {
      if (gap_of(p, fs.sphere) < 0.0f) ++inside[q];
    });
  }
  auto totals = [&] {
    double volume = 0.0;
    for (size_t q = 0; q < shell.size(); ++q) volume += inside[q] > 0 ? weight[q] : 0.0f;
    return std::pair(double(std::count_if(cover.begin(), cover.end(), [](uint32_t c) { return c > 0; })) / double(n),
                     volume);
  };
  std::tie(stats.coverage_before, stats.outside_before) = totals();

  std::vector<glm::vec3> defining;
  // A point that may change a move's score (below), with what the unmoved sphere does to it.
  struct Scored {
    glm::vec3 p;
    float weight;  // shell volume; unused for samples
    int was;       // inside the unmoved sphere (samples: within eps)
  };
  std::vector<Scored> near_samples, near_shell;
  std::vector<char> was_moved(set.spheres.size(), 0);
  // Overhang bounds from the spheres on entry: later sweeps may not loosen them.
  std::vector<float> limits(set.spheres.size()), posed_limits(set.spheres.size(), 0.0f);
  auto posed_priced = [&](size_t k) {
    return !options.posed.empty() && set.spheres[k].level == kGapLevel && set.spheres[k].contact_count > 0;
  };
  for (size_t k = 0; k < set.spheres.size(); ++k) {
    const Sphere& s = set.spheres[k].sphere;
    limits[k] = std::max(options.max_overhang, s.radius - query.distance(s.center));
    if (!posed_priced(k)) continue;
    posed_limits[k] = std::max(options.max_posed_overhang,
                               worst_posed_overhang(mesh, options.posed, set.contacts_of(k)[0], s));
  }
  // Each sweep visits every sphere once; a later sphere's moves change which samples an
  // earlier one alone covers, so another sweep finds moves the first could not.
  for (uint32_t sweep = 0; sweep < options.sweeps; ++sweep) {
    for (size_t k = 0; k < set.spheres.size(); ++k) {
      Sphere& s = set.spheres[k].sphere;
      if (!query.inside(s.center)) continue;
      defining.clear();
      for (const SurfaceSample& c : set.contacts_of(k)) defining.push_back(sample_point(mesh, c));
      float depth = query.distance(s.center);
      const float limit = limits[k];
      // Only the points whose count this sphere decides can change a move's score: samples that
      // it alone covers or that nothing covers, shell points that it alone holds or nothing
      // holds. They are gathered once per step size and taken move, within the reach of every
      // move of the step and in the grid's order, so each move's sums add the same non-zero
      // terms in the same order as visiting the grid for that move alone would.
      auto gather = [&](float reach) {
        near_samples.clear();
        near_shell.clear();
        // A count above 1 is never this sphere's alone (was is 0 or 1): no distance needed.
        grid.visit(s.center, reach + eps, [&](uint32_t i, const glm::vec3& p) {
          if (cover[i] > 1) return;
          const int was = gap_of(p, s) <= eps;
          if (cover[i] == uint32_t(was)) near_samples.push_back({p, 0.0f, was});
        });
        shell_grid.visit(s.center, reach, [&](uint32_t q, const glm::vec3& p) {
          if (inside[q] > 1) return;
          const int was = gap_of(p, s) < 0.0f;
          if (inside[q] == uint32_t(was)) near_shell.push_back({p, weight[q], was});
        });
      };
      // Score of replacing s by each of the moves (below): samples only this sphere covers minus
      // the price of the shell volume only it holds. All moves in one pass over the points, each
      // move's terms added in the order scoring it alone would add them; the moves sharing a
      // centre (7 centres) share its distance, gap_of's first term.
      constexpr int kMoves = 20;
      auto centre_of = [](int move) { return move < 18 ? move / 6 * 2 + move % 2 : 6; };
      auto score_moves = [&](const Sphere (&ts)[kMoves], double (&gain)[kMoves]) {
        glm::vec3 centres[7];
        for (int move = 0; move < kMoves; ++move) centres[centre_of(move)] = ts[move].center;
        int64_t covered[kMoves] = {};
        double volume[kMoves] = {};
        float distance[7];
        for (const Scored& e : near_samples) {
          for (int c = 0; c < 7; ++c) distance[c] = glm::distance(e.p, centres[c]);
          for (int move = 0; move < kMoves; ++move)
            covered[move] += int(distance[centre_of(move)] - ts[move].radius <= eps) - e.was;
        }
        for (const Scored& e : near_shell) {
          for (int c = 0; c < 7; ++c) distance[c] = glm::distance(e.p, centres[c]);
          for (int move = 0; move < kMoves; ++move) {
            const int d = int(distance[centre_of(move)] - ts[move].radius < 0.0f) - e.was;
            if (d != 0) volume[move] += double(d) * e.weight;
          }
        }
        for (int move = 0; move < kMoves; ++move)
          gain[move] = double(covered[move]) - double(options.outside_price) * volume[move];
      };
      auto allowed = [&](const Sphere& t, float& t_depth) {
        if (glm::distance(t.center, s.center) >= depth) return false;
        size_t held = 0;
        for (const glm::vec3& p : defining) held += glm::distance(t.center, p) <= t.radius ? 1 : 0;
        if (held == 0 && !defining.empty()) return false;
        t_depth = query.distance(t.center);
        if (!(t.radius - t_depth <= limit)) return false;
        return !posed_priced(k) || (glm::distance(t.center, defining[0]) <= t.radius &&
                                    posed_within(mesh, options.posed, set.contacts_of(k)[0], t, posed_limits[k]));
      };
      bool moved = false;
      float step = options.first_step;
      Sphere moves[kMoves];
      double gains[kMoves];
      for (uint32_t level = 0; level < options.steps; ++level, step *= 0.5f) {
        for (uint32_t m = 0; m < options.moves_per_step; ++m) {
          // Centre steps with the radius held, grown or shrunk by the step (the far or near
          // side held), and radius steps alone.
          float widest = s.radius;
          for (int move = 0; move < kMoves; ++move) {
            const int axis = move / 6, grow = move % 6 / 2 - 1;
            const float sign = move % 2 ? -1.0f : 1.0f;
            Sphere& t = moves[move];
            t = s;
            if (axis < 3) {
              t.center[axis] += sign * step;
              t.radius += float(grow) * step;
            } else {
              t.radius += sign * step;
            }
            widest = std::max(widest, t.radius + glm::distance(s.center, t.center));
          }
          gather(widest);
          Sphere best = s;
          double best_gain = 0.0;
          float best_depth = depth;
          // The score first: most moves gain nothing, and only a better one needs the
          // distance query of the allowed test.
          score_moves(moves, gains);
          for (int move = 0; move < kMoves; ++move) {
            const Sphere& t = moves[move];
            if (!(t.radius > 0.0f)) continue;
            const double gain = gains[move];
            if (!(gain > best_gain)) continue;
            float t_depth = 0.0f;
            if (!allowed(t, t_depth)) continue;
            best = t;
            best_gain = gain;
            best_depth = t_depth;
          }
          if (!(best_gain > 0.0)) break;
          // Take the move: update the counts.
          const float reach = std::max(s.radius, best.radius + glm::distance(s.center, best.center));
          grid.visit(s.center, reach + eps, [&](uint32_t i, const glm::vec3& p) {
            cover[i] += uint32_t(gap_of(p, best) <= eps);
            cover[i] -= uint32_t(gap_of(p, s) <= eps);
          });
          shell_grid.visit(s.center, reach, [&](uint32_t q, const glm::vec3& p) {
            inside[q] += uint32_t(gap_of(p, best) < 0.0f);
            inside[q] -= uint32_t(gap_of(p, s) < 0.0f);
          });
          s = best;
          depth = best_depth;
          moved = true;
        }
      }
      was_moved[k] |= moved ? 1 : 0;
    }
  }
  stats.moved = uint32_t(std::count(was_moved.begin(), was_moved.end(), 1));
  // Defining points a moved sphere left outside leave its definition (as trimming does; a
  // move kept at least one inside).
  SphereSet kept;
  kept.spheres = set.spheres;
  for (size_t k = 0; k < set.spheres.size(); ++k) {
    FittedSphere& fs = kept.spheres[k];
    fs.first_contact = uint32_t(kept.contacts.size());
    for (const SurfaceSample& c : set.contacts_of(k))
      if (!was_moved[k] || glm::distance(fs.sphere.center, sample_point(mesh, c)) <= fs.sphere.radius)
        kept.contacts.push_back(c);
    fs.contact_count = uint32_t(kept.contacts.size()) - fs.first_contact;
  }
  set = std::move(kept);
  std::tie(stats.coverage_after, stats.outside_after) = totals();
  return stats;
}

}  // namespace spherig
