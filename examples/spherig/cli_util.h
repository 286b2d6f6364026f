// Small helpers shared by the subcommands.
#pragma once

#include <string>
#include <vector>

#include "spherig/character.h"
#include "spherig/result.h"

namespace spherig::cli {

// Writes to a temporary file beside `path`, then renames: readers never see a partial file.
// On failure returns false with `problem` naming the file and the reason.
bool write_atomically(const std::string& path, const std::string& text, std::string* problem);

// The clip with exactly this name, else the one with this index; nullptr when neither.
const Clip* find_clip(const Character& character, const std::string& key);

// Every clip for "all", else the one find_clip() names; the error names the file and the key.
Result<std::vector<const Clip*>> select_clips(const Character& character, const std::string& key);

// Wall-clock and process CPU time since construction, in seconds (the CPU figure is the one
// to trust on a machine shared with other work).
class Stopwatch {
 public:
  Stopwatch();
  double wall() const;
  double cpu() const;

 private:
  double wall0_, cpu0_;
};

// True when stderr is a terminal and CI is unset, empty, "0" or "false" (progress is shown only
// there, never in CI logs).
bool stderr_is_tty();

}  // namespace spherig::cli
