// Runs the phri binary from CLI tests in a private temporary directory.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/temp_files.h"

namespace phri::test {

struct RunResult {
  int exit_code = -1;
  bool signalled = false;
  std::string out;
  std::string err;
};

/// The whole file (tests/common/temp_files.h).
inline std::string ReadFile(const std::filesystem::path& path) {
  return phri::test::ReadFileBytes(path);
}

/// A fixture with a fresh temporary directory per test and `Phri("args")`.
class PhriCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("phri_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// Runs `phri <args>` through the shell (args as written), capturing both streams.
  RunResult Phri(const std::string& args) const {
    const auto out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string command = std::string("'") + PHRI_BINARY + "' " + args + " >'" +
                                out.string() + "' 2>'" + err.string() + "'";
    const int status = std::system(command.c_str());
    RunResult run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    // The shell reports a child killed by a signal as exit status 128 + signal.
    run.signalled = WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) > 128);
    run.out = ReadFile(out);
    run.err = ReadFile(err);
    return run;
  }

  std::filesystem::path Write(const std::string& name, const std::string& text) const {
    const auto path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  std::filesystem::path dir_;
};

}  // namespace phri::test
