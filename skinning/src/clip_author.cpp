// Clip authoring for any humanoid (issue 10). Arms: analytic two-bone IK (law of cosines, the
// elbow in the plane of a pole direction), applied as two world-space "swing" rotations on the
// upper-arm and forearm joints so that twist bones in between ride along. Contacts: bisection
// on the approach parameter against the exact triangle contact of the skinned mesh
// (exact_contact.h), as in the default character's generator (examples/make_humanoid/clips.cpp),
// but with every target taken from this body's own rest-pose skin.
#include "spherig/clip_author.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

#include "spherig/exact_contact.h"
#include "spherig/pose_sampler.h"
#include "spherig/regions.h"
#include "spherig/skinning.h"

namespace spherig {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using Q = glm::dquat;
using V = glm::dvec3;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// The shortest rotation taking direction a onto direction b.
Q between(V a, V b) {
  a = glm::normalize(a);
  b = glm::normalize(b);
  const double d = glm::dot(a, b);
  if (d < -1.0 + 1e-12) {
    V axis = glm::cross(a, V(1, 0, 0));
    if (glm::length(axis) < 1e-6) axis = glm::cross(a, V(0, 1, 0));
    return glm::angleAxis(std::numbers::pi, glm::normalize(axis));
  }
  const V c = glm::cross(a, b);
  return glm::normalize(Q(1.0 + d, c.x, c.y, c.z));
}

// The rotation taking the frame (a0, n0 ⟂ a0) onto (a, n), n made orthogonal to a.
Q frame_rotation(const V& a0, const V& n0, const V& a, const V& n) {
  const V np = glm::normalize(n - glm::dot(n, a) * a);
  const glm::dmat3 f0(a0, n0, glm::cross(a0, n0));
  const glm::dmat3 f(a, np, glm::cross(a, np));
  return glm::normalize(glm::quat_cast(f * glm::transpose(f0)));
}

Q rotation_of(const glm::mat4& m) {
  const glm::dvec3 x(glm::normalize(glm::vec3(m[0]))), y(glm::normalize(glm::vec3(m[1]))),
      z(glm::normalize(glm::vec3(m[2])));
  const glm::dmat3 r(x, y, z);
  return glm::normalize(glm::quat_cast(r));
}

// Arm and leg indices: the character's left and right.
constexpr int kLeft = 0, kRight = 1;

// Everything the clips need to know about one character, measured at rest.
class Body {
 public:
  static Result<Body> create(const Character& ch, const ClipAuthorOptions& options);
  Body(const Character& c, const ClipAuthorOptions& o) : ch(c), options(o) {}

  const Character& ch;
  ClipAuthorOptions options;
  RegionMap regions;
  std::vector<uint32_t> labels;
  uint32_t arm[2][3] = {};  // upper arm, forearm, hand joints (skeleton nodes)
  uint32_t leg[2][3] = {};  // thigh, shin, foot
  uint32_t hand_region[2] = {}, forearm_region[2] = {}, torso_region = 0;
  V up{0, 1, 0}, forward{0, 0, 1}, left{1, 0, 0};
  double height = 1.0, diagonal = 1.0;
  Pose rest;
  TriangleMesh rest_mesh;  // model space
  std::vector<Q> rest_locals;
  // Hand geometry at rest, per side: finger direction, palm normal, palm surface point.
  V fingers0[2], palm_normal0[2], palm_point0[2];

  V position(const Pose& p, uint32_t node) const { return V(p.world[node][3]); }
  V out(int side) const { return side == kLeft ? left : -left; }  // away from the body's midline

  // A pose with every local rotation at rest, ready for world-space edits.
  Pose start() const {
    Pose p = rest;
    std::fill(p.animated.begin(), p.animated.end(), uint8_t(1));
    update_pose_matrices(ch, p);
    return p;
  }

  // Turns node j's world rotation by q (about the joint), children following.
  void rotate_world(Pose& p, uint32_t j, const Q& q) const {
    const int32_t parent = ch.skeleton.nodes[j].parent;
    const Q pw = parent < 0 ? Q(1, 0, 0, 0) : rotation_of(p.world[size_t(parent)]);
    const Q local(p.local[j].rotation);
    p.local[j].rotation = glm::quat(glm::normalize(glm::inverse(pw) * q * pw * local));
    update_pose_matrices(ch, p);
  }

  // Two-bone IK: the hand joint of `side` to `wrist`, elbow towards `pole`.
  void solve_arm(Pose& p, int side, const V& wrist, const V& pole) const {
    const uint32_t s = arm[side][0], e = arm[side][1], w = arm[side][2];
    const V ps = position(p, s), pe = position(p, e), pw = position(p, w);
    const double l1 = glm::distance(ps, pe), l2 = glm::distance(pe, pw);
    const V sw = wrist - ps;
    const double d = std::clamp(glm::length(sw), std::abs(l1 - l2) * 1.001 + 1e-9, (l1 + l2) * 0.999);
    const V u = glm::normalize(sw);
    const V v = glm::normalize(pole - glm::dot(pole, u) * u);
    const double cos_a = std::clamp((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0);
    const V elbow = ps + l1 * (cos_a * u + std::sqrt(1.0 - cos_a * cos_a) * v);
    rotate_world(p, s, between(pe - ps, elbow - ps));
    const V pe2 = position(p, e), pw2 = position(p, w);
    rotate_world(p, e, between(pw2 - pe2, wrist - pe2));
  }

  // The hand's rotation relative to rest, in world space.
  Q hand_delta(const Pose& p, int side) const {
    const uint32_t h = arm[side][2];
    return glm::normalize(rotation_of(p.world[h]) * glm::inverse(rotation_of(rest.world[h])));
  }

  // Puts the palm point of `side` on `palm_target` with fingers along `fingers` and the palm
  // facing `palm_normal`; the elbow bends towards `pole`.
  void place_palm(Pose& p, int side, const V& palm_target, const V& fingers, const V& palm_normal, const V& pole) const {
    const Q delta = frame_rotation(fingers0[side], palm_normal0[side], glm::normalize(fingers), palm_normal);
    const V wrist_rest = position(rest, arm[side][2]);
    solve_arm(p, side, palm_target - delta * (palm_point0[side] - wrist_rest), pole);
    rotate_world(p, arm[side][2], glm::normalize(delta * glm::inverse(hand_delta(p, side))));
  }

  std::vector<Q> locals(const Pose& p) const {
    std::vector<Q> q(p.local.size());
    for (size_t i = 0; i < q.size(); ++i) q[i] = Q(p.local[i].rotation);
    return q;
  }
};

Result<Body> Body::create(const Character& ch, const ClipAuthorOptions& options) {
  if (!(options.fps > 0.0f) || !std::isfinite(options.fps)) return Error{"author_clips: fps must be > 0"};
  Body b(ch, options);
  std::vector<std::string> names;
  std::vector<int32_t> parents;
  for (const SkeletonNode& n : ch.skeleton.nodes) {
    names.push_back(n.name);
    parents.push_back(n.parent);
  }
  b.regions = classify_joints(names, parents);
  if (!b.regions.humanoid) return Error{ch.source_path + ": rig not recognised as humanoid (regions.h)"};
  std::vector<uint32_t> slot_node;
  for (const SkinSlot& s : ch.slots) slot_node.push_back(s.node);
  b.labels = label_triangles(ch.bind_mesh.triangles, ch.influences_per_vertex, ch.joints, ch.weights, slot_node, b.regions);
  auto find = [&](BodyPart part, Side side) -> int32_t {
    for (size_t r = 0; r < b.regions.regions.size(); ++r)
      if (b.regions.regions[r].part == part && b.regions.regions[r].side == side) return int32_t(r);
    return -1;
  };
  const BodyPart arm_parts[3] = {BodyPart::kUpperArm, BodyPart::kForearm, BodyPart::kHand};
  const BodyPart leg_parts[3] = {BodyPart::kThigh, BodyPart::kShin, BodyPart::kFoot};
  for (int side : {kLeft, kRight}) {
    const Side s = side == kLeft ? Side::kLeft : Side::kRight;
    for (int k = 0; k < 3; ++k) {
      const int32_t ra = find(arm_parts[k], s), rl = find(leg_parts[k], s);
      if (ra < 0 || rl < 0) return Error{ch.source_path + ": no " + std::string(side == kLeft ? "left" : "right") + " arm or leg chain"};
      b.arm[side][k] = b.regions.regions[size_t(ra)].first_joint;
      b.leg[side][k] = b.regions.regions[size_t(rl)].first_joint;
    }
    b.hand_region[side] = uint32_t(find(BodyPart::kHand, s));
    b.forearm_region[side] = uint32_t(find(BodyPart::kForearm, s));
  }
  b.torso_region = uint32_t(find(BodyPart::kTorso, Side::kCenter));
  b.rest = make_pose(ch);
  sample_pose(ch, nullptr, 0.0f, TimeWrap::kClamp, b.rest);
  b.rest_mesh = skinned_mesh(ch, b.rest.skinning);
  b.rest_locals = b.locals(b.rest);
  V lo(1e300), hi(-1e300);
  for (const glm::vec3& p : b.rest_mesh.positions) {
    lo = glm::min(lo, V(p));
    hi = glm::max(hi, V(p));
  }
  b.height = hi.y - lo.y;
  b.diagonal = glm::distance(lo, hi);
  // Upright: shoulders well above the hips (a quadruped's "arms" are its front legs).
  for (int side : {kLeft, kRight})
    if (b.position(b.rest, b.arm[side][0]).y - b.position(b.rest, b.leg[side][0]).y < 0.2 * b.height)
      return Error{ch.source_path + ": not an upright humanoid (shoulders not above the hips along +Y)"};

  // Per-region vertex lists (a vertex takes the labels of its triangles).
  std::vector<std::vector<uint32_t>> region_vertices(b.regions.regions.size());
  {
    std::vector<std::vector<uint8_t>> seen(b.regions.regions.size(), std::vector<uint8_t>(ch.vertex_count(), 0));
    for (size_t t = 0; t < ch.bind_mesh.triangles.size(); ++t)
      for (uint32_t v : {ch.bind_mesh.triangles[t].x, ch.bind_mesh.triangles[t].y, ch.bind_mesh.triangles[t].z})
        if (!seen[b.labels[t]][v]) {
          seen[b.labels[t]][v] = 1;
          region_vertices[b.labels[t]].push_back(v);
        }
  }
  auto centroid = [&](uint32_t region) {
    V c(0.0);
    for (uint32_t v : region_vertices[region]) c += V(b.rest_mesh.positions[v]);
    return c / double(std::max<size_t>(1, region_vertices[region].size()));
  };
  // Forward: from the ankles to the feet's centroids, horizontal.
  V fwd(0.0);
  for (int side : {kLeft, kRight}) {
    const int32_t foot = find(BodyPart::kFoot, side == kLeft ? Side::kLeft : Side::kRight);
    fwd += centroid(uint32_t(foot)) - b.position(b.rest, b.leg[side][2]);
  }
  fwd.y = 0.0;
  if (glm::length(fwd) < 1e-9) fwd = V(0, 0, 1);
  b.forward = glm::normalize(fwd);
  b.left = glm::normalize(glm::cross(b.up, b.forward));
  if (glm::dot(b.position(b.rest, b.arm[kLeft][0]) - b.position(b.rest, b.arm[kRight][0]), b.left) < 0.0)
    return Error{ch.source_path + ": the left arm is on the character's right (forward " + std::to_string(b.forward.x) + ", " +
                 std::to_string(b.forward.z) + ")"};

  // Hands: fingers from the wrist to the hand's centroid; palm normal the hand's thinnest
  // direction across the fingers, facing down and in (true for T- and A-poses).
  for (int side : {kLeft, kRight}) {
    const auto& verts = region_vertices[b.hand_region[side]];
    if (verts.size() < 4) return Error{ch.source_path + ": the hand regions have too few vertices"};
    const V wrist = b.position(b.rest, b.arm[side][2]);
    const V c = centroid(b.hand_region[side]);
    const V f = glm::normalize(c - wrist);
    V a = glm::cross(f, b.up);
    if (glm::length(a) < 1e-6) a = glm::cross(f, b.forward);
    a = glm::normalize(a);
    const V bb = glm::cross(f, a);
    double saa = 0, sab = 0, sbb = 0;
    for (uint32_t v : verts) {
      const V d = V(b.rest_mesh.positions[v]) - c;
      const double x = glm::dot(d, a), y = glm::dot(d, bb);
      saa += x * x;
      sab += x * y;
      sbb += y * y;
    }
    // Smaller-eigenvalue eigenvector of [[saa, sab], [sab, sbb]].
    const double theta = 0.5 * std::atan2(2.0 * sab, saa - sbb);  // major axis angle
    V n = -std::sin(theta) * a + std::cos(theta) * bb;
    if (glm::dot(n, -b.up - b.out(side)) < 0.0) n = -n;
    b.fingers0[side] = f;
    b.palm_normal0[side] = glm::normalize(n);
    double best = -1e300;
    for (uint32_t v : verts) {
      const V d = V(b.rest_mesh.positions[v]) - c;
      const double along = glm::dot(d, b.palm_normal0[side]);
      const double score = along - 0.5 * glm::length(d - along * b.palm_normal0[side]);
      if (score > best) {
        best = score;
        b.palm_point0[side] = V(b.rest_mesh.positions[v]);
      }
    }
  }
  return b;
}

// The exact contact of region pairs on a pose's skinned mesh (τ = 0: surfaces crossing).
class Probe {
 public:
  static Result<Probe> create(const Body& body) {
    auto q = ExactContactQuery::create(body.rest_mesh, body.labels, 0.0f);
    if (!q) return q.error();
    return Probe(body, std::move(q).value());
  }
  bool touching(const Pose& p, const std::vector<RegionPair>& pairs) {
    skin_positions(body_->ch, p.skinning, positions_);
    if (!query_.update(positions_)) return false;
    std::vector<ExactPairContact> out(pairs.size());
    if (!query_.query(pairs, out, ExactContactMode::kFirst)) return false;
    for (const auto& c : out)
      if (c.contact) return true;
    return false;
  }

 private:
  Probe(const Body& body, ExactContactQuery q) : body_(&body), query_(std::move(q)), positions_(body.ch.vertex_count()) {}
  const Body* body_;
  ExactContactQuery query_;
  std::vector<glm::vec3> positions_;
};

// The approach parameter at which contact starts: scanning from `hi` (apart) towards `lo` in
// small steps for the first touching pose (a large step could carry thin parts through each
// other), then bisecting that step.
Result<double> first_contact(Probe& probe, const std::vector<RegionPair>& pairs, const auto& pose_at, double lo, double hi,
                             const std::string& what) {
  if (probe.touching(pose_at(hi), pairs)) return Error{what + ": in contact already at the farthest approach"};
  constexpr int kSteps = 48;
  double apart = hi, touch = hi;
  bool found = false;
  for (int i = 1; i <= kSteps && !found; ++i) {
    const double x = hi + (lo - hi) * double(i) / kSteps;
    if (probe.touching(pose_at(x), pairs)) {
      touch = x;
      found = true;
    } else {
      apart = x;
    }
  }
  if (!found) return Error{what + ": no contact even at the closest approach"};
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (touch + apart);
    (probe.touching(pose_at(mid), pairs) ? touch : apart) = mid;
  }
  return 0.5 * (touch + apart);
}

std::vector<Q> blend(const std::vector<Q>& a, const std::vector<Q>& b, double t) {
  std::vector<Q> r(a.size());
  for (size_t i = 0; i < a.size(); ++i) r[i] = glm::normalize(glm::slerp(a[i], b[i], t));
  return r;
}

// Frames (local rotations) to a clip: a LINEAR rotation channel for every node that moves.
Clip to_clip(const Body& body, const std::string& name, const std::vector<std::vector<Q>>& frames) {
  Clip clip;
  clip.name = name;
  clip.duration = float(frames.size() - 1) / body.options.fps;
  for (size_t j = 0; j < body.rest_locals.size(); ++j) {
    bool moves = false;
    // Compared as directions: float-stored unit quaternions are not unit to double precision.
    const Q r = glm::normalize(body.rest_locals[j]);
    for (const auto& f : frames) moves = moves || 1.0 - std::abs(glm::dot(glm::normalize(f[j]), r)) > 1e-12;
    if (!moves) continue;
    Channel c;
    c.node = uint32_t(j);
    c.path = ChannelPath::kRotation;
    Q prev = frames[0][j];
    for (size_t i = 0; i < frames.size(); ++i) {
      Q q = frames[i][j];
      if (glm::dot(q, prev) < 0.0) q = -q;  // one hemisphere: LINEAR takes the short way
      prev = q;
      c.times.push_back(float(i) / body.options.fps);
      c.values.insert(c.values.end(), {float(q.x), float(q.y), float(q.z), float(q.w)});
    }
    clip.channels.push_back(std::move(c));
  }
  return clip;
}

template <typename F>
std::vector<std::vector<Q>> sample(const Body& body, double duration, const F& pose_at_time) {
  std::vector<std::vector<Q>> frames;
  const int n = int(std::lround(duration * body.options.fps));
  for (int i = 0; i <= n; ++i) frames.push_back(pose_at_time(double(i) / body.options.fps));
  return frames;
}

AuthoredClip walk(const Body& b) {
  const double period = 1.2;
  auto pose_at = [&](double t) {
    const double phi = 2.0 * std::numbers::pi * std::fmod(t, period) / period;
    Pose p = b.start();
    for (int side : {kLeft, kRight}) {
      const double sgn = side == kLeft ? 1.0 : -1.0;
      const double s = sgn * std::sin(phi), c = sgn * std::cos(phi);
      const double thigh = -25.0 * kDeg * s;  // negative about `left`: forwards
      const double knee = (5.0 + 50.0 * std::pow(std::max(0.0, c), 2.0)) * kDeg;
      b.rotate_world(p, b.leg[side][0], glm::angleAxis(thigh, b.left));
      b.rotate_world(p, b.leg[side][1], glm::angleAxis(knee, b.left));
      b.rotate_world(p, b.leg[side][2], glm::angleAxis(-0.8 * (thigh + knee), b.left));
      // Arms hang 20° off the body and swing against the leg of their side.
      const V shoulder = b.position(p, b.arm[side][0]), elbow = b.position(p, b.arm[side][1]);
      const V hang = glm::normalize(-std::cos(20.0 * kDeg) * b.up + std::sin(20.0 * kDeg) * b.out(side));
      b.rotate_world(p, b.arm[side][0], between(elbow - shoulder, hang));
      b.rotate_world(p, b.arm[side][0], glm::angleAxis(20.0 * kDeg * s, b.left));
      b.rotate_world(p, b.arm[side][1], glm::angleAxis(-(20.0 + 8.0 * s) * kDeg, b.left));
    }
    return b.locals(p);
  };
  AuthoredClip a;
  a.clip = to_clip(b, "walk", sample(b, 2.0 * period, pose_at));
  return a;
}

std::string names(const Body& b, const std::vector<uint32_t>& regions) {
  std::string s;
  for (uint32_t r : regions) s += (s.empty() ? "" : "+") + b.regions.regions[r].name;
  return s;
}

AuthoredClip contact_clip(const Body& b, const std::string& name, double key_time, double parameter,
                          const std::vector<uint32_t>& a, const std::vector<uint32_t>& c, std::vector<std::vector<Q>> frames) {
  AuthoredClip out;
  out.clip = to_clip(b, name, frames);
  out.key_time = float(key_time);
  out.search_parameter = parameter;
  out.contact.clip = name;
  out.contact.time = float(key_time);
  for (uint32_t r : a) out.contact.regions_a.push_back(b.regions.regions[r].name);
  for (uint32_t r : c) out.contact.regions_b.push_back(b.regions.regions[r].name);
  char buf[200];
  std::snprintf(buf, sizeof buf, " (%s on %s at %.2f s; first contact at approach %.4f = %.2f %% of the height)",
                names(b, a).c_str(), names(b, c).c_str(), key_time, parameter, 100.0 * parameter / b.height);
  out.summary = buf;
  return out;
}

Result<AuthoredClip> clap(const Body& b, Probe& probe) {
  const V mid = 0.5 * (b.position(b.rest, b.arm[kLeft][0]) + b.position(b.rest, b.arm[kRight][0]));
  const V centre = mid - 0.13 * b.height * b.up + 0.2 * b.height * b.forward;
  auto hands_at = [&](double half_gap) {
    Pose p = b.start();
    for (int side : {kLeft, kRight})
      b.place_palm(p, side, centre + half_gap * b.out(side), b.forward + 0.35 * b.up, -b.out(side),
                   0.6 * b.out(side) - b.up - 0.3 * b.forward);
    return p;
  };
  const std::vector<RegionPair> pairs = {{b.hand_region[kLeft], b.hand_region[kRight]}};
  auto g = first_contact(probe, pairs, hands_at, -0.03 * b.height, 0.1 * b.height, b.ch.source_path + ": clap");
  if (!g) return g.error();
  const double key = g.value() - 0.5 * b.options.penetration * b.diagonal;
  const double open = 0.06 * b.height;
  const std::vector<Q> rest = b.rest_locals, apart = b.locals(hands_at(open));
  // Three claps, at 1.3 s, 1.9 s and 2.5 s.
  auto frames = sample(b, 3.0, [&](double t) {
    if (t <= 0.8) return blend(rest, apart, smoothstep(t / 0.8));
    if (t <= 1.0 || t >= 2.8) return apart;
    const double closed = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * (t - 1.0) / 0.6);
    return b.locals(hands_at(open + (key - open) * closed));
  });
  return contact_clip(b, "clap", 1.3, g.value(), {b.hand_region[kLeft]}, {b.hand_region[kRight]}, std::move(frames));
}

Result<AuthoredClip> hands_on_hips(const Body& b, Probe& probe) {
  // Per side the outermost torso skin point a little above the hip joints.
  const V hips = 0.5 * (b.position(b.rest, b.leg[kLeft][0]) + b.position(b.rest, b.leg[kRight][0]));
  const double target_y = hips.y + 0.07 * b.height;
  V hip[2];
  for (int side : {kLeft, kRight}) {
    double best = -1e300;
    for (double band = 0.02; best == -1e300 && band < 0.5; band *= 2.0)
      for (size_t t = 0; t < b.labels.size(); ++t) {
        if (b.labels[t] != b.torso_region) continue;
        for (uint32_t v : {b.ch.bind_mesh.triangles[t].x, b.ch.bind_mesh.triangles[t].y, b.ch.bind_mesh.triangles[t].z}) {
          const V p(b.rest_mesh.positions[v]);
          if (std::abs(p.y - target_y) > band * b.height || std::abs(glm::dot(p - hips, b.forward)) > 0.05 * b.height) continue;
          const double reach = glm::dot(p - hips, b.out(side));
          if (reach > best) {
            best = reach;
            hip[side] = p;
          }
        }
      }
    if (best == -1e300) return Error{b.ch.source_path + ": hands_on_hips: no torso skin near the hips"};
  }
  // offset[side]: the palm point's distance outside the hip point along the side direction.
  auto hands_at = [&](const double offset[2]) {
    Pose p = b.start();
    for (int side : {kLeft, kRight})
      b.place_palm(p, side, hip[side] + offset[side] * b.out(side), b.forward - 0.5 * b.up, -b.out(side),
                   b.out(side) - 0.2 * b.up - 0.6 * b.forward);
    return p;
  };
  // Each hand's first contact, the other hand held away.
  const double away = 0.1 * b.height;
  double first[2] = {0.0, 0.0};
  for (int side : {kLeft, kRight}) {
    const std::vector<RegionPair> pairs = {{b.hand_region[side], b.torso_region}};
    auto o = first_contact(probe, pairs, [&](double x) {
      const double offset[2] = {side == kLeft ? x : away, side == kRight ? x : away};
      return hands_at(offset);
    }, -0.05 * b.height, away, b.ch.source_path + ": hands_on_hips (" + b.regions.regions[b.hand_region[side]].name + ")");
    if (!o) return o.error();
    first[side] = o.value();
  }
  const double approach = 0.06 * b.height;
  auto at = [&](double u) {  // u = 0: approach, 1: the key pose past first contact
    double offset[2];
    for (int side : {kLeft, kRight}) offset[side] = approach + (first[side] - b.options.penetration * b.diagonal - approach) * u;
    return b.locals(hands_at(offset));
  };
  const std::vector<Q> rest = b.rest_locals, near = at(0.0);
  auto frames = sample(b, 2.5, [&](double t) {
    if (t <= 1.0) return blend(rest, near, smoothstep(t));
    return at(smoothstep((t - 1.0) / 0.4));
  });
  return contact_clip(b, "hands_on_hips", 2.0, std::min(first[0], first[1]), {b.hand_region[kLeft], b.hand_region[kRight]}, {b.torso_region},
                      std::move(frames));
}

Result<AuthoredClip> cross_arms(const Body& b, Probe& probe) {
  const V mid = 0.5 * (b.position(b.rest, b.arm[kLeft][0]) + b.position(b.rest, b.arm[kRight][0]));
  const V centre = mid - 0.17 * b.height * b.up + 0.17 * b.height * b.forward;
  // Left forearm over the right one; `lift` raises the left wrist further.
  auto arms_at = [&](double delta, double lift) {
    Pose p = b.start();
    for (int side : {kLeft, kRight}) {
      const double rise = side == kLeft ? delta + lift : -delta;
      b.solve_arm(p, side, centre - 0.07 * b.height * b.out(side) + rise * b.up, b.out(side) - 0.6 * b.up - 0.3 * b.forward);
    }
    return p;
  };
  const std::vector<RegionPair> pairs = {{b.forearm_region[kLeft], b.forearm_region[kRight]}};
  auto d = first_contact(probe, pairs, [&](double x) { return arms_at(x, 0.0); }, 0.0, 0.12 * b.height,
                         b.ch.source_path + ": cross_arms");
  if (!d) return d.error();
  const double key = d.value() - 0.5 * b.options.penetration * b.diagonal;
  const double lift = 0.06 * b.height;
  const std::vector<Q> rest = b.rest_locals, near = b.locals(arms_at(key, lift));
  auto frames = sample(b, 2.5, [&](double t) {
    if (t <= 1.0) return blend(rest, near, smoothstep(t));
    return b.locals(arms_at(key, lift * (1.0 - smoothstep((t - 1.0) / 0.5))));
  });
  return contact_clip(b, "cross_arms", 2.0, d.value(), {b.forearm_region[kLeft]}, {b.forearm_region[kRight]}, std::move(frames));
}

}  // namespace

Result<std::vector<AuthoredClip>> author_clips(const Character& character, const ClipAuthorOptions& options) {
  auto body = Body::create(character, options);
  if (!body) return body.error();
  const Body& b = body.value();
  auto probe = Probe::create(b);
  if (!probe) return probe.error();
  std::vector<AuthoredClip> clips;
  clips.push_back(walk(b));
  for (auto make : {clap, hands_on_hips, cross_arms}) {
    auto c = make(b, probe.value());
    if (!c) return c.error();
    clips.push_back(std::move(c).value());
  }
  return clips;
}

}  // namespace spherig
