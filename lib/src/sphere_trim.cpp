// Overhang trimming of level spheres (see sphere_trim.h): each step measures the overhang on the
// METRICS.md Fibonacci probes and moves the centre away from the overhanging probes by half
// the excess while the radius shrinks by the same half, so the opposite side stays put.
#include "spherig/sphere_trim.h"

#include <algorithm>
#include <array>

#include <glm/geometric.hpp>

#include "spherig/mesh_query.h"
#include "spherig/metrics.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_refit.h"

namespace spherig {
namespace {

constexpr int kSteps = 8;

}  // namespace

TrimStats trim_overhang(const TriangleMesh& mesh, const MeshQuery& query, float max_overhang, SphereSet& set) {
  TrimStats stats;
  std::array<glm::vec3, 256> probes;
  fibonacci_points(probes);
  const SurfaceBand band(query, max_overhang);
  SphereSet kept;
  for (size_t s = 0; s < set.spheres.size(); ++s) {
    FittedSphere fs = set.spheres[s];
    const auto contacts = set.contacts_of(s);
    bool trimmed = false;
    for (int step = 0; fs.level != kGapLevel && step < kSteps; ++step) {
      float worst = 0.0f;
      glm::vec3 direction(0.0f);
      for (const glm::vec3& u : probes) {
        // A probe within the limit of the surface counts for nothing, inside or out: the band
        // spares most probes the inside test and the full distance.
        const glm::vec3 p = fs.sphere.center + u * fs.sphere.radius;
        if (band.near(p) || query.inside(p)) continue;
        const float d = query.distance(p);
        if (d <= max_overhang) continue;
        worst = std::max(worst, d);
        direction += u * (d - max_overhang);
      }
      if (worst <= max_overhang || glm::length(direction) == 0.0f) break;
      const float half = 0.5f * std::min(worst - max_overhang, fs.sphere.radius);
      fs.sphere.center -= glm::normalize(direction) * half;
      fs.sphere.radius -= half;
      trimmed = true;
    }
    fs.first_contact = uint32_t(kept.contacts.size());
    for (const SurfaceSample& c : contacts)
      if (!trimmed || contains(fs.sphere, sample_point(mesh, c))) kept.contacts.push_back(c);
    fs.contact_count = uint32_t(kept.contacts.size()) - fs.first_contact;
    if (fs.contact_count == 0) {
      ++stats.dropped;
      continue;
    }
    stats.trimmed += trimmed ? 1 : 0;
    kept.spheres.push_back(fs);
  }
  set = std::move(kept);
  return stats;
}

float overhang_bound(const MeshQuery& query, const Sphere& s) {
  const float d = query.distance(s.center);
  return query.inside(s.center) ? s.radius - d : s.radius + d;
}

Result<TrimStats> trim_posed_overhang(const TriangleMesh& mesh, std::span<const MeshQuery> posed, float max_overhang,
                                      uint32_t rounds, SphereSet& set) {
  TrimStats stats;
  std::vector<char> trimmed(set.spheres.size(), 0);
  for (uint32_t round = 0; round < rounds && !posed.empty() && !set.spheres.empty(); ++round) {
    auto binding = bind_spheres(mesh, set);
    if (!binding) return binding.error();
    const SphereBinding& b = binding.value();
    RefitBuffers buffers(b);
    std::vector<glm::vec3> skinned(b.vertices.size());
    std::vector<Sphere> moved(b.sphere_count());
    std::vector<float> excess(set.spheres.size(), 0.0f);
    for (const MeshQuery& q : posed) {
      for (size_t j = 0; j < b.vertices.size(); ++j) skinned[j] = q.mesh().positions[b.vertices[j]];
      if (Status s = refit_spheres(b, skinned, buffers.state(), moved); !s) return Error{s.message()};
      for (size_t k = 0; k < set.spheres.size(); ++k) {
        if (set.spheres[k].level == kGapLevel) continue;
        excess[k] = std::max(excess[k], overhang_bound(q, moved[k]) - max_overhang);
      }
    }
    if (std::none_of(excess.begin(), excess.end(), [](float e) { return e > 0.0f; })) break;
    SphereSet kept;
    std::vector<char> kept_trimmed;
    for (size_t k = 0; k < set.spheres.size(); ++k) {
      FittedSphere fs = set.spheres[k];
      const bool shrink = excess[k] > 0.0f;
      if (shrink) fs.sphere.radius = std::max(0.0f, fs.sphere.radius - excess[k]);
      fs.first_contact = uint32_t(kept.contacts.size());
      for (const SurfaceSample& c : set.contacts_of(k))
        if (!shrink || contains(fs.sphere, sample_point(mesh, c))) kept.contacts.push_back(c);
      fs.contact_count = uint32_t(kept.contacts.size()) - fs.first_contact;
      if (fs.contact_count == 0) {
        ++stats.dropped;
        continue;
      }
      kept.spheres.push_back(fs);
      kept_trimmed.push_back(char(trimmed[k] | (shrink ? 1 : 0)));
    }
    set = std::move(kept);
    trimmed = std::move(kept_trimmed);
  }
  stats.trimmed = uint32_t(std::count(trimmed.begin(), trimmed.end(), 1));
  return stats;
}

}  // namespace spherig
