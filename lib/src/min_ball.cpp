// Minimum enclosing ball, DESIGN.md §1.6 method M2.
// Welzl, "Smallest enclosing disks (balls and ellipsoids)", New Results and New Trends in
// Computer Science, LNCS 555, 1991. The recursion mb(P, R) is unrolled into four nested loops
// (R grows by one point per level, |R| <= 4), over a random permutation of the points, which
// gives expected linear time without deep recursion. Everything is computed in double.
#include "spherig/min_ball.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "float_sphere.h"
#include "spherig/random.h"

namespace spherig {
namespace {

using glm::dvec3;

// Fixed so that the permutation, hence every result, is reproducible.
constexpr uint64_t kShuffleSeed = 0x5EEDBA11u;
// Containment slack as a share of the point set's extent: absorbs rounding in the
// circumcentre so a point on the sphere is not reported outside and re-processed.
constexpr double kContainSlack = 1e-9;
// Below these, three points count as collinear (sin^2 of their angle) and four as coplanar
// (|det| over the product of edge lengths), and their sphere comes from a subset instead.
constexpr double kCollinearSin2 = 1e-16;
constexpr double kCoplanarRatio = 1e-8;

struct Ball {
  dvec3 center{0.0};
  double radius = -1.0;  // negative: empty
  std::array<uint32_t, 4> support{};
  uint32_t support_size = 0;
};

class Solver {
 public:
  Solver(std::span<const glm::vec3> points, double slack) : points_(points), slack_(slack) {}

  dvec3 at(uint32_t i) const { return dvec3(points_[i]); }

  bool inside(const Ball& b, uint32_t i) const {
    if (b.radius < 0.0) return false;
    const dvec3 d = at(i) - b.center;
    const double r = b.radius + slack_;
    return glm::dot(d, d) <= r * r;
  }

  // Smallest ball with all of idx[0..k) on its boundary (centre in their affine hull); when
  // they are degenerate (collinear / coplanar), the smallest ball of a subset holding them all.
  Ball ball_of(const uint32_t* idx, uint32_t k) const {
    Ball b;
    if (k == 1) {
      b.center = at(idx[0]);
      b.radius = 0.0;
    } else if (k == 2) {
      b.center = 0.5 * (at(idx[0]) + at(idx[1]));
      b.radius = 0.5 * glm::distance(at(idx[0]), at(idx[1]));
    } else if (k == 3) {
      if (!circum3(at(idx[0]), at(idx[1]), at(idx[2]), b)) return best_subset(idx, k);
    } else {
      if (!circum4(at(idx[0]), at(idx[1]), at(idx[2]), at(idx[3]), b)) return best_subset(idx, k);
    }
    std::copy(idx, idx + k, b.support.begin());
    b.support_size = k;
    return b;
  }

 private:
  static bool circum3(const dvec3& p0, const dvec3& p1, const dvec3& p2, Ball& b) {
    const dvec3 a = p1 - p0, c = p2 - p0;
    const dvec3 n = glm::cross(a, c);
    const double aa = glm::dot(a, a), cc = glm::dot(c, c), nn = glm::dot(n, n);
    if (!(nn > kCollinearSin2 * aa * cc)) return false;
    const dvec3 off = glm::cross(aa * c - cc * a, n) / (2.0 * nn);
    b.center = p0 + off;
    b.radius = glm::length(off);
    return true;
  }

  static bool circum4(const dvec3& p0, const dvec3& p1, const dvec3& p2, const dvec3& p3,
                      Ball& b) {
    const dvec3 a = p1 - p0, c = p2 - p0, e = p3 - p0;
    const double det = glm::dot(a, glm::cross(c, e));
    const double scale = glm::length(a) * glm::length(c) * glm::length(e);
    if (!(std::abs(det) > kCoplanarRatio * scale)) return false;
    const dvec3 off = (glm::dot(a, a) * glm::cross(c, e) + glm::dot(c, c) * glm::cross(e, a) +
                       glm::dot(e, e) * glm::cross(a, c)) /
                      (2.0 * det);
    b.center = p0 + off;
    b.radius = glm::length(off);
    return true;
  }

  // Smallest ball through a proper subset of idx[0..k) (k = 3 or 4) containing all k points.
  Ball best_subset(const uint32_t* idx, uint32_t k) const {
    Ball best;
    best.radius = std::numeric_limits<double>::infinity();
    auto consider = [&](const uint32_t* sub, uint32_t m) {
      const Ball cand = ball_of(sub, m);
      if (cand.radius >= best.radius) return;
      for (uint32_t q = 0; q < k; ++q)
        if (!inside(cand, idx[q])) return;
      best = cand;
    };
    for (uint32_t x = 0; x < k; ++x)
      for (uint32_t y = x + 1; y < k; ++y) {
        const uint32_t pair[2] = {idx[x], idx[y]};
        consider(pair, 2);
        if (k == 4)
          for (uint32_t z = y + 1; z < k; ++z) {
            const uint32_t triple[3] = {idx[x], idx[y], idx[z]};
            consider(triple, 3);
          }
      }
    // The farthest pair always holds a collinear triple, and some triple a coplanar quadruple,
    // up to the slack; guard anyway so the caller never gets an infinite ball.
    if (best.support_size == 0) best = ball_of(idx, 2);
    return best;
  }

  std::span<const glm::vec3> points_;
  double slack_;
};

// Welzl's mb(P, {}) as nested loops over the permutation `order`.
Ball welzl(const Solver& s, std::span<const uint32_t> order) {
  Ball b;
  const uint32_t n = uint32_t(order.size());
  for (uint32_t i = 0; i < n; ++i) {
    if (s.inside(b, order[i])) continue;
    uint32_t r[4] = {order[i], 0, 0, 0};
    b = s.ball_of(r, 1);
    for (uint32_t j = 0; j < i; ++j) {
      if (s.inside(b, order[j])) continue;
      r[1] = order[j];
      b = s.ball_of(r, 2);
      for (uint32_t k = 0; k < j; ++k) {
        if (s.inside(b, order[k])) continue;
        r[2] = order[k];
        b = s.ball_of(r, 3);
        for (uint32_t l = 0; l < k; ++l) {
          if (s.inside(b, order[l])) continue;
          r[3] = order[l];
          b = s.ball_of(r, 4);
        }
      }
    }
  }
  return b;
}

}  // namespace

Result<MinBall> min_ball(std::span<const glm::vec3> points) {
  std::vector<uint32_t> scratch(points.size());
  return min_ball(points, {}, scratch);
}

Result<MinBall> min_ball(std::span<const glm::vec3> points, std::span<const uint32_t> warm_support,
                         std::span<uint32_t> scratch) {
  const uint32_t n = uint32_t(points.size());
  if (scratch.size() < points.size())
    return Error{"min_ball: scratch holds " + std::to_string(scratch.size()) + " indices, " +
                 std::to_string(n) + " points need as many"};
  MinBall out;
  if (n == 0) return out;

  glm::vec3 lo = points[0], hi = points[0];
  for (uint32_t i = 0; i < n; ++i) {
    const glm::vec3& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return Error{"min_ball: points[" + std::to_string(i) + "] is not finite"};
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const Solver solver(points, kContainSlack * glm::distance(dvec3(lo), dvec3(hi)));

  // Random permutation (expected linear time), then the warm support moved to the front.
  const std::span<uint32_t> order = scratch.first(n);
  for (uint32_t i = 0; i < n; ++i) order[i] = i;
  Random rng(kShuffleSeed);
  for (uint32_t i = n - 1; i > 0; --i) std::swap(order[i], order[rng.below(i + 1)]);
  uint32_t front = 0;
  for (const uint32_t w : warm_support) {
    if (w >= n) continue;
    const auto it = std::find(order.begin() + front, order.end(), w);
    if (it == order.end()) continue;  // a repeat, already moved
    std::iter_swap(order.begin() + front, it);
    ++front;
  }

  Ball b = welzl(solver, order);
  // Recompute from the sorted support so the bits do not depend on the visiting order.
  std::sort(b.support.begin(), b.support.begin() + b.support_size);
  b = solver.ball_of(b.support.data(), b.support_size);

  // Radius about the rounded centre: the farthest point, rounded up, so containment holds in
  // float even where the slack or a degenerate support let the ball fall a hair short.
  out.sphere = detail::float_sphere(b.center, points);
  out.support = b.support;
  out.support_size = b.support_size;
  return out;
}

}  // namespace spherig
