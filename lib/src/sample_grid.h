// SampleGrid: surface samples (or any points) bucketed in a uniform grid, so that a sphere visits
// only the points near it, in a fixed order (internal to lib/).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <span>
#include <type_traits>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "spherig/sphere.h"

namespace spherig {

// How far p is outside s (negative inside).
inline float gap_of(const glm::vec3& p, const Sphere& s) { return glm::distance(p, s.center) - s.radius; }

// A grid visit meant to find every sample with gap_of <= epsilon, as a loop over all samples
// would, reaches this much further than radius + epsilon: past the rounding of the distance.
inline constexpr float kReachPad = 1.0001f;

// The samples bucketed in a uniform grid, so a sphere visits only the samples near it.
class SampleGrid {
 public:
  SampleGrid(std::span<const glm::vec3> points, float cell) : points_(points) {
    if (points.empty()) return;
    lo_ = hi_ = points[0];
    for (const glm::vec3& p : points) {
      lo_ = glm::min(lo_, p);
      hi_ = glm::max(hi_, p);
    }
    const float extent = std::max({hi_.x - lo_.x, hi_.y - lo_.y, hi_.z - lo_.z, 1e-30f});
    cell_ = std::max(cell, extent / float(kMaxCells));
    for (int a = 0; a < 3; ++a) dims_[a] = std::min(kMaxCells, int((hi_[a] - lo_[a]) / cell_) + 1);
    start_.assign(size_t(dims_[0]) * dims_[1] * dims_[2] + 1, 0);
    std::vector<uint32_t> cell_of(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
      const glm::ivec3 c = coords(points[i]);
      cell_of[i] = uint32_t((size_t(c.z) * dims_[1] + c.y) * dims_[0] + c.x);
      ++start_[cell_of[i] + 1];
    }
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    index_.resize(points.size());
    std::vector<uint32_t> next(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < points.size(); ++i) index_[next[cell_of[i]]++] = uint32_t(i);
    sorted_.reserve(points.size());
    for (uint32_t i : index_) sorted_.push_back(points[i]);
  }

  // Calls f(i) for every sample i within `reach` of s's centre and some others, each once,
  // in a fixed order; or f(i, points[i]), the point read from the grid's copy in visiting
  // order (a cache-friendly read).
  template <class F>
  void visit(const glm::vec3& centre, float reach, F&& f) const {
    if (index_.empty()) return;
    const glm::ivec3 a = coords(centre - glm::vec3(reach)), b = coords(centre + glm::vec3(reach));
    for (int z = a.z; z <= b.z; ++z)
      for (int y = a.y; y <= b.y; ++y) {
        const size_t row = (size_t(z) * dims_[1] + y) * dims_[0];
        for (uint32_t k = start_[row + a.x]; k < start_[row + b.x + 1]; ++k) {
          if constexpr (std::is_invocable_v<F&, uint32_t, const glm::vec3&>) f(index_[k], sorted_[k]);
          else f(index_[k]);
        }
      }
  }

  // The samples i with keep(i), in the same cells and order: a visit here calls f for the kept
  // samples of the same visit of this grid, in the same order.
  template <class P>
  SampleGrid subset(P&& keep) const {
    SampleGrid out;
    out.points_ = points_;
    out.lo_ = lo_, out.hi_ = hi_, out.cell_ = cell_;
    std::copy(std::begin(dims_), std::end(dims_), std::begin(out.dims_));
    out.start_.assign(start_.size(), 0);
    for (size_t c = 0; c + 1 < start_.size(); ++c) {
      for (uint32_t k = start_[c]; k < start_[c + 1]; ++k)
        if (keep(index_[k])) out.index_.push_back(index_[k]), out.sorted_.push_back(sorted_[k]);
      out.start_[c + 1] = uint32_t(out.index_.size());
    }
    return out;
  }

 private:
  SampleGrid() = default;
  static constexpr int kMaxCells = 128;
  glm::ivec3 coords(const glm::vec3& p) const {
    glm::ivec3 c;
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(int(std::floor((p[a] - lo_[a]) / cell_)), 0, dims_[a] - 1);
    return c;
  }
  std::span<const glm::vec3> points_;
  glm::vec3 lo_{0.0f}, hi_{0.0f};
  float cell_ = 1.0f;
  int dims_[3] = {1, 1, 1};
  std::vector<uint32_t> start_, index_;
  std::vector<glm::vec3> sorted_;  // points_[index_[k]]
};

}  // namespace spherig
