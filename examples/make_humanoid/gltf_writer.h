// The default character as a binary glTF 2.0 file (.glb): one buffer, one skinned mesh, the
// skeleton as TRS nodes, inverse bind matrices, and one animation per clip (LINEAR channels).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "make_humanoid/humanoid.h"
#include "spherig/result.h"

namespace spherig::humanoid {

// The .glb bytes of `humanoid`. Deterministic: same humanoid, same bytes.
Result<std::vector<uint8_t>> write_glb(const Humanoid& humanoid);

// Writes write_glb() to `path`; the error names the path.
Status write_glb_file(const Humanoid& humanoid, const std::string& path);

}  // namespace spherig::humanoid
