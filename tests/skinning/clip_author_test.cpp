// The authored contact clips really bring the named parts into contact on every humanoid at
// hand: at each clip's key frame the exact triangle-level test (exact_contact.h, τ = 0.5 % of
// the rest diagonal as in METRICS.md) finds the named regions touching and their surfaces
// crossing, and at the first frame it finds them apart. Checked on data/humanoid.glb (authored
// clips and, for comparison, its hand-made ones), CesiumMan, and the MakeHuman characters
// (classic files, MPFB2 game_engine and default rigs); absent data skips.
#include "spherig/clip_author.h"

#include <cmath>
#include <filesystem>
#include <memory>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "skinning/makehuman_data.h"
#include "spherig/character_fit.h"
#include "spherig/exact_contact.h"
#include "spherig/gltf_loader.h"
#include "spherig/makehuman_import.h"
#include "spherig/pose_sampler.h"
#include "spherig/regions.h"
#include "spherig/skinning.h"

namespace spherig {
namespace {

// Contact at a clip time: for each region of `a`, does some region of `b` touch it?
struct ContactCheck {
  bool touching = true;     // every region of a touches some region of b (τ contact)
  bool penetrating = true;  // ... with crossing surfaces
  bool any = false;         // some pair touches
};

class Checker {
 public:
  explicit Checker(const Character& ch) : ch_(ch), pose_(make_pose(ch)) {
    character_regions(ch, map_, labels_);
    sample_pose(ch, nullptr, 0.0f, TimeWrap::kClamp, pose_);
    const TriangleMesh rest = skinned_mesh(ch, pose_.skinning);
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& p : rest.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    auto q = ExactContactQuery::create(rest, labels_, 0.005f * glm::distance(lo, hi));
    EXPECT_TRUE(q.ok());
    query_ = std::make_unique<ExactContactQuery>(std::move(q).value());
  }

  uint32_t region(const std::string& name) const {
    for (size_t r = 0; r < map_.regions.size(); ++r)
      if (map_.regions[r].name == name) return uint32_t(r);
    ADD_FAILURE() << "no region " << name;
    return 0;
  }

  ContactCheck check(const Clip& clip, float time, const std::vector<std::string>& a, const std::vector<std::string>& b) {
    sample_pose(ch_, &clip, time, TimeWrap::kClamp, pose_);
    std::vector<glm::vec3> pos(ch_.vertex_count());
    skin_positions(ch_, pose_.skinning, pos);
    EXPECT_TRUE(query_->update(pos).ok());
    ContactCheck out;
    for (const std::string& ra : a) {
      bool touch = false, cross = false;
      for (const std::string& rb : b) {
        const RegionPair pair{region(ra), region(rb)};
        ExactPairContact c;
        EXPECT_TRUE(query_->query({&pair, 1}, {&c, 1}).ok());
        touch = touch || c.contact;
        cross = cross || c.penetrating();
      }
      out.touching = out.touching && touch;
      out.penetrating = out.penetrating && cross;
      out.any = out.any || touch;
    }
    return out;
  }

 private:
  const Character& ch_;
  Pose pose_;
  RegionMap map_;
  std::vector<uint32_t> labels_;
  std::unique_ptr<ExactContactQuery> query_;
};

void expect_authored_contacts(const Character& ch, const std::string& what) {
  auto clips = author_clips(ch);
  ASSERT_TRUE(clips.ok()) << what << ": " << clips.error().message;
  ASSERT_EQ(clips.value().size(), 4u);
  EXPECT_EQ(clips.value()[0].clip.name, "walk");
  EXPECT_NEAR(clips.value()[0].clip.duration, 2.4f, 1e-5f);
  Checker checker(ch);
  for (size_t k = 1; k < 4; ++k) {
    const AuthoredClip& a = clips.value()[k];
    SCOPED_TRACE(what + " " + a.clip.name);
    ASSERT_GT(a.key_time, 0.0f);
    ASSERT_FALSE(a.contact.regions_a.empty());
    const ContactCheck key = checker.check(a.clip, a.key_time, a.contact.regions_a, a.contact.regions_b);
    EXPECT_TRUE(key.touching);
    EXPECT_TRUE(key.penetrating);
    const ContactCheck first = checker.check(a.clip, 0.0f, a.contact.regions_a, a.contact.regions_b);
    EXPECT_FALSE(first.any);
  }
}

const std::string kHumanoid = std::string(SPHERIG_DATA_DIR) + "/humanoid.glb";
const std::string kCesiumMan = std::string(SPHERIG_SHARED_DATA_DIR) + "/CesiumMan/CesiumMan.glb";

TEST(ClipAuthor, ContactsHappenOnTheDefaultCharacter) {
  auto ch = load_character(kHumanoid);
  ASSERT_TRUE(ch.ok()) << ch.error().message;
  expect_authored_contacts(ch.value(), "humanoid.glb");
}

// The default character's own hand-made clips (examples/make_humanoid/clips.cpp: key frames
// 39, 60, 60 at 30 fps) pass the same check: the authored clips meet the same standard.
TEST(ClipAuthor, TheDefaultCharactersHandMadeClipsPassTheSameCheck) {
  auto ch = load_character(kHumanoid);
  ASSERT_TRUE(ch.ok());
  Checker checker(ch.value());
  struct Case {
    const char* clip;
    float time;
    std::vector<std::string> a, b;
  };
  for (const Case& c : {Case{"clap", 1.3f, {"left_hand"}, {"right_hand"}},
                        Case{"hands_on_hips", 2.0f, {"left_hand", "right_hand"}, {"torso"}},
                        Case{"cross_arms", 2.0f, {"left_forearm"}, {"right_forearm"}}}) {
    const Clip* clip = nullptr;
    for (const Clip& k : ch.value().clips)
      if (k.name == c.clip) clip = &k;
    ASSERT_NE(clip, nullptr) << c.clip;
    EXPECT_TRUE(checker.check(*clip, c.time, c.a, c.b).touching) << c.clip;
    EXPECT_FALSE(checker.check(*clip, 0.0f, c.a, c.b).any) << c.clip;
  }
}

TEST(ClipAuthor, ContactsHappenOnCesiumMan) {
  if (!std::filesystem::exists(kCesiumMan)) GTEST_SKIP() << kCesiumMan << " absent";
  auto ch = load_character(kCesiumMan);
  ASSERT_TRUE(ch.ok()) << ch.error().message;
  expect_authored_contacts(ch.value(), "CesiumMan");
}

TEST(ClipAuthor, ContactsHappenOnTheClassicMakeHuman) {
  if (!test::have_makehuman()) GTEST_SKIP() << "MakeHuman files absent in " << test::makehuman_dir();
  const std::string d = test::makehuman_dir();
  auto ch = import_makehuman(d + "/base.obj", d + "/default.mhskel", d + "/default_weights.mhw");
  ASSERT_TRUE(ch.ok()) << ch.error().message;
  expect_authored_contacts(ch.value(), "MakeHuman default.mhskel");
}

class ClipAuthorMpfb2 : public ::testing::TestWithParam<const char*> {};

TEST_P(ClipAuthorMpfb2, ContactsHappenOnTheMpfb2Rig) {
  const std::string name = GetParam();
  if (!test::have_mpfb2(name)) GTEST_SKIP() << "MPFB2 rig " << name << " absent in " << test::mpfb2_dir();
  const std::string d = test::mpfb2_dir();
  const std::string obj = std::filesystem::exists(d + "/base.obj") ? d + "/base.obj" : test::makehuman_dir() + "/base.obj";
  if (!std::filesystem::exists(obj)) GTEST_SKIP() << "no base.obj";
  auto ch = import_makehuman(obj, d + "/rig." + name + ".json", d + "/weights." + name + ".json");
  ASSERT_TRUE(ch.ok()) << ch.error().message;
  expect_authored_contacts(ch.value(), "MPFB2 " + name);
}

INSTANTIATE_TEST_SUITE_P(Rigs, ClipAuthorMpfb2, ::testing::Values("game_engine", "default"),
                         [](const ::testing::TestParamInfo<const char*>& rig) { return std::string(rig.param); });

TEST(ClipAuthor, IsDeterministic) {
  auto ch = load_character(kHumanoid);
  ASSERT_TRUE(ch.ok());
  auto a = author_clips(ch.value());
  auto b = author_clips(ch.value());
  ASSERT_TRUE(a.ok() && b.ok());
  for (size_t k = 0; k < a.value().size(); ++k) {
    ASSERT_EQ(a.value()[k].clip.channels.size(), b.value()[k].clip.channels.size());
    for (size_t c = 0; c < a.value()[k].clip.channels.size(); ++c)
      EXPECT_EQ(a.value()[k].clip.channels[c].values, b.value()[k].clip.channels[c].values);
  }
}

TEST(ClipAuthor, RejectsNonHumanoidsAndBadOptions) {
  const std::string fox = std::string(SPHERIG_SHARED_DATA_DIR) + "/Fox/Fox.glb";
  if (std::filesystem::exists(fox)) {
    auto ch = load_character(fox);
    ASSERT_TRUE(ch.ok());
    auto r = author_clips(ch.value());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("humanoid"), std::string::npos) << r.error().message;
  }
  auto h = load_character(kHumanoid);
  ASSERT_TRUE(h.ok());
  ClipAuthorOptions o;
  o.fps = 0.0f;
  EXPECT_FALSE(author_clips(h.value(), o).ok());
}

}  // namespace
}  // namespace spherig
