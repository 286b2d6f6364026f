#include "cli_util.h"

#include <cerrno>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include <unistd.h>

namespace spherig::cli {

bool write_atomically(const std::string& path, const std::string& text, std::string* problem) {
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (f == nullptr) {
    *problem = temp + ": " + std::strerror(errno);
    return false;
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed || std::rename(temp.c_str(), path.c_str()) != 0) {
    *problem = path + ": " + std::strerror(errno);
    std::remove(temp.c_str());
    return false;
  }
  return true;
}

const Clip* find_clip(const Character& c, const std::string& key) {
  for (const Clip& clip : c.clips)
    if (clip.name == key) return &clip;
  if (!key.empty() && key.find_first_not_of("0123456789") == std::string::npos) {
    const unsigned long i = std::strtoul(key.c_str(), nullptr, 10);
    if (i < c.clips.size()) return &c.clips[i];
  }
  return nullptr;
}

namespace {
double now_wall() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
double now_cpu() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}
}  // namespace

Stopwatch::Stopwatch() : wall0_(now_wall()), cpu0_(now_cpu()) {}
double Stopwatch::wall() const { return now_wall() - wall0_; }
double Stopwatch::cpu() const { return now_cpu() - cpu0_; }

Result<std::vector<const Clip*>> select_clips(const Character& c, const std::string& key) {
  std::vector<const Clip*> clips;
  if (key == "all") {
    for (const Clip& clip : c.clips) clips.push_back(&clip);
  } else if (const Clip* clip = find_clip(c, key)) {
    clips.push_back(clip);
  } else {
    return Error{c.source_path + ": no clip named or numbered \"" + key + "\" (" + std::to_string(c.clips.size()) +
                 " clips)"};
  }
  return clips;
}

bool stderr_is_tty() {
  // CI runners may attach a pseudo-terminal; their logs still want no progress lines.
  const char* ci = std::getenv("CI");
  if (ci != nullptr && *ci != '\0' && std::string_view(ci) != "false" && std::string_view(ci) != "0") return false;
  return ::isatty(STDERR_FILENO) == 1;
}

}  // namespace spherig::cli
