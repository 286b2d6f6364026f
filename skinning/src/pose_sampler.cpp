// Clip sampling per glTF 2.0 Appendix C (interpolation): STEP holds, LINEAR lerps and slerps
// rotations along the shorter arc, CUBICSPLINE is the cubic Hermite spline whose tangents are
// scaled by the key interval t_{k+1} - t_k.
#include "spherig/pose_sampler.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace spherig {
namespace {

int width(ChannelPath path) { return path == ChannelPath::kRotation ? 4 : 3; }

// Spherical interpolation along the shorter arc; falls back to normalised lerp when the two
// rotations are nearly equal (sin(theta) ~ 0).
void slerp(const float* a, const float* b_in, float u, float* out) {
  float b[4] = {b_in[0], b_in[1], b_in[2], b_in[3]};
  float d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  if (d < 0.0f) {
    d = -d;
    for (float& x : b) x = -x;
  }
  float wa = 1.0f - u, wb = u;
  if (d < 0.9995f) {
    const float theta = std::acos(d);
    const float s = std::sin(theta);
    wa = std::sin((1.0f - u) * theta) / s;
    wb = std::sin(u * theta) / s;
  }
  float n = 0.0f;
  for (int i = 0; i < 4; ++i) {
    out[i] = wa * a[i] + wb * b[i];
    n += out[i] * out[i];
  }
  n = std::sqrt(n);
  for (int i = 0; i < 4; ++i) out[i] /= n;
}

}  // namespace

void sample_channel(const Channel& channel, float time, float* out) {
  const int w = width(channel.path);
  const size_t keys = channel.times.size();
  assert(keys > 0);
  const bool cubic = channel.interpolation == Interpolation::kCubicSpline;
  const size_t stride = size_t(w) * (cubic ? 3 : 1);
  const size_t value_offset = cubic ? size_t(w) : 0;  // skip the in-tangent
  auto value = [&](size_t k) { return channel.values.data() + k * stride + value_offset; };

  // k: last key with times[k] <= time.
  const auto it = std::upper_bound(channel.times.begin(), channel.times.end(), time);
  if (it == channel.times.begin() || keys == 1 || it == channel.times.end()) {
    const float* v = value(it == channel.times.begin() ? 0 : keys - 1);
    std::copy(v, v + w, out);
    return;
  }
  const size_t k = size_t(it - channel.times.begin()) - 1;
  const float t0 = channel.times[k], t1 = channel.times[k + 1];
  const float dt = t1 - t0;
  const float u = dt > 0.0f ? (time - t0) / dt : 0.0f;
  const float* v0 = value(k);
  const float* v1 = value(k + 1);
  switch (channel.interpolation) {
    case Interpolation::kStep:
      std::copy(v0, v0 + w, out);
      return;
    case Interpolation::kLinear:
      if (channel.path == ChannelPath::kRotation) {
        slerp(v0, v1, u, out);
      } else {
        for (int i = 0; i < w; ++i) out[i] = v0[i] + (v1[i] - v0[i]) * u;
      }
      return;
    case Interpolation::kCubicSpline: {
      const float* out_tangent0 = v0 + w;   // b_k
      const float* in_tangent1 = v1 - w;    // a_{k+1}
      const float u2 = u * u, u3 = u2 * u;
      const float h00 = 2.0f * u3 - 3.0f * u2 + 1.0f;
      const float h10 = u3 - 2.0f * u2 + u;
      const float h01 = -2.0f * u3 + 3.0f * u2;
      const float h11 = u3 - u2;
      for (int i = 0; i < w; ++i)
        out[i] = h00 * v0[i] + h10 * dt * out_tangent0[i] + h01 * v1[i] + h11 * dt * in_tangent1[i];
      if (channel.path == ChannelPath::kRotation) {
        const float n = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
        if (n > 0.0f)
          for (int i = 0; i < 4; ++i) out[i] /= n;
      }
      return;
    }
  }
}

float clip_time(const Clip& clip, float time, TimeWrap wrap) {
  const float end = clip.start + clip.duration;
  if (!(clip.duration > 0.0f) || !std::isfinite(time)) return clip.start;
  if (wrap == TimeWrap::kClamp) return std::clamp(time, clip.start, end);
  float r = std::fmod(time - clip.start, clip.duration);
  if (r < 0.0f) r += clip.duration;
  return clip.start + r;
}

Pose make_pose(const Character& character) {
  Pose pose;
  const size_t n = character.skeleton.nodes.size();
  pose.local.resize(n);
  pose.world.resize(n);
  pose.animated.assign(n, 0);
  pose.skinning.resize(character.slots.size());
  sample_pose(character, nullptr, 0.0f, TimeWrap::kClamp, pose);
  return pose;
}

void sample_pose(const Character& character, const Clip* clip, float time, TimeWrap wrap, Pose& pose) {
  const auto& nodes = character.skeleton.nodes;
  assert(pose.local.size() == nodes.size() && pose.world.size() == nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    pose.local[i] = nodes[i].rest;
    pose.animated[i] = 0;
  }
  if (clip != nullptr) {
    const float t = clip_time(*clip, time, wrap);
    float v[4];
    for (const Channel& ch : clip->channels) {
      assert(ch.node < nodes.size());
      sample_channel(ch, t, v);
      Transform& local = pose.local[ch.node];
      switch (ch.path) {
        case ChannelPath::kTranslation: local.translation = glm::vec3(v[0], v[1], v[2]); break;
        case ChannelPath::kRotation: local.rotation = glm::quat(v[3], v[0], v[1], v[2]); break;
        case ChannelPath::kScale: local.scale = glm::vec3(v[0], v[1], v[2]); break;
      }
      pose.animated[ch.node] = 1;
    }
  }
  update_pose_matrices(character, pose);
}

void update_pose_matrices(const Character& character, Pose& pose) {
  const auto& nodes = character.skeleton.nodes;
  for (size_t i = 0; i < nodes.size(); ++i) {
    const glm::mat4 local = pose.animated[i] ? compose(pose.local[i]) : nodes[i].rest_matrix;
    pose.world[i] = nodes[i].parent < 0 ? local : pose.world[size_t(nodes[i].parent)] * local;
  }
  assert(pose.skinning.size() == character.slots.size());
  for (size_t s = 0; s < character.slots.size(); ++s)
    pose.skinning[s] = pose.world[character.slots[s].node] * character.slots[s].inverse_bind;
}

}  // namespace spherig
