// Candidate fits measured on sampled frames of the character's clips (pose_aware_fit.h).
#include "spherig/pose_aware_fit.h"

#include <algorithm>
#include <string>
#include <tuple>

#include "spherig/metrics.h"
#include "spherig/pose_sampler.h"
#include "spherig/skinning.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_refit.h"
#include "spherig/surface_sampling.h"

namespace spherig {
namespace {

constexpr double kRestCoverage = 99.5, kRestHausdorff = 2.5;  // issue 4, % and % of D
constexpr double kPlayCoverage = 99.0, kCoverageDrop = 0.5, kHausdorffRatio = 1.5;  // issue 5

// Frames sampled on `clip`: `frames`, or one when the clip holds a single pose (duration 0: its
// copies would cost a fit and a measure each and change no worst figure or posed bound).
uint32_t frames_on(const Clip& clip, uint32_t frames) { return clip.duration > 0.0f ? frames : 1; }

// Time of sampled frame k of `frames` spread evenly over `clip`, both ends included.
float frame_time(const Clip& clip, uint32_t k, uint32_t frames) {
  return frames > 1 ? clip.start + clip.duration * float(k) / float(frames - 1) : clip.start;
}

// coverage(0.5 %) in % and Hausdorff in % of D of `spheres` on `mesh` at `points`.
Result<std::pair<double, double>> measure(const TriangleMesh& mesh, std::span<const Sphere> spheres, float diagonal,
                                          std::span<const glm::vec3> points) {
  MetricsOptions options;
  options.coverage_epsilons = {0.005f};
  options.volume_points = 0;
  auto m = evaluate_sphere_set(mesh, spheres, diagonal, points, options);
  if (!m) return m.error();
  return std::pair{100.0 * m.value().coverage[0], m.value().percent_of_diagonal(m.value().hausdorff)};
}

// What every candidate is measured on, made once: the rest figures on METRICS.md's own samples
// (issue 4's goals are set on them, and the sampled frames' fewer samples put a 99.6 % rest
// coverage at 99.50 on CesiumMan), then the sampled frames (sampled_poses) at `samples`.
struct MeasuredFrames {
  std::vector<glm::vec3> rest_points;
  std::vector<SurfaceSample> samples;
  std::vector<std::vector<glm::vec3>> poses;
};

// The candidate's figures: rest, then every sampled frame of every clip.
Result<PoseAwareCandidate> evaluate(const Character& character, const CharacterFit& fit, const MeasuredFrames& frames) {
  PoseAwareCandidate c;
  const float diagonal = fit.body.diagonal;
  auto binding = bind_spheres(character.bind_mesh, fit.body.set);
  if (!binding) return binding.error();
  const SphereBinding& b = binding.value();
  TriangleMesh posed = character.bind_mesh;
  auto rest = measure(posed, b.rest, diagonal, frames.rest_points);
  if (!rest) return rest.error();
  std::tie(c.rest_coverage, c.rest_hausdorff) = rest.value();
  c.rest_goals = c.rest_coverage >= kRestCoverage && c.rest_hausdorff <= kRestHausdorff;
  c.worst_coverage = 100.0;
  RefitBuffers buffers(b);
  std::vector<glm::vec3> bound(b.vertices.size()), points(frames.samples.size());
  std::vector<Sphere> spheres(b.sphere_count());
  for (const std::vector<glm::vec3>& positions : frames.poses) {
    posed.positions = positions;
    for (size_t j = 0; j < b.vertices.size(); ++j) bound[j] = posed.positions[b.vertices[j]];
    if (Status s = refit_spheres(b, bound, buffers.state(), spheres); !s) return Error{s.message()};
    evaluate_samples(posed.positions, posed.triangles, frames.samples, points);
    auto frame = measure(posed, spheres, diagonal, points);
    if (!frame) return frame.error();
    c.worst_coverage = std::min(c.worst_coverage, frame.value().first);
    c.worst_hausdorff = std::max(c.worst_hausdorff, frame.value().second);
  }
  c.play_goals = uint32_t(c.worst_coverage >= kPlayCoverage && c.worst_coverage >= c.rest_coverage - kCoverageDrop) +
                 uint32_t(c.worst_hausdorff <= kHausdorffRatio * c.rest_hausdorff);
  return c;
}

// True if `a` is a better choice than `b` (pose_aware_fit.h): rest goals, play goals met, then,
// short of both play goals, the lower worst Hausdorff over rest (a fit that meets every goal is
// not traded for a lower ratio: the earlier candidate, the default's, stays).
bool better(const PoseAwareCandidate& a, const PoseAwareCandidate& b) {
  if (a.rest_goals != b.rest_goals) return a.rest_goals;
  if (a.play_goals != b.play_goals) return a.play_goals > b.play_goals;
  return a.play_goals < 2 && a.worst_hausdorff * b.rest_hausdorff < b.worst_hausdorff * a.rest_hausdorff;
}

}  // namespace

std::vector<std::vector<glm::vec3>> sampled_poses(const Character& character, uint32_t frames_per_clip) {
  std::vector<std::vector<glm::vec3>> out;
  if (frames_per_clip < 2) return out;
  Pose pose = make_pose(character);
  for (const Clip& clip : character.clips)
    for (uint32_t k = 0, n = frames_on(clip, frames_per_clip); k < n; ++k) {
      sample_pose(character, &clip, frame_time(clip, k, n), TimeWrap::kClamp, pose);
      out.emplace_back(character.bind_mesh.positions.size());
      skin_positions(character, pose.skinning, out.back());
    }
  return out;
}

Result<PoseAwareFit> fit_character_in_poses(const Character& character, const CharacterFitOptions& options,
                                            const PoseAwareFitOptions& pose_options) {
  if (pose_options.torso_candidates.empty() || pose_options.posed_overhangs.empty())
    return Error{"pose-aware fit: no candidate"};
  if (pose_options.frames_per_clip < 2) return Error{"pose-aware fit: frames_per_clip must be >= 2"};
  if (pose_options.surface_samples == 0) return Error{"pose-aware fit: surface_samples must be > 0"};
  PoseAwareFit out;
  if (character.clips.empty()) {
    auto fit = fit_character(character, options);
    if (!fit) return fit.error();
    out.fit = std::move(fit).value();
    return out;
  }
  MeasuredFrames frames;
  auto samples = sample_surface(character.bind_mesh, pose_options.surface_samples, MetricsOptions{}.surface_seed);
  if (!samples) return samples.error();
  frames.samples = std::move(samples).value();
  const TriangleMesh& bind = character.bind_mesh;
  auto rest_samples = sample_surface(bind, MetricsOptions{}.surface_samples, MetricsOptions{}.surface_seed);
  if (!rest_samples) return rest_samples.error();
  frames.rest_points.resize(rest_samples.value().size());
  evaluate_samples(bind.positions, bind.triangles, rest_samples.value(), frames.rest_points);
  // The sampled frames' posed meshes: every candidate is measured on them, and those priced on
  // them are fitted against them.
  frames.poses = sampled_poses(character, pose_options.frames_per_clip);
  const size_t count = pose_options.posed_overhangs.size() * pose_options.torso_candidates.size();
  for (size_t i = 0; i < count; ++i) {
    CharacterFitOptions o = options;
    const float limit = pose_options.posed_overhangs[i / pose_options.torso_candidates.size()];
    std::tie(o.torso_per_level, o.body.rays) = pose_options.torso_candidates[i % pose_options.torso_candidates.size()];
    o.body.posed_overhang = limit;
    o.body.posed_positions = limit != 0.0f ? frames.poses : std::vector<std::vector<glm::vec3>>{};
    // The rays are every region's: a candidate the limbs' p does not divide is no candidate.
    if (o.limb_per_level == 0 || o.body.rays % o.limb_per_level != 0) continue;
    // One bar over every candidate: this fit reports within its share.
    if (options.body.progress) {
      const double share = 1.0 / double(count);
      o.body.progress = [&options, share, i](double done) { options.body.progress(share * (double(i) + done)); };
    }
    auto fit = fit_character(character, o);
    if (!fit)
      return Error{"pose-aware fit: candidate torso=" + std::to_string(o.torso_per_level) + " rays " +
                   std::to_string(o.body.rays) + " posed overhang " + std::to_string(limit) + ": " +
                   fit.error().message};
    auto c = evaluate(character, fit.value(), frames);
    if (!c) return c.error();
    c.value().torso_per_level = o.torso_per_level;
    c.value().rays = o.body.rays;
    c.value().posed_overhang = limit;
    if (out.candidates.empty() || better(c.value(), out.candidates[out.chosen])) {
      out.chosen = uint32_t(out.candidates.size());
      out.fit = std::move(fit).value();
    }
    out.candidates.push_back(c.value());
  }
  if (out.candidates.empty())
    return Error{"pose-aware fit: no candidate's rays are divisible by the limbs' " +
                 std::to_string(options.limb_per_level) + " spheres per level"};
  return out;
}

}  // namespace spherig
