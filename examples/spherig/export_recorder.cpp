#include "export_recorder.h"

#include <algorithm>

namespace spherig::cli {

Result<ExportRecorder> ExportRecorder::create(CharacterSpheres spheres, std::span<const Sphere> rest,
                                              std::span<const glm::mat4> rest_skinning) {
  const size_t n = spheres.sphere_region.size();
  if (rest.size() != n)
    return Error{"export: " + std::to_string(rest.size()) + " rest spheres for " + std::to_string(n) + " spheres"};
  ExportRecorder r;
  r.spheres_ = std::move(spheres);
  r.export_.rest.assign(rest.begin(), rest.end());
  r.export_.colour = r.spheres_.sphere_region;
  for (uint32_t region : r.spheres_.sphere_region) r.export_.names.push_back(r.spheres_.regions.regions[region].name);
  r.export_.rest_contact.resize(n);
  r.flags_.resize(n);
  if (Status s = contact_flags(r.spheres_, rest, rest_skinning, r.scratch_, r.summary_, r.export_.rest_contact); !s)
    return Error{"export: rest pose: " + s.message()};
  return r;
}

void ExportRecorder::begin_clip(const Clip& clip) {
  SphereClipTrack t;
  t.animation = clip.source;
  export_.clips.push_back(std::move(t));
}

Status ExportRecorder::add_frame(float time, std::span<const Sphere> spheres, std::span<const glm::mat4> skinning) {
  if (export_.clips.empty()) return Error{"export: a frame before any clip"};
  if (spheres.size() != export_.rest.size())
    return Error{"export: " + std::to_string(spheres.size()) + " spheres on a frame of " +
                 std::to_string(export_.rest.size())};
  SphereClipTrack& t = export_.clips.back();
  if (!t.times.empty() && !(time > t.times.back())) return {};
  if (Status s = contact_flags(spheres_, spheres, skinning, scratch_, summary_, flags_); !s) return Error{"export: " + s.message()};
  t.times.push_back(time);
  t.spheres.insert(t.spheres.end(), spheres.begin(), spheres.end());
  t.contact.insert(t.contact.end(), flags_.begin(), flags_.end());
  ++frames_;
  if (std::find(flags_.begin(), flags_.end(), uint8_t(1)) != flags_.end()) ++contact_frames_;
  return {};
}

Status ExportRecorder::write(const std::string& source, const std::string& output) const {
  return export_gltf_with_spheres(source, export_, output);
}

}  // namespace spherig::cli
