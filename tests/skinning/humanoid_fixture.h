// The default character (data/humanoid.glb), loaded and fitted with the default options once
// per test process: the fixture the skinning, runtime and reliability tests share.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "spherig/character.h"
#include "spherig/character_fit.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"

namespace spherig::test {

inline std::string humanoid_path() { return std::string(SPHERIG_DATA_DIR) + "/humanoid.glb"; }

// The default character, loaded once (empty, with a test failure, when it does not load).
inline const Character& humanoid_character() {
  static const Character c = [] {
    auto r = load_character(humanoid_path());
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? std::move(r).value() : Character{};
  }();
  return c;
}

struct FittedCharacter {
  Character character;
  CharacterFit fit;                     // fit_character with CharacterFitOptions{}
  std::vector<uint32_t> sphere_region;  // per sphere, fit.body.set.spheres[k].region
  bool ok = false;                      // false (and a test failure) when loading or fitting failed
};

// Loads `path` and fits it with the default options.
inline FittedCharacter fit_file(const std::string& path) {
  FittedCharacter out;
  auto c = load_character(path);
  EXPECT_TRUE(c.ok()) << c.error().message;
  if (!c) return out;
  out.character = std::move(c).value();
  auto fit = fit_character(out.character, CharacterFitOptions{});
  EXPECT_TRUE(fit.ok()) << fit.error().message;
  if (!fit) return out;
  out.fit = std::move(fit).value();
  for (const FittedSphere& s : out.fit.body.set.spheres) out.sphere_region.push_back(s.region);
  out.ok = true;
  return out;
}

// The default character fitted, once per process.
inline const FittedCharacter& fitted_humanoid() {
  static const FittedCharacter f = fit_file(humanoid_path());
  return f;
}

// Frames of a clip at `fps`: t = start + k / fps up to the end.
inline std::vector<float> frame_times(const Clip& clip, double fps) {
  std::vector<float> t;
  const uint32_t n = uint32_t(std::floor(double(clip.duration) * fps + 1e-6)) + 1;
  for (uint32_t k = 0; k < n; ++k) t.push_back(float(double(clip.start) + k / fps));
  return t;
}

// The refit of `f`'s fit in `mode` (Ceres scaled by the fit's D).
inline CharacterRefit make_refit(const FittedCharacter& f, RefitMode mode) {
  CharacterRefitOptions options;
  options.mode = mode;
  options.refine.diagonal = f.fit.body.diagonal;
  auto r = CharacterRefit::create(f.character, f.fit, options);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return std::move(r).value();
}

}  // namespace spherig::test
