// Whole-body rest-pose fitting: the paper's disk traversal per region (DESIGN.md §1, §2),
// then gap closing and the sphere budget (gap_fill.h).
#include "spherig/body_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <glm/geometric.hpp>

#include "spherig/disk_traversal.h"
#include "spherig/gap_fill.h"
#include "spherig/level_selection.h"
#include "spherig/mesh_query.h"
#include "spherig/metrics.h"
#include "spherig/outside_shell.h"
#include "spherig/ray_caster.h"
#include "spherig/sphere_fit.h"
#include "spherig/sphere_trim.h"
#include "spherig/union_descent.h"

namespace spherig {
namespace {

// Gap-pass samples: 50 000 by default; 10^7 already costs seconds and ~1 GB of scratch.
constexpr uint32_t kMaxGapSamples = 10'000'000;

// Seed of the outside shell polish and descent share (PolishOptions' default).
constexpr uint64_t kShellSeed = PolishOptions{}.seed;

// One level's arc spheres with the slots that define them.
struct LevelSpheres {
  uint32_t level = 0;
  std::vector<ArcSphere> arcs;
};

// Traverses one region and keeps its levels by PD; appends their spheres to `set` and those
// of the levels passed over to `spares`.
Status fit_region(const TriangleMesh& mesh, const RayCaster& caster, const RegionFitSpec& spec,
                  const BodyFitOptions& options, SphereSet& set, SphereSet& spares, RegionFitReport& report) {
  const auto triangles = caster.region_triangles(spec.label);
  const float extent = spec.axis.high - spec.axis.low;
  if (triangles.empty() || !(extent > 0.0f)) return {};
  float delta = options.delta;
  if (!(delta > 0.0f)) {
    auto d = default_delta(mesh, triangles, extent);
    if (!d) return d.error();
    delta = d.value();
  }
  DiskTraversalParams params;
  params.start = spec.axis.origin + spec.axis.direction * (spec.axis.low + 0.5f * std::min(delta, extent));
  params.axis = spec.axis.direction;
  params.length = std::max(extent - delta, 1e-3f * delta);
  params.delta = delta;
  params.rays = options.rays;
  params.first_ray = spec.axis.minor;  // arcs split across the widest direction
  auto traversal = traverse_disk(caster, spec.label, params);
  if (!traversal) return traversal.error();
  const DiskTraversal& trav = traversal.value();
  report.delta = delta;
  report.levels = uint32_t(trav.levels.size());
  report.rays = report.levels * trav.rays_per_level;
  report.misses = trav.misses;
  report.centreline = trav.centreline;

  const uint32_t n = trav.rays_per_level;
  std::vector<glm::vec3> slot_points(n), scratch_points(n / spec.per_level);
  std::vector<int32_t> slot_triangles(n);
  std::vector<uint32_t> scratch_indices(n / spec.per_level);
  std::vector<ArcSphere> arcs(spec.per_level);
  std::vector<LevelSpheres> candidates;
  for (const DiskLevel& level : trav.levels) {
    const auto hits = trav.level_hits(level.index);
    for (uint32_t i = 0; i < n; ++i) {
      slot_points[i] = hits[i].point;
      slot_triangles[i] = hits[i].hit() ? int32_t(hits[i].triangle) : -1;
    }
    const DiskFrame frame{level.centre, trav.basis.u0, trav.basis.u1};
    auto count = fit_arcs(slot_points, slot_triangles, spec.per_level, options.method, frame,
                          FitScratch{scratch_points, scratch_indices}, arcs);
    if (!count) return count.error();
    LevelSpheres ls{level.index, {}};
    for (uint32_t k = 0; k < count.value(); ++k)
      if (arcs[k].hits >= options.min_arc_hits) ls.arcs.push_back(arcs[k]);
    if (!ls.arcs.empty()) candidates.push_back(std::move(ls));
  }

  std::vector<Sphere> flat;
  std::vector<uint32_t> offsets{0};
  for (const LevelSpheres& ls : candidates) {
    for (const ArcSphere& a : ls.arcs) flat.push_back(a.sphere);
    offsets.push_back(uint32_t(flat.size()));
  }
  std::vector<uint32_t> kept(candidates.size());
  auto kept_count = select_levels(flat, offsets, options.pd, kept);
  if (!kept_count) return kept_count.error();
  kept.resize(kept_count.value());
  report.kept_levels = kept_count.value();
  std::vector<char> is_kept(candidates.size(), 0);
  for (uint32_t c : kept) is_kept[c] = 1;
  for (size_t c = 0; c < candidates.size(); ++c) {
    const LevelSpheres& ls = candidates[c];
    SphereSet& out = is_kept[c] ? set : spares;
    const auto hits = trav.level_hits(ls.level);
    for (const ArcSphere& a : ls.arcs) {
      FittedSphere fs;
      fs.sphere = a.sphere;
      fs.region = spec.label;
      fs.level = int32_t(ls.level);
      fs.arc = a.arc;
      fs.method = options.method;
      fs.first_contact = uint32_t(out.contacts.size());
      const ArcRange range = arc_range(n, spec.per_level, a.arc);
      for (uint32_t i = range.first; i < range.first + range.count; ++i)
        if (hits[i].hit()) out.contacts.push_back({hits[i].triangle, {hits[i].u, hits[i].v}});
      fs.contact_count = uint32_t(out.contacts.size()) - fs.first_contact;
      out.spheres.push_back(fs);
    }
  }
  return {};
}

// Stable order: spec order of the region, then level (gap spheres last), then arc.
void sort_spheres(std::span<const RegionFitSpec> regions, SphereSet& set) {
  std::vector<uint32_t> rank_of_label;
  for (uint32_t i = 0; i < regions.size(); ++i) {
    if (regions[i].label >= rank_of_label.size()) rank_of_label.resize(regions[i].label + 1, UINT32_MAX);
    rank_of_label[regions[i].label] = i;
  }
  std::vector<uint32_t> order(set.spheres.size());
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](uint32_t k) {
    const FittedSphere& s = set.spheres[k];
    const int64_t level = s.level == kGapLevel ? std::numeric_limits<int32_t>::max() : s.level;
    return std::tuple(rank_of_label[s.region], level, s.arc);
  };
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
  set = set.select(order);
}

}  // namespace

uint32_t total_budget(const BodyFitOptions& options, size_t regions) {
  if (options.max_spheres != kDefaultBudget) return options.max_spheres;
  return uint32_t(std::max<size_t>(kDefaultMaxSpheres, regions));
}

Status validate_body_fit(std::span<const RegionFitSpec> regions, const BodyFitOptions& options) {
  for (const RegionFitSpec& r : regions)
    if (Status s = validate_fit_parameters(options.rays, r.per_level, options.pd); !s) return s;
  if (!std::isfinite(options.delta) || options.delta < 0.0f)
    return Error{"delta must be > 0 (or auto), got " + std::to_string(options.delta)};
  if (options.max_spheres != kDefaultBudget && options.max_spheres > 0 && options.max_spheres < regions.size())
    return Error{"max-spheres " + std::to_string(options.max_spheres) + " is below the number of regions (" +
                 std::to_string(regions.size()) + "): every region needs at least one sphere"};
  if (!(options.max_overhang >= 0.0f) || !std::isfinite(options.max_overhang))
    return Error{"max-overhang must be >= 0 (0 = off), got " + std::to_string(options.max_overhang)};
  if (!(options.coverage_target >= 0.0f && options.coverage_target <= 1.0f))
    return Error{"coverage target must be in [0, 1], got " + std::to_string(options.coverage_target)};
  if (!(options.coverage_epsilon >= 0.0f) || !std::isfinite(options.coverage_epsilon))
    return Error{"coverage epsilon must be finite and >= 0 (a fraction of D), got " +
                 std::to_string(options.coverage_epsilon)};
  if (!(options.descent_weight >= 0.0f) || !std::isfinite(options.descent_weight))
    return Error{"descent weight must be finite and >= 0, got " + std::to_string(options.descent_weight)};
  if (options.gap_samples < 1 || options.gap_samples > kMaxGapSamples)
    return Error{"gap samples must be in [1, " + std::to_string(kMaxGapSamples) + "], got " +
                 std::to_string(options.gap_samples)};
  if (!(options.posed_overhang >= 0.0f) || !std::isfinite(options.posed_overhang))
    return Error{"posed overhang must be finite and >= 0 (a fraction of D; 0 = off), got " +
                 std::to_string(options.posed_overhang)};
  if (options.build_threads < 1 || options.build_threads > 256)
    return Error{"build threads must be in [1, 256], got " + std::to_string(options.build_threads)};
  return {};
}

Result<BodyFit> fit_body(const TriangleMesh& mesh, std::span<const uint32_t> labels,
                         std::span<const RegionFitSpec> regions, const BodyFitOptions& options) {
  if (Status s = validate_body_fit(regions, options); !s) return Error{s.message()};
  if (labels.size() != mesh.triangles.size())
    return Error{"fit: " + std::to_string(labels.size()) + " region labels for " +
                 std::to_string(mesh.triangles.size()) + " triangles"};
  auto caster = RayCaster::create(mesh, labels, {.build_threads = options.build_threads});
  if (!caster) return caster.error();
  std::vector<MeshQuery> posed;
  if (options.gap_fill && options.posed_overhang > 0.0f)
    for (size_t i = 0; i < options.posed_positions.size(); ++i) {
      if (options.posed_positions[i].size() != mesh.positions.size())
        return Error{"fit: posed positions[" + std::to_string(i) + "] has " +
                     std::to_string(options.posed_positions[i].size()) + " vertices, the mesh " +
                     std::to_string(mesh.positions.size())};
      auto q = MeshQuery::build({options.posed_positions[i], mesh.triangles});
      if (!q) return Error{"fit: posed positions[" + std::to_string(i) + "]: " + q.error().message};
      posed.push_back(std::move(q).value());
    }

  auto report = [&](double done) {
    if (options.progress) options.progress(done);
  };
  BodyFit fit;
  SphereSet spares;  // spheres of the levels that PD selection passed over: gap candidates
  fit.diagonal = bounding_box_diagonal(mesh);
  fit.max_spheres = total_budget(options, regions.size());
  const uint32_t budget = fit.max_spheres;
  fit.regions.resize(regions.size());
  for (size_t i = 0; i < regions.size(); ++i) {
    fit.regions[i].label = regions[i].label;
    if (Status s = fit_region(mesh, caster.value(), regions[i], options, fit.set, spares, fit.regions[i]); !s)
      return Error{"region " + std::to_string(regions[i].label) + ": " + s.message()};
    report(0.2 * double(i + 1) / double(regions.size()));
  }

  std::vector<uint32_t> region_budget;
  for (const RegionFitSpec& r : regions) {
    if (r.label >= region_budget.size()) region_budget.resize(r.label + 1, 0);
    region_budget[r.label] = r.max_spheres;
  }
  const float epsilon = options.coverage_epsilon * fit.diagonal;
  auto samples = coverage_samples(mesh, labels, options.gap_samples, options.gap_seed);
  if (!samples) return samples.error();
  auto query = MeshQuery::build(mesh);
  if (!query) return query.error();
  if (options.max_overhang > 0.0f) {
    const TrimStats trim = trim_overhang(mesh, query.value(), options.max_overhang * fit.diagonal, fit.set);
    fit.trimmed = trim.trimmed;
    fit.dropped = trim.dropped;
    // Spares are candidates only: trimmed twice as tight, since a level kept by PD
    // selection has earned its overhang and a spare has not.
    if (options.gap_fill) trim_overhang(mesh, query.value(), 0.5f * options.max_overhang * fit.diagonal, spares);
  }
  const float posed_limit = options.posed_overhang * fit.diagonal;  // model units
  if (!posed.empty()) {
    auto trim = trim_posed_overhang(mesh, posed, posed_limit, 4, fit.set);
    if (!trim) return trim.error();
    fit.trimmed += trim.value().trimmed;
    fit.dropped += trim.value().dropped;
    if (auto spare = trim_posed_overhang(mesh, posed, posed_limit, 4, spares); !spare)
      return spare.error();
  }
  report(0.3);
  fit.level_spheres = uint32_t(fit.set.spheres.size());
  fit.removed_for_budget = enforce_budget(samples.value(), epsilon, budget, region_budget, fit.set);
  fit.sample_coverage_levels = sample_coverage(samples.value().points, fit.set.spheres, epsilon);
  fit.sample_coverage_final = fit.sample_coverage_levels;
  if (options.gap_fill) {
    GapFillOptions gap;
    gap.epsilon = epsilon;
    gap.coverage_target = options.coverage_target;
    gap.max_spheres = budget;
    gap.region_budget = region_budget;
    for (float h : options.gap_inflation) gap.inflation.push_back(h * fit.diagonal);
    gap.shifts = options.gap_shifts;
    gap.posed = posed;
    gap.max_posed_overhang = posed_limit;
    // Outside volume priced against coverage: both as shares, a sample standing for A/n of
    // the surface and the volume per unit depth above it (gap_fill.h).
    double area = 0.0, volume = 0.0;
    for (const glm::uvec3& t : mesh.triangles) {
      const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
      area += 0.5 * glm::length(glm::cross(b - a, c - a));
      volume += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    const double body_volume = volume;
    if (volume > 0.0) gap.outside_price = float(double(options.outside_weight) * area / volume);
    MedialCache medial;
    auto stats = close_gaps(caster.value(), query.value(), samples.value(), gap, spares, fit.set, &medial);
    if (!stats) return stats.error();
    report(0.6);
    fit.gap_spheres = stats.value().added;
    fit.sample_coverage_final = stats.value().coverage_after;
    // Within a budget, greedy cover leaves weak early choices in place: drop the spheres that
    // alone cover least (a share of the set that varies per round, so rounds differ) and
    // cover again with fresh candidates; keep the result only if it covers more.
    constexpr double kDropShare[] = {0.1, 0.2, 0.05, 0.3, 0.15, 0.25};
    uint32_t failures = 0;
    for (uint32_t round = 0; round < options.refill_rounds && budget > 0 && failures < 3 &&
                             fit.sample_coverage_final < options.coverage_target;
         ++round) {
      SphereSet trial = fit.set;
      const uint32_t size = uint32_t(trial.spheres.size());
      const uint32_t drop = std::max<uint32_t>(1, uint32_t(kDropShare[round % 6] * size));
      if (drop >= size) break;
      enforce_budget(samples.value(), epsilon, size - drop, region_budget, trial);
      auto refill = close_gaps(caster.value(), query.value(), samples.value(), gap, spares, trial, &medial);
      if (!refill) return refill.error();
      report(0.6 + 0.4 * double(round + 1) / double(options.refill_rounds));
      if (!(refill.value().coverage_after > fit.sample_coverage_final)) {
        ++failures;
        continue;
      }
      failures = 0;
      fit.set = std::move(trial);
      fit.sample_coverage_final = refill.value().coverage_after;
      ++fit.refill_rounds;
    }
    // The greedy cover and the refill rounds only choose among candidates; within the budget,
    // moving and resizing the chosen spheres covers more for less outside volume. Counted
    // within 85 % of epsilon for the margin tighten_radii keeps (below).
    const bool short_of_target = budget > 0 && body_volume > 0.0 && fit.sample_coverage_final < options.coverage_target;
    const float polish_epsilon = 0.85f * epsilon;
    // Polish and descent price outside volume on the same shell: built once.
    OutsideShell shell;
    if (short_of_target && (options.polish_weight > 0.0f || options.descent_steps > 0))
      shell = outside_shell(samples.value(), std::max(options.max_overhang * fit.diagonal, 1e-6f), kShellSeed);
    if (short_of_target && options.polish_weight > 0.0f) {
      PolishOptions po;
      po.epsilon = polish_epsilon;
      po.max_overhang = options.max_overhang * fit.diagonal;
      po.outside_price =
          float(double(options.polish_weight) * double(samples.value().points.size()) / body_volume);
      po.first_step = epsilon;
      po.sweeps = options.polish_sweeps;
      po.posed = posed;
      po.max_posed_overhang = posed_limit;
      po.seed = kShellSeed;
      auto polished = polish_spheres(query.value(), samples.value(), po, fit.set, &shell);
      if (!polished) return polished.error();
      fit.polished = polished.value().moved;
      fit.sample_coverage_final = sample_coverage(samples.value().points, fit.set.spheres, epsilon);
    }
    // Polish moves one sphere at a time along the axes; the joint descent moves neighbours
    // together. Its soft count (from 0.7 epsilon to 1.7 epsilon) keeps a margin below epsilon
    // as the count within 85 % does (docs/fitting.md "Union descent": measured settings).
    // Its moves of level spheres are not priced on posed copies: with them it undid the posed
    // pricing on CesiumMan (docs/fitting.md "Union descent"), so a posed fit goes without it.
    if (short_of_target && options.descent_steps > 0 && posed.empty()) {
      UnionDescentOptions ud;
      ud.epsilon = polish_epsilon;
      ud.target = 0.7f * epsilon;
      ud.ramp = epsilon;
      ud.band = 0.5f * epsilon;
      ud.max_overhang = options.max_overhang * fit.diagonal;
      ud.outside_price =
          float(double(options.descent_weight) * double(samples.value().points.size()) / body_volume);
      ud.first_step = 0.25f * epsilon;
      ud.iterations = options.descent_steps;
      ud.seed = kShellSeed;
      auto descended = descend_union(query.value(), samples.value(), ud, fit.set, &shell);
      if (!descended) return descended.error();
      fit.descended = descended.value().moved;
      fit.sample_coverage_final = sample_coverage(samples.value().points, fit.set.spheres, epsilon);
    }
  }
  // Sole-covered samples kept within 85 % of epsilon: the margin holds the surface between
  // the gap pass's samples (METRICS.md's differ), while the radii still lose their slack.
  if (options.gap_fill && options.tighten)
    fit.tightened = tighten_radii(mesh, samples.value(), epsilon, 0.85f * epsilon, fit.set);
  report(1.0);
  sort_spheres(regions, fit.set);
  for (RegionFitReport& r : fit.regions)
    r.spheres = uint32_t(std::count_if(fit.set.spheres.begin(), fit.set.spheres.end(),
                                       [&](const FittedSphere& s) { return s.region == r.label; }));
  return fit;
}

}  // namespace spherig
