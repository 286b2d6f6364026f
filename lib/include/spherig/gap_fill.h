// Closing the gaps the paper's method leaves (DESIGN.md §1.10): surface samples that no sphere
// covers get a sphere of their own, grown from the sample inwards until it touches the surface
// elsewhere, until coverage reaches a target or the sphere budget is spent; and the budget
// itself, enforced by removing the spheres that cover least on their own.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "spherig/mesh.h"
#include "spherig/result.h"
#include "spherig/sphere_set.h"

namespace spherig {

class RayCaster;
class MeshQuery;

// Surface samples (the gap pass's own, not METRICS.md's) with what the pass needs of them.
struct CoverageSamples {
  std::vector<SurfaceSample> samples;
  std::vector<glm::vec3> points;
  std::vector<glm::vec3> normals;   // unit outward triangle normals
  std::vector<uint32_t> regions;    // region label of the sample's triangle
};

// `count` samples drawn with `seed` (uniform by area), with normals and regions.
Result<CoverageSamples> coverage_samples(const TriangleMesh& mesh, std::span<const uint32_t> labels,
                                         uint32_t count, uint64_t seed);

// OK when every sample's triangle is one of `mesh`'s; else an error naming `who`, the triangle
// and the mesh's size (the passes that read samples on a query's mesh check this first).
Status check_samples_on(const CoverageSamples& samples, const TriangleMesh& mesh, const char* who);

struct GapFillOptions {
  float epsilon = 0.0f;             // covered: within epsilon of some sphere (model units)
  float coverage_target = 0.995f;   // stop once this share of samples is covered
  uint32_t max_spheres = 0;         // total budget including existing spheres; 0 = unlimited
  std::span<const uint32_t> region_budget;  // per region label; 0 or absent = unlimited
  uint32_t max_contacts = 16;       // defining points kept per gap sphere
  uint32_t candidates = 800;        // candidate balls per round of the greedy cover
  // Candidates per medial ball: its radius plus each of these (model units, >= 0).
  std::vector<float> inflation = {0.0f};
  // Price of outside volume per unit of depth (1 / model units): a candidate's score is the
  // samples it newly covers minus this times the summed depth below its surface of the
  // samples inside it (times A/n that sum is the volume of its caps outside the body).
  // Weighing coverage share against outside-volume share at w: price = w·A/V. 0 = free.
  float outside_price = 0.0f;
  // Times a seed moves to the sample nearest the middle of the uncovered patch around it,
  // each giving another medial ball (and its inflations) as a candidate.
  uint32_t shifts = 0;
  // Queries on posed copies of the mesh (the same triangles, e.g. skinned clip frames): a
  // medial candidate whose posed_overhang_bound exceeds max_posed_overhang on any of them is
  // shrunk (along its seed's normal, still tangent there) until it does not, and its inflations
  // that would exceed it are dropped. Empty = the rest pose only. Spares are not priced.
  std::span<const MeshQuery> posed;
  float max_posed_overhang = 0.0f;  // model units; used when `posed` is not empty
};

struct GapFillStats {
  double coverage_before = 0.0;  // share of samples covered on entry
  double coverage_after = 0.0;
  uint32_t added = 0;
  uint32_t unfixable = 0;  // uncovered samples whose inward ray found no opposite wall
};

// What close_gaps found that does not depend on the spheres, to share between calls with the
// same samples, caster, query, spares and options (the refill rounds): a sample often seeds
// again. NaN: not yet known.
struct MedialCache {
  std::vector<float> radius;  // medial radius per sample (shrunk for the posed copies, if any)
  std::vector<float> posed;   // that ball's largest posed_overhang_bound over the posed copies
  // Outside-volume price per candidate: sample i's medial ball inflated by inflation[v] at
  // i * inflation.size() + v, then the spares.
  std::vector<float> cost;
};

// How far gap sphere `s`, grown from `touched` (a point of `bind_mesh`), may stick out of
// `posed` (the same triangles, posed) once it follows the touched triangle's frame (edge, in-plane
// normal, face normal) with its radius kept, as the tangent rule of sphere_binding.h moves it:
// r - distance(c', posed surface) for a moved centre c' inside the posed mesh, r + distance when
// outside. No point of the ball is farther outside (a segment from c' crosses the surface at
// least distance(c') from c'). With `posed` built on bind_mesh itself c' = c bit for bit, so it
// is the rest bound r - distance(c) that polish_spheres keeps.
float posed_overhang_bound(const TriangleMesh& bind_mesh, const SurfaceSample& touched, const Sphere& s,
                           const MeshQuery& posed);

// Adds spheres to `set` (appended) by greedy set cover of the uncovered samples. Candidates
// are the `spares` (e.g. the spheres of disk levels that level selection passed over; added
// with their own level and defining points) and the medial balls of uncovered samples p
// (level kGapLevel, method kM1): centre on p's inward normal, the largest radius for which the
// ball stays inside the surface (bisection on `query` distances, capped by half the chord to
// the opposite wall found with `caster`), each also inflated by options.inflation. The
// candidate with the best score (newly covered samples minus its outside-volume price) goes
// first (lazy greedy); candidates whose score is not positive are never added; rounds of new
// candidates follow until the target or the budget is reached. A medial sphere's defining points are p and the covered samples nearest to it (at
// most max_contacts), all inside it: the radius grows to hold them, by less than epsilon.
// `cache` (optional) keeps the medial radii for the next call; results do not depend on it.
Result<GapFillStats> close_gaps(const RayCaster& caster, const MeshQuery& query, const CoverageSamples& samples,
                                const GapFillOptions& options, const SphereSet& spares, SphereSet& set,
                                MedialCache* cache = nullptr);

// Removes spheres until every region is within its budget and the total within max_spheres
// (0 = unlimited), each time the sphere that alone covers the fewest samples (ties: the
// last one in the set); the total budget never removes a region's last sphere (so the total
// can stay above a max_spheres below the number of regions with spheres). Returns how many were removed. Order of the rest is kept.
uint32_t enforce_budget(const CoverageSamples& samples, float epsilon, uint32_t max_spheres,
                        std::span<const uint32_t> region_budget, SphereSet& set);

// Shrinks each sphere in turn (set order) to the smallest radius, about its own centre, that
// keeps its defining points inside and every sample that it alone covers (within epsilon)
// within `keep` (<= epsilon; less leaves a margin for surface between the samples): coverage
// of `samples` stays the same, outside volume only falls. Returns how many shrank.
uint32_t tighten_radii(const TriangleMesh& mesh, const CoverageSamples& samples, float epsilon, float keep,
                       SphereSet& set);

struct PolishOptions {
  float epsilon = 0.0f;        // covered: within epsilon of some sphere (model units)
  // A sphere's overhang bound r - dist(c, surface) (its overhang never exceeds it: a centre
  // inside is r - dist from the farthest outside point) stays within max(this, its own bound
  // on entry); model units.
  float max_overhang = 0.0f;
  // Price of outside volume in samples per unit volume: a move that covers one more sample may
  // add 1 / outside_price of volume outside the body.
  float outside_price = 0.0f;
  float first_step = 0.0f;     // largest step of centre and radius (model units); halved `steps` times
  uint32_t steps = 4;
  uint32_t moves_per_step = 8; // improving moves per sphere and step size, at most
  uint32_t sweeps = 1;         // passes over the whole set (each sphere in set order per pass)
  uint64_t seed = 4;           // of the outside-shell points (below)
  // Posed copies of the mesh (as GapFillOptions::posed): a gap sphere's move also keeps its
  // first defining point (the touched sample its tangent rule follows) inside and its largest
  // posed_overhang_bound within max(max_posed_overhang, its bound on entry). Empty = off.
  std::span<const MeshQuery> posed;
  float max_posed_overhang = 0.0f;  // model units
};

struct PolishStats {
  uint32_t moved = 0;            // spheres whose centre or radius changed
  double coverage_before = 0.0;  // share of samples covered
  double coverage_after = 0.0;
  double outside_before = 0.0;   // estimated volume outside the body (model units³)
  double outside_after = 0.0;
};

// Pattern search over each sphere's centre and radius in turn (set order, `sweeps` passes; steps
// of ±first_step along x, y, z, each with the radius held or changed by ±first_step, and of the
// radius alone; the best move is taken, the step halved when none helps): a move is taken when
// the samples that only this sphere covers gain more than outside_price times the outside volume
// only it holds. The outside volume is estimated on points of a shell of thickness max_overhang around
// the surface: one per sample, offset uniformly in a ball, weighted by the ball's volume over
// the samples within reach (an unbiased volume estimate), outside when it lies on the outer side
// of its nearest sample's triangle. A move keeps at least one of the sphere's defining points
// inside (those a moved sphere leaves outside leave its definition, as in trimming), its centre
// inside the body (a step shorter than the centre's distance to the surface; a sphere whose
// centre is outside does not move) and its overhang bound (that of entry, in every sweep).
// Deterministic. Error: samples on triangles the query's mesh does not have.
// `shell`: the shell this builds, outside_shell(samples, max(options.max_overhang, 1e-6),
// options.seed) (outside_shell.h), when the caller has it already; null: built here.
struct OutsideShell;
Result<PolishStats> polish_spheres(const MeshQuery& query, const CoverageSamples& samples,
                                   const PolishOptions& options, SphereSet& set,
                                   const OutsideShell* shell = nullptr);

// Share of samples within epsilon of some sphere.
double sample_coverage(std::span<const glm::vec3> points, std::span<const FittedSphere> spheres, float epsilon);

}  // namespace spherig
