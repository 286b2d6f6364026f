// Joint descent on a fitted sphere set (after polish_spheres): every sphere's centre and radius
// move at once along the gradient of a smooth objective on the fit's own samples (the price of
// the outside volume plus a soft count of the samples left uncovered), a step kept only when that
// objective, measured, falls. The pattern search of polish_spheres moves one sphere at a time
// along the axes; the notches the face-tiling spheres leave along sharp edges need neighbours to
// move together, by fractions of its steps (docs/fitting.md "Union descent").
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec4.hpp>

#include "spherig/gap_fill.h"
#include "spherig/outside_shell.h"
#include "spherig/result.h"
#include "spherig/sphere.h"
#include "spherig/sphere_set.h"

namespace spherig {

class MeshQuery;

struct UnionDescentOptions {
  float epsilon = 0.0f;  // covered: within epsilon of some sphere (model units; reported counts)
  // The soft count (model units): a sample costs 0 within `target` of its nearest sphere, 1
  // beyond target + ramp (or farther than that from every sphere), linearly between.
  float target = 0.0f;
  float ramp = 0.0f;
  // Half-width of the band around a sphere's boundary in which shell points estimate the area
  // of its part of the union's boundary outside the body (model units).
  float band = 0.0f;
  float max_overhang = 0.0f;   // as PolishOptions: shell thickness and overhang bound
  float outside_price = 0.0f;  // samples per unit of outside volume, as PolishOptions
  float first_step = 0.0f;     // how far each sphere moves in the first step (model units)
  uint32_t iterations = 32;    // steps tried, kept or not
  uint64_t seed = 4;           // of the outside shell, as PolishOptions
};

// The objective J = outside_price · V + Σ_i cost(d_i), d_i = min_k(|p_i - c_k| - r_k) over the
// samples p_i (cost: the soft count above), V the volume outside the body estimated on the outside
// shell of polish_spheres (gap_fill.h), and its gradient. Single-threaded, fixed order.
class UnionObjective {
 public:
  // What measure() finds, kept for gradient().
  struct State {
    std::vector<float> gap;         // per sample: d_i within target + ramp, else +inf
    std::vector<uint32_t> nearest;  // per sample: the sphere giving d_i (first on ties), or UINT32_MAX
    std::vector<uint32_t> inside;   // per shell point: spheres holding it
    uint64_t covered = 0;           // samples with d_i <= epsilon
    double volume = 0.0;            // V (model units³)
    double objective = 0.0;         // J
  };

  // `samples` must outlive the objective. `shell`: outside_shell(samples, max(options.max_overhang,
  // 1e-6), options.seed) when the caller has it (the same result; like `samples`, it must outlive
  // the objective); null: built here.
  UnionObjective(const CoverageSamples& samples, const UnionDescentOptions& options,
                 const OutsideShell* shell = nullptr);
  ~UnionObjective();
  UnionObjective(const UnionObjective&) = delete;
  UnionObjective& operator=(const UnionObjective&) = delete;

  // Measures `spheres` into `state`.
  void measure(std::span<const Sphere> spheres, State& state) const;
  // ∂J per sphere (x, y, z: centre, w: radius) at `state` (= measure(spheres)), and its
  // outside-volume part ∂V: a sample's cost moves only its nearest sphere (∂d/∂r = -1,
  // ∂d/∂c = (c - p)/|c - p|); ∂V/∂r_k is the area of the part of k's boundary that lies on the
  // union's boundary outside the body and ∂V/∂c_k the integral of its outward normal, both
  // estimated from the shell points within `band` of k's boundary that no other sphere holds.
  void gradient(std::span<const Sphere> spheres, const State& state, std::vector<glm::vec4>& objective,
                std::vector<glm::vec4>& volume) const;

 private:
  struct Grids;
  const CoverageSamples& samples_;
  UnionDescentOptions options_;
  OutsideShell built_;          // the shell when the caller gave none
  const OutsideShell& shell_;   // the caller's or built_
  std::unique_ptr<Grids> grids_;
};

struct UnionDescentStats {
  uint32_t steps = 0;             // steps kept
  uint32_t moved = 0;             // spheres whose centre or radius changed
  double objective_before = 0.0;  // J
  double objective_after = 0.0;
  double coverage_before = 0.0;   // share of samples within epsilon
  double coverage_after = 0.0;
  double outside_before = 0.0;    // V (model units³)
  double outside_after = 0.0;
};

// Descends J: a step moves each sphere by `step` along -∂J of its own (centre, radius); it is
// kept when the measured J falls, and the step then grows by a quarter, else it halves. Each
// sphere keeps what polish_spheres keeps: its centre inside the body (a move shorter than its
// depth; a sphere whose centre is outside does not move), its overhang bound r - dist(c, surface)
// of entry (the radius is clipped to it) and at least one defining point inside (else it keeps
// its place in that step); at the end, defining points a moved sphere left outside leave its
// definition. J never rises (the plain count within epsilon may fall: a sample covered just
// within epsilon costs nearly as much as one just beyond). Deterministic. Errors: samples on
// triangles the query's mesh does not have, a ramp or band that is not > 0. `shell` as for
// UnionObjective.
Result<UnionDescentStats> descend_union(const MeshQuery& query, const CoverageSamples& samples,
                                        const UnionDescentOptions& options, SphereSet& set,
                                        const OutsideShell* shell = nullptr);

}  // namespace spherig
