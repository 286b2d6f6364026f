// The animated-glTF recorder shared by `spherig export` and `spherig play --export`: one code
// path from refitted frames to gltf_export.h's SphereExport. Per frame it stores the spheres
// and their self-contact flags (sphere_setup.h's collider, default filter); write() adds them
// to the source file. Docs: docs/render.md ("Animated glTF").
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sphere_setup.h"
#include "spherig/clip.h"
#include "spherig/gltf_export.h"
#include "spherig/result.h"
#include "spherig/sphere.h"

namespace spherig::cli {

class ExportRecorder {
 public:
  // `rest`: the spheres at the rest pose in model space (CharacterRefit::update(nullptr, 0)),
  // one per sphere of `spheres`, and that pose's skinning matrices. Errors: a size mismatch, a
  // collider failure.
  static Result<ExportRecorder> create(CharacterSpheres spheres, std::span<const Sphere> rest,
                                       std::span<const glm::mat4> rest_skinning);

  // Starts the track of `clip` (its glTF animation); frames added next belong to it.
  void begin_clip(const Clip& clip);
  // Records one frame of the current clip at clip time `time`. A time not after the previous
  // frame's (rounding at the clip's end) is skipped, so the times stay strictly increasing.
  // `skinning`: the frame's skinning matrices. Errors: no clip begun, a size mismatch, a
  // collider failure.
  Status add_frame(float time, std::span<const Sphere> spheres, std::span<const glm::mat4> skinning);
  // Writes `source` with the recorded spheres to `output` (.glb), see export_gltf_with_spheres.
  Status write(const std::string& source, const std::string& output) const;

  uint32_t sphere_count() const { return uint32_t(export_.rest.size()); }
  uint32_t clip_count() const { return uint32_t(export_.clips.size()); }
  uint32_t frame_count() const { return frames_; }
  uint32_t contact_frame_count() const { return contact_frames_; }  // frames with any contact

 private:
  CharacterSpheres spheres_;
  SphereExport export_;
  std::vector<Contact> scratch_;
  std::vector<RegionPairContact> summary_;
  std::vector<uint8_t> flags_;
  uint32_t frames_ = 0, contact_frames_ = 0;
};

}  // namespace spherig::cli
