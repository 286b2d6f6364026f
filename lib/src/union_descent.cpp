// Joint descent on a sphere set (union_descent.h). Based on: the derivative of the volume of a
// union of balls with respect to a ball's radius is the area of that ball's part of the union's
// boundary, and with respect to its centre the integral of the normal over that part
// (Edelsbrunner & Koehl, "The weighted-volume derivative of a space-filling diagram", PNAS 100(5),
// 2003), restricted here to the part outside the body and estimated on the outside shell of
// polish_spheres; steps kept when the measured objective falls, halved otherwise (backtracking
// line search, Armijo, Pacific J. Math. 16(1), 1966, without the sufficient-decrease constant).
#include "spherig/union_descent.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "sample_grid.h"
#include "spherig/mesh_query.h"

namespace spherig {

struct UnionObjective::Grids {
  SampleGrid samples;
  SampleGrid shell;
};

UnionObjective::UnionObjective(const CoverageSamples& samples, const UnionDescentOptions& options,
                               const OutsideShell* shell)
    : samples_(samples),
      options_(options),
      built_(shell ? OutsideShell{} : outside_shell(samples, std::max(options.max_overhang, 1e-6f), options.seed)),
      shell_(shell ? *shell : built_) {
  const float cell = 4.0f * std::max(options.epsilon, 1e-6f);
  grids_ = std::make_unique<Grids>(Grids{SampleGrid(samples.points, cell), SampleGrid(shell_.points, cell)});
}

UnionObjective::~UnionObjective() = default;

void UnionObjective::measure(std::span<const Sphere> spheres, State& m) const {
  const float reach = std::max(options_.epsilon, options_.target + options_.ramp);
  m.gap.assign(samples_.points.size(), std::numeric_limits<float>::infinity());
  m.nearest.assign(samples_.points.size(), UINT32_MAX);
  m.inside.assign(shell_.points.size(), 0);
  // Points whose squared distance is beyond the padded reach are beyond it for any rounding of
  // the distance: they need no square root.
  for (uint32_t k = 0; k < spheres.size(); ++k) {
    const Sphere& s = spheres[k];
    const float far = kReachPad * (s.radius + reach), hold = kReachPad * s.radius;
    grids_->samples.visit(s.center, far, [&](uint32_t i, const glm::vec3& p) {
      const glm::vec3 e = p - s.center;
      if (glm::dot(e, e) > far * far) return;
      const float g = gap_of(p, s);
      if (g <= reach && g < m.gap[i]) m.gap[i] = g, m.nearest[i] = k;
    });
    grids_->shell.visit(s.center, hold, [&](uint32_t q, const glm::vec3& p) {
      const glm::vec3 e = p - s.center;
      if (glm::dot(e, e) > hold * hold) return;
      if (gap_of(p, s) < 0.0f) ++m.inside[q];
    });
  }
  m.covered = uint64_t(std::count_if(m.gap.begin(), m.gap.end(), [&](float g) { return g <= options_.epsilon; }));
  m.volume = 0.0;
  for (size_t q = 0; q < shell_.points.size(); ++q)
    if (m.inside[q] > 0) m.volume += shell_.weights[q];
  double costs = 0.0;
  for (float g : m.gap) costs += std::clamp((double(g) - options_.target) / options_.ramp, 0.0, 1.0);
  m.objective = double(options_.outside_price) * m.volume + costs;
}

void UnionObjective::gradient(std::span<const Sphere> spheres, const State& m, std::vector<glm::vec4>& objective,
                              std::vector<glm::vec4>& volume) const {
  objective.assign(spheres.size(), glm::vec4(0.0f));
  volume.assign(spheres.size(), glm::vec4(0.0f));
  const float slope = 1.0f / options_.ramp;
  for (size_t i = 0; i < samples_.points.size(); ++i) {
    const float g = m.gap[i];
    if (m.nearest[i] == UINT32_MAX || !(g > options_.target) || g > options_.target + options_.ramp) continue;
    const glm::vec3 e = spheres[m.nearest[i]].center - samples_.points[i];
    const float len = glm::length(e);
    if (len > 0.0f) objective[m.nearest[i]] += slope * glm::vec4(e / len, -1.0f);
  }
  const float band = options_.band, kernel = 0.5f / band;
  for (uint32_t k = 0; k < spheres.size(); ++k) {
    const Sphere& s = spheres[k];
    glm::vec4 dv(0.0f);
    const float far = kReachPad * (s.radius + band);
    grids_->shell.visit(s.center, far, [&](uint32_t q, const glm::vec3& p) {
      const glm::vec3 e = p - s.center;
      if (glm::dot(e, e) > far * far) return;
      const float len = glm::length(e);
      if (!(std::abs(len - s.radius) <= band) || !(len > 0.0f)) return;
      const uint32_t own = len < s.radius ? 1 : 0;
      if (m.inside[q] != own) return;  // another sphere holds it: not on the union's boundary
      dv += (kernel * shell_.weights[q]) * glm::vec4(e / len, 1.0f);
    });
    volume[k] = dv;
    objective[k] += options_.outside_price * dv;
  }
}

Result<UnionDescentStats> descend_union(const MeshQuery& query, const CoverageSamples& samples,
                                        const UnionDescentOptions& options, SphereSet& set,
                                        const OutsideShell* shell) {
  const TriangleMesh& mesh = query.mesh();
  if (Status ok = check_samples_on(samples, mesh, "union descent"); !ok) return Error{ok.message()};
  if (!(options.ramp > 0.0f) || !std::isfinite(options.ramp))
    return Error{"union descent: ramp must be > 0, got " + std::to_string(options.ramp)};
  if (!(options.band > 0.0f) || !std::isfinite(options.band))
    return Error{"union descent: band must be > 0, got " + std::to_string(options.band)};
  UnionDescentStats stats;
  const size_t n = samples.points.size(), count = set.spheres.size();
  if (n == 0 || count == 0) return stats;
  const UnionObjective objective(samples, options, shell);

  std::vector<Sphere> current(count), trial(count);
  for (size_t k = 0; k < count; ++k) current[k] = set.spheres[k].sphere;
  // Per sphere: whether it may move (centre inside), its depth and overhang bound, its points.
  std::vector<char> movable(count);
  std::vector<float> depth(count), limit(count), trial_depth(count);
  std::vector<std::vector<glm::vec3>> defining(count);
  for (size_t k = 0; k < count; ++k) {
    const Sphere& s = current[k];
    movable[k] = query.inside(s.center) ? 1 : 0;
    depth[k] = query.distance(s.center);
    limit[k] = std::max(options.max_overhang, s.radius - depth[k]);
    for (const SurfaceSample& c : set.contacts_of(k)) defining[k].push_back(sample_point(mesh, c));
  }
  UnionObjective::State now, next;
  objective.measure(current, now);
  stats.objective_before = now.objective;
  stats.coverage_before = double(now.covered) / double(n);
  stats.outside_before = now.volume;

  std::vector<glm::vec4> g, gv;
  float step = options.first_step;
  bool fresh = false;  // g is the gradient at `current`
  for (uint32_t it = 0; it < options.iterations && step > 0.0f; ++it) {
    if (!fresh) objective.gradient(current, now, g, gv);
    fresh = true;
    bool any = false;
    for (size_t k = 0; k < count; ++k) {
      trial[k] = current[k];
      trial_depth[k] = depth[k];
      const float length = glm::length(g[k]);
      if (!movable[k] || !(length > 0.0f)) continue;
      // Every sphere moves as far (its own gradient's direction): the soft count's gradient is
      // a few samples' worth where a sphere's notch is short, and it matters there as much.
      const glm::vec4 move = (step / length) * g[k];
      Sphere t{current[k].center - glm::vec3(move), current[k].radius - move.w};
      if (!(glm::distance(t.center, current[k].center) < depth[k])) continue;
      const float d = query.distance(t.center);
      t.radius = std::min(t.radius, d + limit[k]);
      if (!(t.radius > 0.0f)) continue;
      const bool held = defining[k].empty() || std::any_of(defining[k].begin(), defining[k].end(), [&](const glm::vec3& p) {
                          return glm::distance(t.center, p) <= t.radius;
                        });
      if (!held) continue;
      trial[k] = t;
      trial_depth[k] = d;
      any = true;
    }
    if (!any) {  // no sphere may move this far: try half the step
      step *= 0.5f;
      continue;
    }
    objective.measure(trial, next);
    if (next.objective < now.objective) {
      std::swap(current, trial);
      std::swap(depth, trial_depth);
      std::swap(now, next);
      fresh = false;
      ++stats.steps;
      step *= 1.25f;
    } else {
      step *= 0.5f;
    }
  }

  SphereSet kept;
  kept.spheres = set.spheres;
  for (size_t k = 0; k < count; ++k) {
    FittedSphere& fs = kept.spheres[k];
    const bool moved = fs.sphere.center != current[k].center || fs.sphere.radius != current[k].radius;
    stats.moved += moved ? 1 : 0;
    fs.sphere = current[k];
    fs.first_contact = uint32_t(kept.contacts.size());
    for (const SurfaceSample& c : set.contacts_of(k))
      if (!moved || glm::distance(fs.sphere.center, sample_point(mesh, c)) <= fs.sphere.radius) kept.contacts.push_back(c);
    fs.contact_count = uint32_t(kept.contacts.size()) - fs.first_contact;
  }
  set = std::move(kept);
  stats.objective_after = now.objective;
  stats.coverage_after = double(now.covered) / double(n);
  stats.outside_after = now.volume;
  return stats;
}

}  // namespace spherig
