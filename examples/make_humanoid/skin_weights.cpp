// Distance-based weights: w_j ~ exp(-(d_j - d_min) / falloff), d_j the distance to joint j's
// nearest body block. Keeping four out of many would jump where the fifth overtakes the
// fourth, so the fifth-largest raw weight is subtracted first: the pruned weights stay
// continuous across the surface (no seams).
#include "make_humanoid/skin_weights.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace spherig::humanoid {

SkinWeights compute_skin_weights(const TriangleMesh& mesh, const BodyShape& shape, double falloff) {
  SkinWeights out;
  out.joints.resize(mesh.positions.size());
  out.weights.resize(mesh.positions.size());
  const auto& prims = shape.primitives();
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::dvec3 p(mesh.positions[v]);
    std::array<double, kJointCount> d;
    d.fill(std::numeric_limits<double>::infinity());
    for (uint32_t i = 0; i < prims.size(); ++i) d[prims[i].joint] = std::min(d[prims[i].joint], shape.primitive_distance(i, p));
    const double d_min = *std::min_element(d.begin(), d.end());
    std::array<std::pair<double, uint32_t>, kJointCount> w;
    for (uint32_t j = 0; j < kJointCount; ++j) w[j] = {std::exp(-(d[j] - d_min) / falloff), j};
    // Largest first; equal weights by joint index, so the order is deterministic.
    std::sort(w.begin(), w.end(), [](const auto& x, const auto& y) { return x.first != y.first ? x.first > y.first : x.second < y.second; });
    const double fifth = w[4].first;
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) sum += w[k].first - fifth;
    glm::vec4 wv(0.0f);
    glm::u16vec4 jv(0);
    for (int k = 0; k < 4; ++k) {
      const double x = (w[k].first - fifth) / sum;
      if (x <= 0.0) continue;
      wv[k] = float(x);
      jv[k] = uint16_t(w[k].second);
    }
    // The largest absorbs the float rounding so the sum is 1 to within one ulp.
    wv[0] = 1.0f - (wv[1] + wv[2] + wv[3]);
    out.joints[v] = jv;
    out.weights[v] = wv;
  }
  return out;
}

}  // namespace spherig::humanoid
