// Clip: one glTF animation restricted to the translation/rotation/scale of skeleton nodes.
// Plain data; sampling lives in pose_sampler.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace spherig {

// How values between two keyframes are computed (glTF sampler.interpolation).
enum class Interpolation : uint8_t {
  kStep,         // hold the earlier key
  kLinear,       // lerp; rotations slerp along the shortest path
  kCubicSpline,  // Hermite with in/out tangents scaled by the key interval (glTF spec, Appendix C)
};

// Which local component of a node a channel drives.
enum class ChannelPath : uint8_t { kTranslation, kRotation, kScale };

// One animated component of one skeleton node.
struct Channel {
  uint32_t node = 0;  // index into Skeleton::nodes (not a glTF node index)
  ChannelPath path = ChannelPath::kTranslation;
  Interpolation interpolation = Interpolation::kLinear;
  // Keyframe times in seconds as stored in the file: finite, non-decreasing, at least one key.
  std::vector<float> times;
  // Per key: 3 floats (translation, scale) or 4 (rotation quaternion x, y, z, w; normalised
  // at load). kCubicSpline stores 3 elements per key in glTF order: in-tangent, value,
  // out-tangent, so values.size() == times.size() * 3 * width.
  std::vector<float> values;
};

// A named animation. Times are on the file's own time axis: a clip may start after 0.
struct Clip {
  std::string name;     // glTF name, or "clip<index>" when the animation is unnamed
  uint32_t source = 0;  // index into the file's animations[]
  float start = 0.0f;   // earliest key time over all channels (seconds)
  float duration = 0.0f;  // latest key time minus start (seconds, >= 0)
  std::vector<Channel> channels;
};

}  // namespace spherig
