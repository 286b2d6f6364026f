// BVH reading (the Biovision format as documented by M. Meredith and S. Maddock, "Motion
// capture file formats explained", 2001) and its retargeting by name onto a skeleton whose rest
// frames are not axis-aligned (see bvh_reader.h for the convention).
#include "spherig/bvh_reader.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

#include "spherig/pose_sampler.h"

namespace spherig {
namespace {

struct Token {
  std::string_view text;
  uint32_t line = 0;
};

std::vector<Token> tokenize(std::string_view s) {
  std::vector<Token> out;
  uint32_t line = 1;
  size_t i = 0;
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') { ++line; ++i; continue; }
    if (c == ' ' || c == '\t' || c == '\r') { ++i; continue; }
    size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r' && s[j] != '\n') ++j;
    out.push_back({s.substr(i, j - i), line});
    i = j;
  }
  return out;
}

bool to_float(std::string_view s, float& out) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(out);
}

glm::dquat axis_rotation(char axis, double degrees) {
  const double a = glm::radians(degrees);
  const glm::dvec3 v(axis == 'X', axis == 'Y', axis == 'Z');
  return glm::angleAxis(a, v);
}

}  // namespace

Result<BvhFile> read_bvh(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Error{path + ": cannot open"};
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const std::vector<Token> tok = tokenize(text);
  size_t i = 0;
  auto where = [&](size_t k) { return path + ":" + std::to_string(k < tok.size() ? tok[k].line : (tok.empty() ? 1 : tok.back().line)); };
  auto expect = [&](std::string_view word) -> Status {
    if (i >= tok.size() || tok[i].text != word)
      return Error{where(i) + ": expected \"" + std::string(word) + "\"" + (i < tok.size() ? ", found \"" + std::string(tok[i].text) + "\"" : ", found end of file")};
    ++i;
    return {};
  };
  BvhFile bvh;
  if (auto s = expect("HIERARCHY"); !s) return Error{s.message()};
  std::vector<int32_t> stack;
  bool seen_root = false;
  while (i < tok.size() && tok[i].text != "MOTION") {
    const std::string_view t = tok[i].text;
    if (t == "ROOT" || t == "JOINT" || t == "End") {
      if (t == "ROOT" && seen_root) return Error{where(i) + ": a second ROOT is not supported"};
      if (t != "ROOT" && stack.empty()) return Error{where(i) + ": " + std::string(t) + " outside a joint"};
      if (t == "ROOT") seen_root = true;
      if (i + 1 >= tok.size()) return Error{where(i) + ": joint name missing"};
      BvhJoint j;
      j.name = t == "End" ? "" : std::string(tok[i + 1].text);
      j.parent = stack.empty() ? -1 : stack.back();
      i += 2;
      if (auto s = expect("{"); !s) return Error{s.message()};
      if (auto s = expect("OFFSET"); !s) return Error{s.message()};
      for (int c = 0; c < 3; ++c, ++i)
        if (i >= tok.size() || !to_float(tok[i].text, j.offset[c])) return Error{where(i) + ": bad OFFSET value"};
      if (t != "End") {
        if (auto s = expect("CHANNELS"); !s) return Error{s.message()};
        int count = 0;
        if (i >= tok.size() || std::from_chars(tok[i].text.data(), tok[i].text.data() + tok[i].text.size(), count).ec != std::errc() ||
            count < 0 || count > 6)
          return Error{where(i) + ": bad channel count"};
        ++i;
        j.first_channel = bvh.channel_count;
        for (int c = 0; c < count; ++c, ++i) {
          if (i >= tok.size()) return Error{where(i) + ": channel name missing"};
          const std::string_view ch = tok[i].text;
          const bool ok = ch.size() == 9 && (ch[0] == 'X' || ch[0] == 'Y' || ch[0] == 'Z') &&
                          (ch.substr(1) == "position" || ch.substr(1) == "rotation");
          if (!ok) return Error{where(i) + ": unknown channel \"" + std::string(ch) + "\""};
          j.channels.emplace_back(ch);
        }
        bvh.channel_count += uint32_t(count);
      }
      stack.push_back(int32_t(bvh.joints.size()));
      bvh.joints.push_back(std::move(j));
      continue;
    }
    if (t == "}") {
      if (stack.empty()) return Error{where(i) + ": unbalanced \"}\""};
      stack.pop_back();
      ++i;
      continue;
    }
    return Error{where(i) + ": unexpected \"" + std::string(t) + "\""};
  }
  if (!stack.empty()) return Error{where(i) + ": unclosed joint " + bvh.joints[size_t(stack.back())].name};
  if (bvh.joints.empty()) return Error{where(i) + ": no ROOT"};
  if (auto s = expect("MOTION"); !s) return Error{s.message()};
  if (auto s = expect("Frames:"); !s) return Error{s.message()};
  if (i >= tok.size() || std::from_chars(tok[i].text.data(), tok[i].text.data() + tok[i].text.size(), bvh.frame_count).ec != std::errc() ||
      bvh.frame_count == 0)
    return Error{where(i) + ": bad frame count"};
  ++i;
  if (auto s = expect("Frame"); !s) return Error{s.message()};
  if (auto s = expect("Time:"); !s) return Error{s.message()};
  if (i >= tok.size() || !to_float(tok[i].text, bvh.frame_time) || bvh.frame_time < 0.0f) return Error{where(i) + ": bad frame time"};
  ++i;
  const size_t expected = size_t(bvh.frame_count) * bvh.channel_count;
  if (tok.size() - i != expected)
    return Error{where(i) + ": " + std::to_string(tok.size() - i) + " motion values, expected " + std::to_string(bvh.frame_count) +
                 " frames × " + std::to_string(bvh.channel_count) + " channels"};
  bvh.values.resize(expected);
  for (size_t k = 0; k < expected; ++k, ++i)
    if (!to_float(tok[i].text, bvh.values[k])) return Error{where(i) + ": bad motion value \"" + std::string(tok[i].text) + "\""};
  return bvh;
}

Result<Clip> bvh_clip(const BvhFile& bvh, const Character& ch, const std::string& name, uint32_t* matched) {
  const size_t nodes = ch.skeleton.nodes.size();
  std::map<std::string, uint32_t> node_of;
  for (size_t k = 0; k < nodes; ++k) node_of.emplace(ch.skeleton.nodes[k].name, uint32_t(k));
  std::vector<int32_t> bvh_of_node(nodes, -1);
  uint32_t count = 0;
  for (size_t b = 0; b < bvh.joints.size(); ++b) {
    auto it = node_of.find(bvh.joints[b].name);
    if (bvh.joints[b].name.empty() || it == node_of.end()) continue;
    bvh_of_node[it->second] = int32_t(b);
    ++count;
  }
  if (matched) *matched = count;
  if (count == 0) return Error{"bvh: no joint name of the file matches a node of " + ch.source_path};

  // Z-up when the offsets extend more along Z than along Y.
  double extent_y = 0.0, extent_z = 0.0;
  for (const BvhJoint& j : bvh.joints) {
    extent_y += std::abs(j.offset.y);
    extent_z += std::abs(j.offset.z);
  }
  const bool z_up = extent_z > extent_y;
  const glm::dquat to_y_up = z_up ? glm::angleAxis(-glm::radians(90.0), glm::dvec3(1, 0, 0)) : glm::dquat(1, 0, 0, 0);

  Pose rest = make_pose(ch);
  sample_pose(ch, nullptr, 0.0f, TimeWrap::kClamp, rest);
  std::vector<glm::dquat> rest_world(nodes);
  for (size_t k = 0; k < nodes; ++k) rest_world[k] = glm::normalize(glm::quat_cast(glm::dmat3(glm::mat3(rest.world[k]))));

  Clip clip;
  clip.name = name;
  clip.duration = float(bvh.frame_count - 1) * bvh.frame_time;
  std::vector<Channel> channels(nodes);
  for (size_t k = 0; k < nodes; ++k) {
    channels[k].node = uint32_t(k);
    channels[k].path = ChannelPath::kRotation;
  }
  std::vector<glm::dquat> delta(bvh.joints.size()), world(nodes);
  for (uint32_t fr = 0; fr < bvh.frame_count; ++fr) {
    const float* row = bvh.values.data() + size_t(fr) * bvh.channel_count;
    for (size_t b = 0; b < bvh.joints.size(); ++b) {
      const BvhJoint& j = bvh.joints[b];
      glm::dquat r(1, 0, 0, 0);
      for (size_t c = 0; c < j.channels.size(); ++c)
        if (j.channels[c][1] == 'r') r = r * axis_rotation(j.channels[c][0], row[j.first_channel + c]);
      r = to_y_up * r * glm::conjugate(to_y_up);
      delta[b] = j.parent < 0 ? r : delta[size_t(j.parent)] * r;
    }
    for (size_t k = 0; k < nodes; ++k) {
      const int32_t p = ch.skeleton.nodes[k].parent;
      const glm::dquat parent_world = p < 0 ? glm::dquat(1, 0, 0, 0) : world[size_t(p)];
      if (bvh_of_node[k] >= 0) world[k] = delta[size_t(bvh_of_node[k])] * rest_world[k];
      else world[k] = parent_world * glm::dquat(ch.skeleton.nodes[k].rest.rotation);
      glm::dquat local = glm::normalize(glm::conjugate(parent_world) * world[k]);
      Channel& c = channels[k];
      if (!c.values.empty()) {  // keep consecutive keys in one hemisphere for LINEAR playback
        const glm::dquat prev(c.values[c.values.size() - 1], c.values[c.values.size() - 4], c.values[c.values.size() - 3],
                              c.values[c.values.size() - 2]);
        if (glm::dot(prev, local) < 0.0) local = -local;
      }
      c.times.push_back(float(fr) * bvh.frame_time);
      c.values.insert(c.values.end(), {float(local.x), float(local.y), float(local.z), float(local.w)});
    }
  }
  // Nodes whose rotation never differs from rest need no channel.
  for (Channel& c : channels) {
    const glm::quat r = ch.skeleton.nodes[c.node].rest.rotation;
    bool moves = false;
    for (size_t k = 0; k < c.times.size() && !moves; ++k) {
      const glm::quat q(c.values[4 * k + 3], c.values[4 * k], c.values[4 * k + 1], c.values[4 * k + 2]);
      moves = std::abs(std::abs(glm::dot(q, r)) - 1.0f) > 1e-7f;
    }
    if (moves) clip.channels.push_back(std::move(c));
  }
  return clip;
}

}  // namespace spherig
