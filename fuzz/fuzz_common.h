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

/// A file that holds one fuzz input, for readers that only take a path. One per process (the
/// name carries the pid, so parallel fuzzing jobs do not collide), rewritten for every input,
/// removed at exit. The extension selects the reader where it matters (.csv, .mat).
class InputFile {
 public:
  explicit InputFile(const char* extension) {
    const char* dir = std::getenv("TMPDIR");
    // The pid padded to a fixed width: the path's length, and so every message that names it,
    // is the same in every run, which keeps a run of fixed work reproducible (fuzz/run.sh).
    char pid[16];
    std::snprintf(pid, sizeof pid, "%010d", static_cast<int>(::getpid()));
    path_ = std::string(dir && *dir ? dir : "/tmp") + "/phri_fuzz_" + pid + extension;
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
