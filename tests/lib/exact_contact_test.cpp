#include "spherig/exact_contact.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "lib/test_shapes.h"
#include "spherig/random.h"
#include "spherig/triangle_tests.h"

namespace spherig {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Labelled {
  TriangleMesh mesh;
  std::vector<uint32_t> labels;
};

// Two bodies as regions 0 and 1 of one mesh.
Labelled two_bodies(const TriangleMesh& a, const TriangleMesh& b) {
  Labelled l{test::merged(a, b), {}};
  l.labels.assign(a.triangles.size(), 0);
  l.labels.resize(a.triangles.size() + b.triangles.size(), 1);
  return l;
}

ExactPairContact query_one(const Labelled& l, float tau, uint32_t a = 0, uint32_t b = 1,
                            ContactBroadPhase broad = ContactBroadPhase::kEmbreeCollide) {
  auto q = ExactContactQuery::create(l.mesh, l.labels, tau);
  EXPECT_TRUE(q.ok()) << (q.ok() ? "" : q.error().message);
  ExactPairContact out;
  const RegionPair pair{a, b};
  EXPECT_TRUE(q.value().query({&pair, 1}, {&out, 1}, ExactContactMode::kFull, broad).ok());
  return out;
}

// The reference: every triangle pair of the two regions, no culling; pairs with a common
// vertex position are skipped (the same as welding bit-identical positions).
ExactPairContact brute_force(const std::vector<glm::vec3>& pos, const std::vector<glm::uvec3>& tris,
                              const std::vector<uint32_t>& labels, uint32_t a, uint32_t b, float tau) {
  ExactPairContact r;
  for (size_t i = 0; i < tris.size(); ++i) {
    if (labels[i] != a) continue;
    for (size_t j = 0; j < tris.size(); ++j) {
      if (labels[j] != b) continue;
      bool shared = false;
      for (int u = 0; u < 3; ++u)
        for (int v = 0; v < 3; ++v) shared |= pos[tris[i][u]] == pos[tris[j][v]];
      if (shared) continue;
      const glm::vec3 &p0 = pos[tris[i].x], &p1 = pos[tris[i].y], &p2 = pos[tris[i].z];
      const glm::vec3 &q0 = pos[tris[j].x], &q1 = pos[tris[j].y], &q2 = pos[tris[j].z];
      if (triangles_intersect(p0, p1, p2, q0, q1, q2)) {
        ++r.intersecting_pairs;
        r.min_distance = 0.0;
      } else {
        const double d = triangle_distance(p0, p1, p2, q0, q1, q2);
        if (d <= double(tau)) {
          ++r.close_pairs;
          r.min_distance = std::min(r.min_distance, d);
        }
      }
    }
  }
  r.contact = r.intersecting_pairs + r.close_pairs > 0;
  return r;
}

void expect_same(const ExactPairContact& got, const ExactPairContact& want) {
  EXPECT_EQ(got.contact, want.contact);
  EXPECT_EQ(got.intersecting_pairs, want.intersecting_pairs);
  EXPECT_EQ(got.close_pairs, want.close_pairs);
  EXPECT_EQ(got.min_distance, want.min_distance);
}

TEST(ExactContactQuery, BoxesAtKnownGapsTouchIffGapWithinThreshold) {
  const float tau = 0.1f;
  for (const float gap : {0.02f, 0.07f, 0.13f, 0.5f}) {
    const Labelled l = two_bodies(test::box({0, 0, 0}, {1, 1, 1}), test::box({1 + gap, 0.2f, 0.3f}, {2, 0.9f, 0.8f}));
    for (const auto broad : {ContactBroadPhase::kEmbreeCollide, ContactBroadPhase::kBoxAllPairs}) {
      const ExactPairContact c = query_one(l, tau, 0, 1, broad);
      EXPECT_EQ(c.contact, gap <= tau) << gap;
      EXPECT_EQ(c.intersecting_pairs, 0u);
      EXPECT_FALSE(c.penetrating());
      if (gap <= tau) {
        EXPECT_NEAR(c.min_distance, double((1 + gap) - 1.0f), 1e-7);  // face to face: the gap
        EXPECT_GT(c.close_pairs, 0u);
      } else {
        EXPECT_EQ(c.min_distance, kInf);
      }
    }
  }
}

TEST(ExactContactQuery, TetrahedronVertexAboveFaceAtKnownDistance) {
  // Apex (0.5, 0.5, 1 + h) over the top face z = 1 of the unit box: distance h.
  const float tau = 0.05f;
  for (const float h : {0.01f, 0.04f, 0.06f}) {
    TriangleMesh tet;
    tet.positions = {{0.5f, 0.5f, 1 + h}, {0.0f, 0.2f, 2.0f}, {1.0f, 0.2f, 2.0f}, {0.5f, 1.0f, 2.0f}};
    tet.triangles = {{0, 2, 1}, {0, 3, 2}, {0, 1, 3}, {1, 2, 3}};
    const ExactPairContact c = query_one(two_bodies(test::box({0, 0, 0}, {1, 1, 1}), tet), tau);
    EXPECT_EQ(c.contact, h <= tau);
    if (h <= tau) {
      EXPECT_NEAR(c.min_distance, double((1 + h) - 1.0f), 1e-7);
    }
  }
}

TEST(ExactContactQuery, InterpenetratingBoxesIntersect) {
  const ExactPairContact c = query_one(two_bodies(test::box({0, 0, 0}, {1, 1, 1}), test::box({0.5f, 0.5f, 0.5f}, {2, 2, 2})), 0.01f);
  EXPECT_TRUE(c.contact);
  EXPECT_TRUE(c.penetrating());
  EXPECT_GT(c.intersecting_pairs, 0u);
  EXPECT_EQ(c.min_distance, 0.0);
  // The answer does not depend on which region is first.
  const ExactPairContact d = query_one(two_bodies(test::box({0, 0, 0}, {1, 1, 1}), test::box({0.5f, 0.5f, 0.5f}, {2, 2, 2})), 0.01f, 1, 0);
  expect_same(d, c);
}

TEST(ExactContactQuery, NestedBodyApartFromTheSurfaceIsNoContact) {
  // Contact is between surfaces: a small box deep inside a big one touches nothing.
  const ExactPairContact c = query_one(two_bodies(test::box({0, 0, 0}, {4, 4, 4}), test::box({1, 1, 1}, {2, 2, 2})), 0.1f);
  EXPECT_FALSE(c.contact);
}

TEST(ExactContactQuery, FoldedStripAcrossASharedSeamIsNoContact) {
  // A strip along y folded at x = 0 to a sharp V (the halves 20° apart); the right half has
  // its own copies of the seam vertices (split as across glTF primitives). Seam triangles of
  // the two halves touch, but only through shared (welded) vertices.
  constexpr int kRows = 12;
  const float c = std::cos(0.1745f), s = std::sin(0.1745f);
  TriangleMesh m;
  std::vector<uint32_t> labels;
  auto add_half = [&](float side, uint32_t label) {
    const uint32_t base = uint32_t(m.positions.size());
    for (int r = 0; r <= kRows; ++r)
      for (int k = 0; k < 3; ++k)  // columns at distance 0, 0.5, 1 from the seam
        m.positions.push_back({side * 0.5f * float(k) * s, 0.25f * float(r), 0.5f * float(k) * c});
    for (int r = 0; r < kRows; ++r)
      for (int k = 0; k < 2; ++k) {
        const uint32_t a = base + uint32_t(3 * r + k), b = a + 1, d = a + 3, e = a + 4;
        m.triangles.push_back({a, b, e});
        m.triangles.push_back({a, e, d});
        labels.insert(labels.end(), {label, label});
      }
  };
  add_half(-1.0f, 0);
  add_half(1.0f, 1);
  const float tau = 0.05f;
  const Labelled l{m, labels};
  const ExactPairContact got = query_one(l, tau);
  EXPECT_FALSE(got.contact);
  expect_same(got, brute_force(m.positions, m.triangles, labels, 0, 1, tau));
  // Without the exclusion they would touch: some cross-seam pair meets.
  bool any_meet = false;
  for (size_t i = 0; i < m.triangles.size(); ++i)
    for (size_t j = 0; j < m.triangles.size(); ++j)
      if (labels[i] == 0 && labels[j] == 1) {
        const glm::uvec3 a = m.triangles[i], b = m.triangles[j];
        any_meet |= triangles_intersect(m.positions[a.x], m.positions[a.y], m.positions[a.z],
                                        m.positions[b.x], m.positions[b.y], m.positions[b.z]);
      }
  EXPECT_TRUE(any_meet);
}

// Two noisy icospheres (320 triangles each), each split into two hemisphere regions
// (labels 10, 11 and 20, 21), the second sphere moved along x.
Labelled noisy_spheres(float offset, uint64_t seed) {
  Random rng(seed);
  TriangleMesh a = test::icosphere(2), b = test::icosphere(2);
  for (TriangleMesh* m : {&a, &b})
    for (glm::vec3& p : m->positions) p *= float(0.9 + 0.2 * rng.uniform());
  for (glm::vec3& p : b.positions) p.x += offset;
  Labelled l{test::merged(a, b), {}};
  for (size_t t = 0; t < l.mesh.triangles.size(); ++t) {
    const glm::uvec3 f = l.mesh.triangles[t];
    const bool second = t >= a.triangles.size();
    const float y = l.mesh.positions[f.x].y + l.mesh.positions[f.y].y + l.mesh.positions[f.z].y;
    l.labels.push_back((second ? 20u : 10u) + (y > 0.0f ? 1u : 0u));
  }
  return l;
}

const std::vector<RegionPair> kSpherePairs = {{10, 20}, {11, 21}, {10, 21}, {21, 10}, {11, 20}, {10, 11}, {20, 21}};

TEST(ExactContactQuery, EqualsBruteForceOnNoisySpheresAtManyOffsets) {
  const float tau = 0.03f;
  int contacts = 0, penetrations = 0;
  for (int k = 0; k < 12; ++k) {
    const Labelled l = noisy_spheres(1.6f + 0.05f * float(k), 100 + k);
    auto q = ExactContactQuery::create(l.mesh, l.labels, tau);
    ASSERT_TRUE(q.ok());
    std::vector<ExactPairContact> full(kSpherePairs.size()), boxes(kSpherePairs.size()), first(kSpherePairs.size());
    ASSERT_TRUE(q.value().query(kSpherePairs, full).ok());
    ASSERT_TRUE(q.value().query(kSpherePairs, boxes, ExactContactMode::kFull, ContactBroadPhase::kBoxAllPairs).ok());
    ASSERT_TRUE(q.value().query(kSpherePairs, first, ExactContactMode::kFirst).ok());
    for (size_t i = 0; i < kSpherePairs.size(); ++i) {
      const ExactPairContact want = brute_force(l.mesh.positions, l.mesh.triangles, l.labels,
                                                 kSpherePairs[i].a, kSpherePairs[i].b, tau);
      expect_same(full[i], want);
      expect_same(boxes[i], want);
      EXPECT_EQ(first[i].contact, want.contact);
      EXPECT_LE(first[i].intersecting_pairs + first[i].close_pairs, 1u);
      contacts += want.contact;
      penetrations += want.penetrating();
    }
  }
  // The offsets cover crossing, merely close and apart configurations.
  EXPECT_GT(contacts, 10);
  EXPECT_GT(penetrations, 5);
  EXPECT_LT(contacts, 12 * int(kSpherePairs.size()) - 10);
}

TEST(ExactContactQuery, UpdateGivesTheBruteForceAnswerForTheNewPositions) {
  const float tau = 0.03f;
  const Labelled l = noisy_spheres(1.7f, 3);
  auto created = ExactContactQuery::create(l.mesh, l.labels, tau);
  ASSERT_TRUE(created.ok());
  ExactContactQuery& q = created.value();
  const uint32_t first_b = 320;  // first vertex of the second sphere
  std::vector<glm::vec3> pos = l.mesh.positions;
  std::vector<ExactPairContact> out(kSpherePairs.size());
  Random rng(9);
  for (int frame = 0; frame < 8; ++frame) {
    // Move the second sphere in and out along x and jitter every vertex.
    const float dx = 0.4f * std::sin(0.9f * float(frame));
    for (size_t v = 0; v < pos.size(); ++v) {
      pos[v] = l.mesh.positions[v] * float(0.98 + 0.04 * rng.uniform());
      if (v >= first_b) pos[v].x = (l.mesh.positions[v].x - 1.7f) * 0.99f + 1.7f + dx;
    }
    ASSERT_TRUE(q.update(pos).ok());
    ASSERT_TRUE(q.query(kSpherePairs, out).ok());
    for (size_t i = 0; i < kSpherePairs.size(); ++i) {
      // Welding uses the rest positions: vertices distinct at rest stay distinct (true here).
      expect_same(out[i], brute_force(pos, l.mesh.triangles, l.labels, kSpherePairs[i].a, kSpherePairs[i].b, tau));
    }
  }
}

TEST(ExactContactQuery, DeterministicAcrossInstancesAndRepeats) {
  const Labelled l = noisy_spheres(1.75f, 21);
  auto q1 = ExactContactQuery::create(l.mesh, l.labels, 0.03f);
  auto q2 = ExactContactQuery::create(l.mesh, l.labels, 0.03f);
  ASSERT_TRUE(q1.ok() && q2.ok());
  std::vector<ExactPairContact> a(kSpherePairs.size()), b(kSpherePairs.size()), c(kSpherePairs.size());
  ASSERT_TRUE(q1.value().query(kSpherePairs, a).ok());
  ASSERT_TRUE(q2.value().query(kSpherePairs, b).ok());
  ASSERT_TRUE(q1.value().query(kSpherePairs, c).ok());
  for (size_t i = 0; i < a.size(); ++i) {
    expect_same(a[i], b[i]);
    expect_same(a[i], c[i]);
  }
}

TEST(ExactContactQuery, UnknownLabelIsNoContact) {
  const Labelled l = two_bodies(test::box({0, 0, 0}, {1, 1, 1}), test::box({0.5f, 0.5f, 0.5f}, {2, 2, 2}));
  const ExactPairContact c = query_one(l, 0.1f, 0, 7);
  EXPECT_FALSE(c.contact);
  EXPECT_EQ(c.min_distance, kInf);
}

TEST(ExactContactQuery, RejectsBadInput) {
  const Labelled l = two_bodies(test::box({0, 0, 0}, {1, 1, 1}), test::box({2, 0, 0}, {3, 1, 1}));
  EXPECT_FALSE(ExactContactQuery::create(l.mesh, std::span(l.labels).first(5), 0.1f).ok());
  EXPECT_FALSE(ExactContactQuery::create(l.mesh, l.labels, -1.0f).ok());
  EXPECT_FALSE(ExactContactQuery::create(l.mesh, l.labels, std::nanf("")).ok());
  TriangleMesh bad = l.mesh;
  bad.triangles[3].y = 99;
  EXPECT_FALSE(ExactContactQuery::create(bad, l.labels, 0.1f).ok());
  bad = l.mesh;
  bad.positions[2].z = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(ExactContactQuery::create(bad, l.labels, 0.1f).ok());

  auto q = ExactContactQuery::create(l.mesh, l.labels, 0.1f);
  ASSERT_TRUE(q.ok());
  std::vector<glm::vec3> pos = l.mesh.positions;
  EXPECT_FALSE(q.value().update(std::span(pos).first(3)).ok());
  pos[1].x = std::nanf("");
  const Status s = q.value().update(pos);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("positions[1]"), std::string::npos);
  const RegionPair same{1, 1}, fine{0, 1};
  ExactPairContact out[2];
  EXPECT_FALSE(q.value().query({&same, 1}, {out, 1}).ok());
  EXPECT_FALSE(q.value().query({&fine, 1}, {out, 2}).ok());
  // The failed update kept the previous frame.
  ASSERT_TRUE(q.value().query({&fine, 1}, {out, 1}).ok());
  EXPECT_FALSE(out[0].contact);
}

}  // namespace
}  // namespace spherig
