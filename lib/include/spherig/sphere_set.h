// SphereSet: the fitted spheres of a character in the rest (bind) pose, each with the surface
// points that define it, so a later binding can rebuild those points on any skinned frame.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "spherig/sphere.h"
#include "spherig/sphere_fit.h"
#include "spherig/surface_sampling.h"

namespace spherig {

// Level value of spheres added by the gap-closing pass (they belong to no disk level).
inline constexpr int32_t kGapLevel = -1;

// One fitted sphere.
struct FittedSphere {
  Sphere sphere;              // model units, bind space
  uint32_t region = 0;        // region label of the triangles it was fitted to
  int32_t level = 0;          // disk level h, or kGapLevel
  uint32_t arc = 0;           // partition index within the level (0 for gap spheres)
  FitMethod method = FitMethod::kM1;
  uint32_t first_contact = 0; // range in SphereSet::contacts of the defining points
  uint32_t contact_count = 0;
};

// Spheres in a stable order: by region, then level, then arc; gap spheres after the levels
// of their region in the order they were added.
struct SphereSet {
  std::vector<FittedSphere> spheres;
  std::vector<SurfaceSample> contacts;  // defining points as (triangle, barycentric)

  // The defining points of sphere i.
  std::span<const SurfaceSample> contacts_of(size_t i) const {
    return std::span(contacts).subspan(spheres[i].first_contact, spheres[i].contact_count);
  }

  // The spheres order[0], order[1], ... with their defining points, laid out afresh
  // (indices may be left out; each must be < spheres.size()).
  SphereSet select(std::span<const uint32_t> order) const {
    SphereSet out;
    for (uint32_t k : order) {
      FittedSphere fs = spheres[k];
      const auto points = contacts_of(k);
      fs.first_contact = uint32_t(out.contacts.size());
      out.contacts.insert(out.contacts.end(), points.begin(), points.end());
      out.spheres.push_back(fs);
    }
    return out;
  }
};

}  // namespace spherig
