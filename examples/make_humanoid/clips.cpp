// Clip authoring. Contact clips: a T-pose-to-approach blend (per-joint slerp), then IK frames
// that drive the hands or forearms onto the body. Contact targets come from the implicit body:
// a palm's rest surface point, carried rigidly by the hand bone, is placed a few millimetres
// past the surface it must touch, so the skins really meet (or interpenetrate slightly).
#include "make_humanoid/clips.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "make_humanoid/two_bone_ik.h"

namespace spherig::humanoid {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
// How far past the touching point each contact is driven (metres).
constexpr double kPenetration = 0.004;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

glm::dquat axis_angle(double angle, const glm::dvec3& axis) { return glm::angleAxis(angle, axis); }

Pose blend(const Pose& a, const Pose& b, double t) {
  Pose p = a;
  for (size_t j = 0; j < p.rotations.size(); ++j) p.rotations[j] = glm::normalize(glm::slerp(a.rotations[j], b.rotations[j], t));
  p.root_translation = glm::mix(a.root_translation, b.root_translation, t);
  return p;
}

// Keeps every quaternion key in the hemisphere of the previous key, so LINEAR interpolation
// of the stored components takes the short way.
void make_hemisphere_consistent(Clip& clip) {
  for (size_t f = 1; f < clip.frames.size(); ++f)
    for (size_t j = 0; j < clip.frames[f].rotations.size(); ++j)
      if (glm::dot(clip.frames[f].rotations[j], clip.frames[f - 1].rotations[j]) < 0.0)
        clip.frames[f].rotations[j] = -clip.frames[f].rotations[j];
}

Clip sample(const std::string& name, double duration, int key_frame, const auto& pose_at) {
  Clip clip;
  clip.name = name;
  clip.key_frame = key_frame;
  const int frames = int(std::lround(duration * kClipFps));
  for (int i = 0; i <= frames; ++i) clip.frames.push_back(pose_at(i));
  make_hemisphere_consistent(clip);
  return clip;
}

// Rest-pose point in the middle of a palm's surface (palm side, -Y).
glm::dvec3 palm_point(const Skeleton& skeleton, const BodyShape& shape, int side) {
  const glm::dvec3 centre = skeleton.rest_positions[arm_chain(side)[3]] + glm::dvec3(0.085 * side, 0.0, 0.0);
  return shape.surface_along(centre, {0.0, -1.0, 0.0}, 0.1);
}

// Solves one arm so the palm's rest point lands on `palm_target` with hand rotation `hand`.
void place_palm(const Skeleton& skeleton, const BodyShape& shape, int side, const glm::dvec3& palm_target,
                const glm::dquat& hand, const glm::dvec3& pole, Pose& pose) {
  const glm::dvec3 rest_wrist = skeleton.rest_positions[arm_chain(side)[3]];
  const glm::dvec3 wrist = palm_target - hand * (palm_point(skeleton, shape, side) - rest_wrist);
  solve_arm(skeleton, side, wrist, pole, hand, pose);
}

Clip walk(const Skeleton& skeleton) {
  const Pose rest = rest_pose(skeleton);
  const int period = 36;  // frames per gait cycle (1.2 s); two cycles
  const double leg_length = skeleton.rest_positions[kLeftUpperLeg].y - skeleton.rest_positions[kLeftFoot].y;
  return sample("walk", 2.4, -1, [&](int i) {
    const double phi = 2.0 * kPi * double(i % period) / double(period);
    Pose p = rest;
    const double hip_amplitude = 25.0 * kDeg;
    for (int side : {1, -1}) {
      const double s = side * std::sin(phi);
      const double c = side * std::cos(phi);
      const double thigh = -hip_amplitude * s;                                  // negative: forwards
      const double knee = (5.0 + 50.0 * std::pow(std::max(0.0, c), 2.0)) * kDeg;  // flexed mid-swing
      const double ankle = -0.8 * (thigh + knee);
      const Joint upper = side > 0 ? kLeftUpperLeg : kRightUpperLeg;
      p.rotations[upper] = axis_angle(thigh, {1, 0, 0});
      p.rotations[upper + 1] = axis_angle(knee, {1, 0, 0});
      p.rotations[upper + 2] = axis_angle(ankle, {1, 0, 0});
      // Arms hang 25 degrees off the body and swing against the leg of their side.
      const auto arm = arm_chain(side);
      p.rotations[arm[1]] = axis_angle(20.0 * kDeg * s, {1, 0, 0}) * axis_angle(-side * 65.0 * kDeg, {0, 0, 1});
      p.rotations[arm[2]] = axis_angle((20.0 + 8.0 * std::sin(phi) * side) * kDeg, {0, -double(side), 0});
    }
    p.rotations[kChest] = axis_angle(-5.0 * kDeg * std::sin(phi), {0, 1, 0});
    p.rotations[kSpine] = axis_angle(2.0 * kDeg * std::sin(phi), {0, 1, 0});
    // Lower the hips as the legs spread, so the stance foot stays near the floor.
    p.root_translation.y -= leg_length * (1.0 - std::cos(hip_amplitude * std::sin(phi)));
    return p;
  });
}

Clip clap(const Skeleton& skeleton, const BodyShape& shape) {
  const Pose rest = rest_pose(skeleton);
  const double height = 1.22, depth = 0.33, apart = 0.15;
  auto hands_at = [&](double half_gap) {
    Pose p = rest;
    for (int side : {1, -1}) {
      const glm::dquat hand = hand_rotation(side, {0.0, 0.35, 1.0}, {-double(side), 0.0, 0.0});
      place_palm(skeleton, shape, side, {side * half_gap, height, depth}, hand, {0.6 * side, -1.0, -0.3}, p);
    }
    return p;
  };
  const Pose open = hands_at(apart);
  // Three claps, at 1.3 s, 1.9 s and 2.5 s (frames 39, 57, 75).
  return sample("clap", 3.0, 39, [&](int i) {
    const double t = i / kClipFps;
    if (t <= 0.8) return blend(rest, open, smoothstep(t / 0.8));
    if (t <= 1.0 || t >= 2.8) return open;
    const double closed = 0.5 - 0.5 * std::cos(2.0 * kPi * (t - 1.0) / 0.6);
    return hands_at(apart + (-0.5 * kPenetration - apart) * closed);
  });
}

Clip hands_on_hips(const Skeleton& skeleton, const BodyShape& shape) {
  const Pose rest = rest_pose(skeleton);
  auto hands_at = [&](double offset) {
    Pose p = rest;
    for (int side : {1, -1}) {
      const glm::dvec3 hip = shape.surface_along({0.0, 1.0, 0.0}, {double(side), 0.0, 0.0}, 0.4);
      const glm::dvec3 n = shape.normal(hip);
      const glm::dquat hand = hand_rotation(side, glm::dvec3(0.0, -0.5, 1.0), -n);
      place_palm(skeleton, shape, side, hip + offset * n, hand, {double(side), -0.2, -0.6}, p);
    }
    return p;
  };
  const double approach = 0.06;
  const Pose near = hands_at(approach);
  return sample("hands_on_hips", 2.5, 60, [&](int i) {
    const double t = i / kClipFps;
    if (t <= 1.0) return blend(rest, near, smoothstep(t));
    return hands_at(approach + (-kPenetration - approach) * smoothstep((t - 1.0) / 0.4));
  });
}

// Closest points of the segments [p0, p1] and [q0, q1]: parameters (s, t) in [0, 1].
std::pair<double, double> closest_segment_params(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& q0,
                                                 const glm::dvec3& q1) {
  const glm::dvec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  const double c = glm::dot(d1, r), b = glm::dot(d1, d2);
  const double denom = a * e - b * b;
  double s = denom > 1e-14 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return {s, t};
}

Clip cross_arms(const Skeleton& skeleton, const BodyShape& shape) {
  const Pose rest = rest_pose(skeleton);
  const auto& r = skeleton.rest_positions;
  // Forearm j's skin distance from its axis at parameter u, towards model direction `dir`.
  auto forearm_radius = [&](const Pose& p, int side, double u, const glm::dvec3& dir) {
    const auto chain = arm_chain(side);
    const auto g = global_transforms(skeleton, p);
    const glm::dvec3 rest_dir = glm::inverse(glm::quat_cast(glm::dmat3(g[chain[2]]))) * dir;
    const glm::dvec3 axis = glm::mix(r[chain[2]], r[chain[3]], u);
    return glm::distance(axis, shape.surface_along(axis, rest_dir, 0.1));
  };
  // Left forearm on top of the right one; `lift` raises the left wrist further.
  auto arms_at = [&](double delta, double lift) {
    Pose p = rest;
    for (int side : {1, -1}) {
      const double up = side > 0 ? delta + lift : -delta;
      solve_arm(skeleton, side, {-0.12 * side, 1.20 + up, 0.25}, {double(side), -0.6, -0.3}, std::nullopt, p);
    }
    return p;
  };
  // Gap between the forearm skins along the common perpendicular of their axes.
  auto gap = [&](const Pose& p) {
    const auto g = global_transforms(skeleton, p);
    const glm::dvec3 le(g[kLeftLowerArm][3]), lw(g[kLeftHand][3]), re(g[kRightLowerArm][3]), rw(g[kRightHand][3]);
    const auto [s, t] = closest_segment_params(le, lw, re, rw);
    const glm::dvec3 pl = glm::mix(le, lw, s), pr = glm::mix(re, rw, t);
    const glm::dvec3 d = glm::normalize(pr - pl);
    return glm::distance(pl, pr) - forearm_radius(p, 1, s, d) - forearm_radius(p, -1, t, -d);
  };
  // Bisection for the separation at which the skins overlap by kPenetration.
  double lo = 0.0, hi = 0.15;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (gap(arms_at(mid, 0.0)) < -kPenetration ? lo : hi) = mid;
  }
  const double delta = 0.5 * (lo + hi);
  const double lift = 0.10;
  const Pose near = arms_at(delta, lift);
  return sample("cross_arms", 2.5, 60, [&](int i) {
    const double t = i / kClipFps;
    if (t <= 1.0) return blend(rest, near, smoothstep(t));
    return arms_at(delta, lift * (1.0 - smoothstep((t - 1.0) / 0.5)));
  });
}

}  // namespace

std::vector<Clip> make_clips(const Skeleton& skeleton, const BodyShape& shape) {
  std::vector<Clip> clips;
  clips.push_back(walk(skeleton));
  clips.push_back(clap(skeleton, shape));
  clips.push_back(hands_on_hips(skeleton, shape));
  clips.push_back(cross_arms(skeleton, shape));
  return clips;
}

}  // namespace spherig::humanoid
