// Animated glTF export of a sphere fit (issue 7, "Animated glTF export"): the original
// character file (meshes, skins, clips, materials, images kept as they are) plus one node per
// sphere carrying a shared low-poly unit sphere, at the scene root (model space, where skinning
// puts the mesh), translated and uniformly scaled per frame by tracks added to the clip's own
// animation, so a viewer playing a clip moves the spheres with it. Spheres are coloured by
// region (renderer.h's palette, one material and mesh per colour, all sharing one geometry);
// each sphere has a child in the contact material (magenta, 2 % larger) whose scale steps
// between 0 and 1 with the frame's contact flag. tinygltf stays in gltf_export.cpp.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "spherig/result.h"
#include "spherig/sphere.h"

namespace spherig {

// The sphere tracks of one clip.
struct SphereClipTrack {
  uint32_t animation = 0;           // glTF animations[] index of the clip (Clip::source)
  std::vector<float> times;         // seconds on the clip's time axis, strictly increasing
  std::vector<Sphere> spheres;      // frame-major: times.size() × sphere count
  std::vector<uint8_t> contact;     // same layout; nonzero: in contact on that frame
};

struct SphereExport {
  std::vector<Sphere> rest;             // the rest spheres (the nodes' own transforms)
  std::vector<uint32_t> colour;         // palette index per sphere (e.g. its region)
  std::vector<std::string> names;       // per sphere, e.g. its region name (node "sphere_<k>_<name>")
  std::vector<uint8_t> rest_contact;    // per sphere, or empty: none
  std::vector<SphereClipTrack> clips;
};

// Reads `source` (.gltf or .glb), adds the spheres and writes a binary glTF (.glb) to `output`
// through a temporary file and a rename. The new data is appended to buffers[0] (a file with
// more buffers keeps them as tinygltf writes them: embedded). Images are not decoded: GLB images
// (bufferView) are kept, external image URIs are written unchanged (relative to `output`).
// Errors: an unreadable source, a file without buffers or scenes, per-sphere arrays or tracks of
// the wrong size, an animation index out of range, times not strictly increasing or non-finite,
// non-finite or negative spheres, a write failure.
Status export_gltf_with_spheres(const std::string& source, const SphereExport& spheres, const std::string& output);

}  // namespace spherig
