// Shared helpers of the libFuzzer targets: a crash must be a real defect, so every target traps
// (__builtin_trap, reported by libFuzzer as a crash with the input kept) when a reader breaks its
// contract: an exception other than the documented error types, or a result that its own
// validity check refuses.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace phri::fuzz {

/// Prints why and traps. Used for contract violations (not for the expected refusals).
[[noreturn]] inline void Fail(const char* what, const std::string& detail = "") {
  std::fprintf(stderr, "phri fuzz contract violated: %s %s\n", what, detail.c_str());
  __builtin_trap();
}

/// A file that holds one fuzz input, for readers that only take a path, rewritten for every
/// input and removed at exit. The extension selects the reader where it matters (.csv, .mat).
/// With PHRI_FUZZ_INPUT_DIR set (fuzz/run.sh ci) it is DIR/input.EXT: the same path in every
/// run, so that messages and comparisons that see the path, and with them the run, repeat
/// exactly. Otherwise it is $TMPDIR/phri_fuzz_PID.EXT, one per process, so that parallel
/// fuzzing jobs do not collide.
class InputFile {
 public:
  explicit InputFile(const char* extension) {
    if (const char* fixed = std::getenv("PHRI_FUZZ_INPUT_DIR"); fixed && *fixed) {
      path_ = std::string(fixed) + "/input" + extension;
      return;
    }
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir && *dir ? dir : "/tmp") + "/phri_fuzz_" + std::to_string(::getpid()) +
            extension;
  }
  ~InputFile() { std::remove(path_.c_str()); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  const std::string& Write(const std::uint8_t* data, std::size_t size) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) Fail("cannot write the fuzz input file", path_);
    if (size > 0 && std::fwrite(data, 1, size, f) != size) Fail("short write", path_);
    std::fclose(f);
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace phri::fuzz
