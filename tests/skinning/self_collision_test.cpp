// SelfCollision on the default character: the filter leaves parent–child regions out, sphere
// contact per pair equals a brute force over the frame's spheres, every frame of `clap` where the
// exact mesh has the hands touching is a hand–hand sphere contact (issue 6), the default direction
// offsets meet the accuracy goals on every clip, `walk` has no hand–torso contact on either side,
// results repeat bit for bit, the sphere query allocates nothing, and bad input is refused with a
// message.
#include "spherig/self_collision.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/humanoid_fixture.h"
#include "spherig/character_fit.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"
#include "support/allocation_counter.h"

namespace spherig {
namespace {

using Fitted = test::FittedCharacter;

const Fitted& humanoid() { return test::fitted_humanoid(); }

SelfCollision make_collision(const Fitted& f, const SelfCollisionOptions& options = {}) {
  auto s = SelfCollision::create(f.character, f.fit.regions, f.fit.triangle_region, f.sphere_region,
                                 f.fit.sphere_joint, options);
  EXPECT_TRUE(s.ok()) << s.error().message;
  return std::move(s).value();
}

CharacterRefit make_refit(const Fitted& f, float diagonal) {
  CharacterRefitOptions options;
  options.refine.diagonal = diagonal;
  auto r = CharacterRefit::create(f.character, f.fit, options);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return std::move(r).value();
}

uint32_t region_id(const Fitted& f, const std::string& name) {
  for (uint32_t r = 0; r < f.fit.regions.regions.size(); ++r)
    if (f.fit.regions.regions[r].name == name) return r;
  ADD_FAILURE() << "no region " << name;
  return 0;
}

// Index of the pair (a, b) in pairs(), or -1 when the filter does not test it.
int pair_index(const SelfCollision& sc, uint32_t a, uint32_t b) {
  for (size_t i = 0; i < sc.pairs().size(); ++i) {
    const RegionPair& p = sc.pairs()[i];
    if ((p.a == a && p.b == b) || (p.a == b && p.b == a)) return int(i);
  }
  return -1;
}

const Clip& clip_named(const Fitted& f, const std::string& name) {
  for (const Clip& c : f.character.clips)
    if (c.name == name) return c;
  ADD_FAILURE() << "no clip " << name;
  return f.character.clips.at(0);
}

// Frame times at 30 fps (METRICS.md), start to end inclusive.
std::vector<float> frame_times(const Clip& clip) {
  std::vector<float> t;
  const uint32_t n = uint32_t(std::floor(double(clip.duration) * 30.0 + 1e-6)) + 1;
  for (uint32_t k = 0; k < n; ++k) t.push_back(float(double(clip.start) + k / 30.0));
  return t;
}

// One frame: refit + sphere query, full skin + exact query.
void run_frame(CharacterRefit& refit, SelfCollision& sc, const Clip& clip, float t) {
  ASSERT_TRUE(refit.update(&clip, t).ok());
  ASSERT_TRUE(sc.query_spheres(refit.spheres()).ok());
  ASSERT_TRUE(sc.pose_mesh(refit.pose().skinning).ok());
  ASSERT_TRUE(sc.query_exact().ok());
}

TEST(SelfCollision, FilterExcludesParentChildAndSameRegionPairs) {
  const Fitted& f = humanoid();
  const SelfCollision sc = make_collision(f);
  const auto& regions = f.fit.regions.regions;
  uint32_t parented = 0;
  for (uint32_t r = 0; r < regions.size(); ++r) {
    EXPECT_FALSE(sc.filter().allows(r, r));
    if (regions[r].parent < 0) continue;
    ++parented;
    EXPECT_FALSE(sc.filter().allows(r, uint32_t(regions[r].parent))) << regions[r].name;
    EXPECT_EQ(pair_index(sc, r, uint32_t(regions[r].parent)), -1) << regions[r].name;
  }
  EXPECT_GE(parented, 13u);  // humanoid: every region but the torso has a parent
  // Grandparent pairs are tested at the default hop count (hand on shoulder is a real contact).
  EXPECT_GE(pair_index(sc, region_id(f, "left_hand"), region_id(f, "left_upper_arm")), 0);
  EXPECT_GE(pair_index(sc, region_id(f, "left_hand"), region_id(f, "right_hand")), 0);
  // Explicit exclusion removes a pair.
  SelfCollisionOptions options;
  options.exclude = {"left_hand:right_hand"};
  const SelfCollision without = make_collision(f, options);
  EXPECT_EQ(pair_index(without, region_id(f, "left_hand"), region_id(f, "right_hand")), -1);
  EXPECT_EQ(without.pairs().size() + 1, sc.pairs().size());
}

TEST(SelfCollision, SphereContactPerPairEqualsBruteForceOverTheFrameSpheres) {
  const Fitted& f = humanoid();
  SelfCollision sc = make_collision(f);
  CharacterRefit refit = make_refit(f, sc.diagonal());
  uint32_t touching = 0;
  for (const char* name : {"clap", "hands_on_hips", "cross_arms"}) {
    const Clip& clip = clip_named(f, name);
    refit.reset();
    for (float t : frame_times(clip)) {
      ASSERT_TRUE(refit.update(&clip, t).ok());
      ASSERT_TRUE(sc.query_spheres(refit.spheres()).ok());
      const auto spheres = refit.spheres();
      for (size_t i = 0; i < sc.pairs().size(); ++i) {
        const RegionPair& p = sc.pairs()[i];
        bool any = false;
        for (size_t a = 0; a < spheres.size() && !any; ++a)
          for (size_t b = 0; b < spheres.size() && !any; ++b)
            any = f.sphere_region[a] == p.a && f.sphere_region[b] == p.b &&
                  glm::distance(spheres[a].center, spheres[b].center) <= spheres[a].radius + spheres[b].radius;
        EXPECT_EQ(bool(sc.sphere_contact()[i]), any) << name << " t " << t << " pair " << p.a << ":" << p.b;
        touching += any;
      }
    }
  }
  EXPECT_GT(touching, 50u);  // the clips do contain contact
}

// The rest-pose spheres in model space, as the bench calibrates them, with the frames of the
// direction offsets (the rest skinning matrices) and each sphere's slot in them.
struct Rest {
  std::vector<Sphere> spheres;
  std::vector<glm::mat4> frames;
  std::vector<uint32_t> slots;
};
Rest rest_pose(const Fitted& f, float diagonal) {
  CharacterRefit refit = make_refit(f, diagonal);
  EXPECT_TRUE(refit.update(nullptr, 0.0f).ok());
  return {{refit.spheres().begin(), refit.spheres().end()},
          refit.pose().skinning,
          {refit.sphere_slots().begin(), refit.sphere_slots().end()}};
}
std::vector<Sphere> rest_spheres(const Fitted& f, float diagonal) { return rest_pose(f, diagonal).spheres; }
// Gives sc the direction offsets of the rest pose (as spherig bench does); true on success.
bool calibrate_directions(SelfCollision& sc, const Rest& rest) {
  auto table = sc.calibrate(rest.spheres, SurfaceOffset::kDirection, rest.frames, rest.slots);
  EXPECT_TRUE(table.ok()) << table.error().message;
  return table.ok();
}

TEST(SelfCollision, DirectionOffsetContactsEqualTheRuleByBruteForce) {
  const Fitted& f = humanoid();
  SelfCollision sc = make_collision(f);
  const Rest rest = rest_pose(f, sc.diagonal());
  auto table = sc.calibrate(rest.spheres, SurfaceOffset::kDirection, rest.frames, rest.slots);
  ASSERT_TRUE(table.ok()) << table.error().message;
  const uint32_t bins = kContactOffsetGrid * kContactOffsetGrid;
  ASSERT_EQ(table.value().size(), rest.spheres.size() * bins);
  CharacterRefit refit = make_refit(f, sc.diagonal());
  uint32_t touching = 0;
  for (const char* name : {"clap", "cross_arms"}) {
    const Clip& clip = clip_named(f, name);
    refit.reset();
    for (float t : frame_times(clip)) {
      ASSERT_TRUE(refit.update(&clip, t).ok());
      const auto frames = refit.pose().skinning;
      ASSERT_TRUE(sc.query_spheres(refit.spheres(), ContactMode::kDeepestPerRegionPair, frames).ok());
      const auto s = refit.spheres();
      for (size_t i = 0; i < sc.pairs().size(); ++i) {
        const RegionPair& p = sc.pairs()[i];
        bool any = false;
        for (uint32_t a = 0; a < s.size() && !any; ++a)
          for (uint32_t b = a + 1; b < s.size() && !any; ++b) {
            if (!((f.sphere_region[a] == p.a && f.sphere_region[b] == p.b) ||
                  (f.sphere_region[a] == p.b && f.sphere_region[b] == p.a)))
              continue;
            const glm::vec3 v = s[b].center - s[a].center;
            const float oa = table.value()[a * bins + direction_bin(to_frame(frames[rest.slots[a]], v), kContactOffsetGrid)];
            const float ob = table.value()[b * bins + direction_bin(to_frame(frames[rest.slots[b]], -v), kContactOffsetGrid)];
            const float sum = (s[a].radius + oa) + (s[b].radius + ob);
            any = sum >= 0.0f && glm::dot(v, v) <= sum * sum;
          }
        EXPECT_EQ(bool(sc.sphere_contact()[i]), any) << name << " t " << t << " pair " << p.a << ":" << p.b;
        touching += any;
      }
    }
  }
  EXPECT_GT(touching, 50u);
  // The frames are required, and must cover every slot.
  EXPECT_FALSE(sc.query_spheres(refit.spheres()).ok());
  EXPECT_FALSE(sc.calibrate(rest.spheres, SurfaceOffset::kDirection, rest.frames, {}).ok());
  EXPECT_FALSE(sc.calibrate(rest.spheres, SurfaceOffset::kDirection, std::span(rest.frames).first(1), rest.slots).ok());
}

TEST(SelfCollision, EveryClapFrameWhereTheHandsTouchIsAHandHandSphereContact) {
  const Fitted& f = humanoid();
  SelfCollision sc = make_collision(f);
  CharacterRefit refit = make_refit(f, sc.diagonal());
  const int hands = pair_index(sc, region_id(f, "left_hand"), region_id(f, "right_hand"));
  ASSERT_GE(hands, 0);
  const Clip& clip = clip_named(f, "clap");
  uint32_t exact_frames = 0;
  for (float t : frame_times(clip)) {
    run_frame(refit, sc, clip, t);
    if (!sc.exact()[hands].contact) continue;
    ++exact_frames;
    EXPECT_TRUE(sc.sphere_contact()[hands]) << "t " << t << ": hands touch on the mesh (min distance "
                                            << sc.exact()[hands].min_distance << ") but not as spheres";
  }
  EXPECT_GE(exact_frames, 2u);  // two claps
}

TEST(SelfCollision, CalibratedOffsetsShrinkSpheresByTheirOverhang) {
  const Fitted& f = humanoid();
  SelfCollision sc = make_collision(f);
  std::vector<Sphere> rest = rest_spheres(f, sc.diagonal());
  const float half_tau = 0.5f * sc.threshold();
  const std::vector<float> none = sc.calibrate(rest, SurfaceOffset::kNone).value();
  EXPECT_TRUE(std::all_of(none.begin(), none.end(), [](float o) { return o == 0.0f; }));
  const std::vector<float> p90 = sc.calibrate(rest, SurfaceOffset::kP90).value();
  const std::vector<float> max = sc.calibrate(rest, SurfaceOffset::kMax).value();
  const std::vector<float> mean = sc.calibrate(rest, SurfaceOffset::kMean).value();
  ASSERT_EQ(p90.size(), rest.size());
  uint32_t shrunk = 0;
  for (size_t i = 0; i < rest.size(); ++i) {
    EXPECT_LE(max[i], p90[i]) << i;  // the max overhang is at least the 90th percentile
    EXPECT_LE(p90[i], mean[i] + 1e-7f) << i;
    shrunk += p90[i] < half_tau;
  }
  EXPECT_GT(shrunk, rest.size() / 4);  // the fit lets spheres poke out (1.5 % D allowed)
  EXPECT_TRUE(std::equal(mean.begin(), mean.end(), sc.offsets().begin()));  // the last one is in use
  // A sphere moved 10 D away from the body: every probe is outside, about 10 D from the mesh.
  const float d = sc.diagonal();
  rest[0].center += glm::vec3(10.0f * d, 0.0f, 0.0f);
  const float far = sc.calibrate(rest, SurfaceOffset::kMean).value()[0];
  EXPECT_LT(far, half_tau - 8.0f * d);
  EXPECT_GT(far, half_tau - 12.0f * d);
  rest.pop_back();
  EXPECT_FALSE(sc.calibrate(rest, SurfaceOffset::kP90).ok());
}

TEST(SelfCollision, CalibratedSpheresStillReportEveryClapHandMeeting) {
  const Fitted& f = humanoid();
  SelfCollision sc = make_collision(f);
  ASSERT_TRUE(sc.calibrate(rest_spheres(f, sc.diagonal()), SurfaceOffset::kP90).ok());
  CharacterRefit refit = make_refit(f, sc.diagonal());
  const int hands = pair_index(sc, region_id(f, "left_hand"), region_id(f, "right_hand"));
  ASSERT_GE(hands, 0);
  const Clip& clip = clip_named(f, "clap");
  uint32_t exact_frames = 0;
  ItemCounts items;
  for (float t : frame_times(clip)) {
    run_frame(refit, sc, clip, t);
    items.add(sc.count_items());
    if (!sc.exact()[hands].contact) continue;
    ++exact_frames;
    EXPECT_TRUE(sc.sphere_contact()[hands]) << "t " << t;
  }
  EXPECT_GE(exact_frames, 2u);
  EXPECT_GE(items.precision(), 0.9);  // measured 1.0 (docs/self_collision.md)
}

TEST(SelfCollision, DirectionOffsetsShrinkSpheresOnlyWhereTheyPokeOut) {
  const Fitted& f = humanoid();
  SelfCollision sc = make_collision(f);
  Rest rest = rest_pose(f, sc.diagonal());
  const float half_tau = 0.5f * sc.threshold(), d = sc.diagonal();
  const uint32_t bins = kContactOffsetGrid * kContactOffsetGrid;
  const std::vector<float> table =
      sc.calibrate(rest.spheres, SurfaceOffset::kDirection, rest.frames, rest.slots).value();
  uint32_t one_sided = 0;
  for (size_t i = 0; i < rest.spheres.size(); ++i) {
    const auto own = std::span(table).subspan(i * bins, bins);
    const float lo = *std::min_element(own.begin(), own.end()), hi = *std::max_element(own.begin(), own.end());
    EXPECT_EQ(sc.offsets()[i], hi) << i;  // the collider's broad bound
    one_sided += lo < half_tau && hi > half_tau;  // pokes out on one side, short of the surface on another
  }
  EXPECT_GT(one_sided, rest.spheres.size() / 2);
  // A sphere moved 10 D away from the body: in every direction the mesh is 9–11 D away.
  rest.spheres[0].center += glm::vec3(10.0f * d, 0.0f, 0.0f);
  const std::vector<float> far = sc.calibrate(rest.spheres, SurfaceOffset::kDirection, rest.frames, rest.slots).value();
  for (uint32_t b = 0; b < bins; ++b) {
    EXPECT_LT(far[b], half_tau - 9.0f * d + rest.spheres[0].radius) << b;
    EXPECT_GT(far[b], half_tau - 11.0f * d - rest.spheres[0].radius) << b;
  }
}

TEST(SelfCollision, DirectionOffsetsMeetTheAccuracyGoalsOnEveryClip) {
  // Issue 6 on the default character, 30 fps, default settings (as spherig bench
  // self-collision): precision >= 0.9 and recall >= 0.95 over all clips, and every clap frame
  // where the hands meet on the mesh is a hand–hand sphere contact.
  const Fitted& f = humanoid();
  SelfCollision sc = make_collision(f);
  const Rest rest = rest_pose(f, sc.diagonal());
  ASSERT_TRUE(calibrate_directions(sc, rest));
  CharacterRefit refit = make_refit(f, sc.diagonal());
  const int hands = pair_index(sc, region_id(f, "left_hand"), region_id(f, "right_hand"));
  ASSERT_GE(hands, 0);
  ItemCounts items;
  uint32_t hand_frames = 0;
  for (const Clip& clip : f.character.clips) {
    refit.reset();
    for (float t : frame_times(clip)) {
      ASSERT_TRUE(refit.update(&clip, t).ok());
      ASSERT_TRUE(sc.query_spheres(refit.spheres(), ContactMode::kDeepestPerRegionPair, refit.pose().skinning).ok());
      ASSERT_TRUE(sc.pose_mesh(refit.pose().skinning).ok());
      ASSERT_TRUE(sc.query_exact(ExactContactMode::kFirst).ok());
      items.add(sc.count_items());
      if (clip.name != "clap" || !sc.exact()[hands].contact) continue;
      ++hand_frames;
      EXPECT_TRUE(sc.sphere_contact()[hands]) << "clap t " << t;
    }
  }
  EXPECT_GE(hand_frames, 2u);
  EXPECT_GT(items.tp + items.fn, 200u);  // the clips do contain contact
  EXPECT_GE(items.precision(), 0.9) << "tp " << items.tp << " fp " << items.fp << " fn " << items.fn;
  EXPECT_GE(items.recall(), 0.95) << "tp " << items.tp << " fp " << items.fp << " fn " << items.fn;
}

// Coherence (SelfCollisionOptions::coherence): on every clip of the default character played
// in order, with and without a cut between clips, the same contacts, summaries and items bit
// for bit as queries from scratch, while the candidate list is kept on some frames.
TEST(SelfCollision, CoherentSphereQueriesEqualQueriesFromScratchOnEveryClip) {
  const Fitted& f = humanoid();
  SelfCollision scratch = make_collision(f);
  const Rest rest = rest_pose(f, scratch.diagonal());
  ASSERT_TRUE(calibrate_directions(scratch, rest));
  CharacterRefit refit = make_refit(f, scratch.diagonal());
  for (float skin : {0.002f, 0.01f}) {
    SelfCollisionOptions options;
    options.coherence = skin;
    SelfCollision coherent = make_collision(f, options);
    ASSERT_TRUE(calibrate_directions(coherent, rest));
    uint32_t frames = 0, contacts = 0;
    for (const Clip& clip : f.character.clips) {
      refit.reset();
      if (clip.name != "clap") coherent.forget_coherence();  // clap follows walk without a cut
      for (float t : frame_times(clip)) {
        ASSERT_TRUE(refit.update(&clip, t).ok());
        ++frames;
        for (ContactMode mode : {ContactMode::kDeepestPerRegionPair, ContactMode::kAll}) {
          ASSERT_TRUE(scratch.query_spheres(refit.spheres(), mode, refit.pose().skinning).ok());
          ASSERT_TRUE(coherent.query_spheres(refit.spheres(), mode, refit.pose().skinning).ok());
          ASSERT_EQ(scratch.contacts().size(), coherent.contacts().size()) << clip.name << " t " << t;
          EXPECT_EQ(0, std::memcmp(scratch.contacts().data(), coherent.contacts().data(), scratch.contacts().size_bytes()));
          ASSERT_EQ(scratch.summary().size(), coherent.summary().size()) << clip.name << " t " << t;
          EXPECT_EQ(0, std::memcmp(scratch.summary().data(), coherent.summary().data(), scratch.summary().size_bytes()));
          EXPECT_TRUE(std::equal(scratch.sphere_contact().begin(), scratch.sphere_contact().end(),
                                 coherent.sphere_contact().begin()));
          contacts += uint32_t(scratch.contacts().size());
        }
      }
    }
    EXPECT_GT(contacts, 200u);
    EXPECT_LT(coherent.coherence_builds(), frames) << "skin " << skin;  // some frames keep the list
    EXPECT_GT(coherent.coherence_builds(), f.character.clips.size()) << "skin " << skin;
  }
  for (float coherence : {-0.01f, 1.5f, std::nanf("")}) {
    SelfCollisionOptions bad;
    bad.coherence = coherence;
    auto r = SelfCollision::create(f.character, f.fit.regions, f.fit.triangle_region, f.sphere_region,
                                   f.fit.sphere_joint, bad);
    ASSERT_FALSE(r.ok()) << coherence;
    EXPECT_NE(r.error().message.find("coherence"), std::string::npos) << r.error().message;
  }
}

TEST(SelfCollision, WalkHasNoHandTorsoContactOnEitherSide) {
  const Fitted& f = humanoid();
  SelfCollision sc = make_collision(f);
  CharacterRefit refit = make_refit(f, sc.diagonal());
  const uint32_t torso = region_id(f, "torso");
  const int left = pair_index(sc, region_id(f, "left_hand"), torso);
  const int right = pair_index(sc, region_id(f, "right_hand"), torso);
  ASSERT_GE(left, 0);
  ASSERT_GE(right, 0);
  const Clip& clip = clip_named(f, "walk");
  for (float t : frame_times(clip)) {
    run_frame(refit, sc, clip, t);
    for (int i : {left, right}) {
      EXPECT_FALSE(sc.exact()[i].contact) << "t " << t;
      EXPECT_FALSE(sc.sphere_contact()[i]) << "t " << t;
    }
  }
}

TEST(SelfCollision, RepeatsBitForBit) {
  const Fitted& f = humanoid();
  SelfCollision a = make_collision(f), b = make_collision(f);
  CharacterRefit ra = make_refit(f, a.diagonal()), rb = make_refit(f, b.diagonal());
  const Clip& clip = clip_named(f, "hands_on_hips");
  for (float t : frame_times(clip)) {
    run_frame(ra, a, clip, t);
    run_frame(rb, b, clip, t);
    ASSERT_EQ(a.contacts().size(), b.contacts().size());
    EXPECT_EQ(0, std::memcmp(a.contacts().data(), b.contacts().data(), a.contacts().size_bytes()));
    EXPECT_TRUE(std::equal(a.sphere_contact().begin(), a.sphere_contact().end(), b.sphere_contact().begin()));
    for (size_t i = 0; i < a.exact().size(); ++i) {
      EXPECT_EQ(a.exact()[i].intersecting_pairs, b.exact()[i].intersecting_pairs);
      EXPECT_EQ(a.exact()[i].close_pairs, b.exact()[i].close_pairs);
      EXPECT_EQ(std::memcmp(&a.exact()[i].min_distance, &b.exact()[i].min_distance, sizeof(double)), 0);
    }
    const ItemCounts ca = a.count_items(), cb = b.count_items();
    EXPECT_EQ(ca.tp, cb.tp);
    EXPECT_EQ(ca.fp, cb.fp);
    EXPECT_EQ(ca.fn, cb.fn);
  }
}

TEST(SelfCollision, SphereQueryAllocatesNothing) {
  const Fitted& f = humanoid();
  SelfCollision sc = make_collision(f);
  CharacterRefit refit = make_refit(f, sc.diagonal());
  const Clip& clip = clip_named(f, "clap");
  ASSERT_TRUE(refit.update(&clip, clip.start + 1.3f).ok());
  ASSERT_TRUE(sc.query_spheres(refit.spheres()).ok());
  const uint64_t before = test::allocation_count();
  bool ok = true;
  for (int i = 0; i < 10; ++i) ok = sc.query_spheres(refit.spheres()).ok() && ok;
  EXPECT_EQ(test::allocation_count(), before);
  EXPECT_TRUE(ok);
  // With direction offsets too, mid hands_on_hips (hands on the torso: contacts to look up).
  const Rest rest = rest_pose(f, sc.diagonal());
  ASSERT_TRUE(calibrate_directions(sc, rest));
  const Clip& hips = clip_named(f, "hands_on_hips");
  ASSERT_TRUE(refit.update(&hips, hips.start + 0.5f * hips.duration).ok());
  ASSERT_TRUE(sc.query_spheres(refit.spheres(), ContactMode::kAll, refit.pose().skinning).ok());
  ASSERT_GT(sc.contacts().size(), 0u);
  const uint64_t calibrated = test::allocation_count();
  for (int i = 0; i < 10; ++i) ok = sc.query_spheres(refit.spheres(), ContactMode::kAll, refit.pose().skinning).ok() && ok;
  EXPECT_EQ(test::allocation_count(), calibrated);
  EXPECT_TRUE(ok);
}

TEST(SelfCollision, CountsItemsOverEveryTestedPair) {
  ItemCounts c;
  c.add({10, 3, 1, 2});
  EXPECT_DOUBLE_EQ(c.precision(), 0.75);
  EXPECT_DOUBLE_EQ(c.recall(), 0.6);
  EXPECT_DOUBLE_EQ(c.f1(), 2 * 0.75 * 0.6 / 1.35);
  const Fitted& f = humanoid();
  SelfCollision sc = make_collision(f);
  ASSERT_TRUE(sc.query_exact().ok());  // rest pose, no spheres queried yet
  EXPECT_EQ(sc.count_items().items, sc.pairs().size());
  EXPECT_EQ(sc.count_items().tp, 0u);
}

TEST(SelfCollision, RefusesBadInput) {
  const Fitted& f = humanoid();
  std::vector<uint32_t> short_labels(f.fit.triangle_region.begin(), f.fit.triangle_region.end() - 1);
  auto a = SelfCollision::create(f.character, f.fit.regions, short_labels, f.sphere_region, f.fit.sphere_joint);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("triangle"), std::string::npos) << a.error().message;
  SelfCollisionOptions options;
  options.include = {"left_hand:tail"};
  auto b = SelfCollision::create(f.character, f.fit.regions, f.fit.triangle_region, f.sphere_region,
                                 f.fit.sphere_joint, options);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("tail"), std::string::npos) << b.error().message;
  options = {};
  options.margin = -1.0f;
  EXPECT_FALSE(SelfCollision::create(f.character, f.fit.regions, f.fit.triangle_region, f.sphere_region,
                                     f.fit.sphere_joint, options)
                   .ok());
  SelfCollision sc = make_collision(f);
  EXPECT_FALSE(sc.query_spheres(std::span<const Sphere>{}).ok());  // wrong sphere count
  EXPECT_FALSE(sc.pose_mesh(std::span<const glm::mat4>{}).ok());
  const std::vector<std::string> names = {"torso", "left_hand"};
  EXPECT_FALSE(map_sphere_regions(std::vector<uint32_t>{0, 2}, names, f.fit.regions).ok());
  EXPECT_FALSE(map_sphere_regions(std::vector<uint32_t>{0}, std::vector<std::string>{"tail"}, f.fit.regions).ok());
  auto mapped = map_sphere_regions(std::vector<uint32_t>{1, 0}, names, f.fit.regions);
  ASSERT_TRUE(mapped.ok());
  EXPECT_EQ(mapped.value()[0], region_id(f, "left_hand"));
  EXPECT_EQ(mapped.value()[1], region_id(f, "torso"));
}

}  // namespace
}  // namespace spherig
