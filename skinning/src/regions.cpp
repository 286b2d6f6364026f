// Regions from the skeleton, DESIGN.md §2. Names are split into words and matched against the
// vocabularies of common rigs; limb joints without an explicit part name (Mixamo "LeftLeg",
// the glTF samples' "leg_joint_L_2") take the stage after their nearest limb ancestor
// (upper → lower → end), which is how those rigs number their chains.
#include "spherig/regions.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cctype>
#include <map>

namespace spherig {
namespace {

enum class Limb : uint8_t { kNone, kArm, kLeg };

struct JointClass {
  enum class Kind : uint8_t { kUnknown, kTorso, kHead, kLimb } kind = Kind::kUnknown;
  Limb limb = Limb::kNone;
  int stage = -1;  // limb: 0 upper, 1 lower, 2 end; -1 unknown ("arm", "leg")
  Side side = Side::kCenter;
};

// Words that carry no meaning for the part ("mixamorig", "def", "joint", ...).
constexpr std::array kNoiseWords = {"mixamorig", "j", "bip", "bip01", "def", "org", "mch", "b",
                                    "skeleton", "joint", "bone", "bn", "jnt", "c", "armature"};

bool has_prefix_word(const std::vector<std::string>& words, std::initializer_list<const char*> keys) {
  for (const std::string& w : words)
    for (const char* k : keys)
      if (w.starts_with(k)) return true;
  return false;
}

bool joined_contains(const std::string& joined, std::initializer_list<const char*> keys) {
  for (const char* k : keys)
    if (joined.find(k) != std::string::npos) return true;
  return false;
}

JointClass classify_name(std::string_view name) {
  JointClass c;
  std::vector<std::string> words;
  std::string joined;
  for (std::string& w : name_words(name)) {
    if (w == "l" || w == "left") { c.side = Side::kLeft; continue; }
    if (w == "r" || w == "right") { c.side = Side::kRight; continue; }
    if (w.starts_with("left")) { c.side = Side::kLeft; w.erase(0, 4); }
    else if (w.starts_with("right")) { c.side = Side::kRight; w.erase(0, 5); }
    if (w.empty() || std::isdigit(static_cast<unsigned char>(w[0]))) continue;
    if (std::find(kNoiseWords.begin(), kNoiseWords.end(), w) != kNoiseWords.end()) continue;
    joined += w;
    words.push_back(std::move(w));
  }
  const bool sided = c.side != Side::kCenter;
  auto limb = [&](Limb l, int stage) {
    c.kind = JointClass::Kind::kLimb;
    c.limb = l;
    c.stage = stage;
    return c;
  };
  // Order matters: end parts before "arm"/"leg", compounds before their parts.
  if (has_prefix_word(words, {"hand", "wrist", "finger", "thumb", "index", "middle", "ring", "pinky",
                              "little", "metacarpal", "palm", "carpal"}))
    return limb(Limb::kArm, 2);
  if (joined_contains(joined, {"forearm", "lowerarm", "loarm"}) || has_prefix_word(words, {"elbow", "ulna"}))
    return limb(Limb::kArm, 1);
  if (joined_contains(joined, {"upperarm", "uparm"}) || has_prefix_word(words, {"humerus", "shldr"}))
    return limb(Limb::kArm, 0);
  if (has_prefix_word(words, {"shoulder", "clavicle", "collar", "scapula"})) {
    c.kind = JointClass::Kind::kTorso;
    return c;
  }
  if (has_prefix_word(words, {"foot", "ankle", "toe", "ball", "heel"})) return limb(Limb::kLeg, 2);
  if (joined_contains(joined, {"lowerleg", "loleg"}) || has_prefix_word(words, {"shin", "calf", "knee", "crus"}))
    return limb(Limb::kLeg, 1);
  if (joined_contains(joined, {"upperleg", "upleg"}) || has_prefix_word(words, {"thigh", "femur"}) ||
      (sided && has_prefix_word(words, {"hip"})))
    return limb(Limb::kLeg, 0);
  if (has_prefix_word(words, {"arm"})) return limb(Limb::kArm, -1);
  if (has_prefix_word(words, {"leg"})) return limb(Limb::kLeg, -1);
  if (has_prefix_word(words, {"hip", "pelvis", "spine", "chest", "abdomen", "torso", "waist", "belly",
                              "breast", "pectoral", "trunk", "lumbar", "thorax", "back"})) {
    c.kind = JointClass::Kind::kTorso;
    return c;
  }
  if (has_prefix_word(words, {"neck", "head", "jaw", "eye", "skull", "face", "nose", "ear", "tongue",
                              "teeth", "brow", "lip", "cheek", "oculi", "orbicularis", "levator", "oris",
                              "temporalis", "risorius", "mouth", "chin"})) {
    c.kind = JointClass::Kind::kHead;
    return c;
  }
  return c;
}

constexpr std::array<BodyPart, 3> kArmParts = {BodyPart::kUpperArm, BodyPart::kForearm, BodyPart::kHand};
constexpr std::array<BodyPart, 3> kLegParts = {BodyPart::kThigh, BodyPart::kShin, BodyPart::kFoot};

std::string part_name(BodyPart part, Side side) {
  static const char* const kNames[] = {"torso", "head", "upper_arm", "forearm", "hand", "thigh", "shin", "foot", "chain"};
  std::string prefix = side == Side::kLeft ? "left_" : side == Side::kRight ? "right_" : "";
  return prefix + kNames[static_cast<int>(part)];
}

}  // namespace

std::vector<std::string> name_words(std::string_view name) {
  std::vector<std::string> words;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) words.push_back(std::move(cur));
    cur.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char ch = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(ch)) { flush(); continue; }
    if (!cur.empty()) {
      const unsigned char prev = static_cast<unsigned char>(name[i - 1]);
      const bool case_up = std::islower(prev) && std::isupper(ch);
      const bool digit_change = bool(std::isdigit(prev)) != bool(std::isdigit(ch));
      if (case_up || digit_change) flush();
    }
    cur.push_back(static_cast<char>(std::tolower(ch)));
  }
  flush();
  return words;
}

RegionMap classify_joints(std::span<const std::string> names, std::span<const int32_t> parents) {
  assert(names.size() == parents.size());
  const size_t n = names.size();
  std::vector<JointClass> cls(n);
  for (size_t j = 0; j < n; ++j) cls[j] = classify_name(names[j]);

  // Limb stages from the nearest limb ancestor of the same limb and side.
  for (size_t j = 0; j < n; ++j) {
    JointClass& c = cls[j];
    if (c.kind != JointClass::Kind::kLimb || c.stage >= 0) continue;
    int stage = 0;
    for (int32_t a = parents[j]; a >= 0; a = parents[a]) {
      const JointClass& ac = cls[a];
      if (ac.kind == JointClass::Kind::kLimb && ac.limb == c.limb && ac.side == c.side) {
        stage = std::min(ac.stage + 1, 2);
        break;
      }
    }
    c.stage = stage;
  }
  // Unnamed joints: children of a recognised non-torso joint inherit it; ancestors of the first
  // torso joint (armature roots) join the torso; the rest start bone chains below.
  std::vector<int32_t> chain_of(n, -1);
  for (size_t j = 0; j < n; ++j) {
    if (cls[j].kind != JointClass::Kind::kUnknown) continue;
    const int32_t p = parents[j];
    if (p >= 0 && chain_of[p] >= 0) { chain_of[j] = chain_of[p]; continue; }
    if (p >= 0 && cls[p].kind != JointClass::Kind::kUnknown && cls[p].kind != JointClass::Kind::kTorso) {
      cls[j] = cls[p];
      continue;
    }
    chain_of[j] = int32_t(j);
  }
  // A chain that is an ancestor of a torso joint is the armature root: torso.
  for (size_t j = 0; j < n; ++j) {
    if (cls[j].kind != JointClass::Kind::kTorso) continue;
    for (int32_t a = parents[j]; a >= 0; a = parents[a])
      if (chain_of[a] >= 0) { chain_of[a] = -1; cls[a].kind = JointClass::Kind::kTorso; }
  }
  // Chains below a joint with several children split into one chain per child branch.
  std::vector<int> child_count(n, 0);
  for (size_t j = 0; j < n; ++j)
    if (parents[j] >= 0) ++child_count[parents[j]];
  for (size_t j = 0; j < n; ++j) {
    if (chain_of[j] < 0 || chain_of[j] == int32_t(j)) continue;
    const int32_t p = parents[j];
    if (child_count[p] > 1) chain_of[j] = int32_t(j);
    else chain_of[j] = chain_of[p];
  }

  // Region table: humanoid parts in fixed order, created when some joint maps to them.
  RegionMap map;
  map.joint_region.assign(n, 0);
  std::map<std::pair<int, int>, uint32_t> part_region;  // (part, side) -> region
  std::map<int32_t, uint32_t> chain_region;            // chain root joint -> region
  auto part_of = [&](const JointClass& c) -> std::pair<BodyPart, Side> {
    switch (c.kind) {
      case JointClass::Kind::kTorso: return {BodyPart::kTorso, Side::kCenter};
      case JointClass::Kind::kHead: return {BodyPart::kHead, Side::kCenter};
      case JointClass::Kind::kLimb:
        return {(c.limb == Limb::kArm ? kArmParts : kLegParts)[c.stage], c.side};
      default: return {BodyPart::kChain, Side::kCenter};
    }
  };
  const std::array<Side, 3> kSides = {Side::kCenter, Side::kLeft, Side::kRight};
  for (int part = 0; part < int(BodyPart::kChain); ++part)
    for (Side side : kSides)
      for (size_t j = 0; j < n; ++j) {
        if (chain_of[j] >= 0) continue;
        const auto [jp, js] = part_of(cls[j]);
        if (int(jp) != part || js != side) continue;
        if (part_region.try_emplace({part, int(side)}, uint32_t(map.regions.size())).second)
          map.regions.push_back({part_name(jp, js), jp, js, uint32_t(j), -1});
        break;
      }
  for (size_t j = 0; j < n; ++j) {
    if (chain_of[j] >= 0) {
      auto [it, added] = chain_region.try_emplace(chain_of[j], uint32_t(map.regions.size()));
      if (added) map.regions.push_back({"chain_" + names[chain_of[j]], BodyPart::kChain, Side::kCenter, uint32_t(j), -1});
      map.joint_region[j] = it->second;
    } else {
      const auto [jp, js] = part_of(cls[j]);
      map.joint_region[j] = part_region.at({int(jp), int(js)});
    }
  }
  // first_joint: the region's joint closest to the root; parent region from its parent.
  for (size_t r = 0; r < map.regions.size(); ++r) {
    Region& reg = map.regions[r];
    for (size_t j = 0; j < n; ++j)
      if (map.joint_region[j] == r) {
        const bool parent_outside = parents[j] < 0 || map.joint_region[parents[j]] != r;
        if (parent_outside) { reg.first_joint = uint32_t(j); break; }
      }
    const int32_t p = parents[reg.first_joint];
    reg.parent = p >= 0 ? int32_t(map.joint_region[p]) : -1;
  }
  auto has = [&](BodyPart part, Side side) { return part_region.count({int(part), int(side)}) > 0; };
  map.humanoid = has(BodyPart::kTorso, Side::kCenter) && has(BodyPart::kHead, Side::kCenter);
  for (Side side : {Side::kLeft, Side::kRight})
    for (BodyPart part : {BodyPart::kUpperArm, BodyPart::kForearm, BodyPart::kThigh, BodyPart::kShin})
      map.humanoid = map.humanoid && has(part, side);
  return map;
}

std::vector<uint32_t> label_triangles(std::span<const glm::uvec3> triangles, uint32_t influences,
                                      std::span<const uint16_t> joints, std::span<const float> weights,
                                      std::span<const uint32_t> slot_node, const RegionMap& map) {
  std::vector<uint32_t> labels(triangles.size(), 0);
  std::vector<float> score(map.regions.size(), 0.0f);
  for (size_t t = 0; t < triangles.size(); ++t) {
    std::fill(score.begin(), score.end(), 0.0f);
    for (uint32_t v : {triangles[t].x, triangles[t].y, triangles[t].z})
      for (uint32_t k = 0; k < influences; ++k) {
        const size_t i = size_t(v) * influences + k;
        assert(i < joints.size() && joints[i] < slot_node.size());
        score[map.joint_region[slot_node[joints[i]]]] += weights[i];
      }
    labels[t] = uint32_t(std::max_element(score.begin(), score.end()) - score.begin());
  }
  return labels;
}

}  // namespace spherig
