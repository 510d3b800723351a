#include "phri/util/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/temp_files.h"

namespace phri {
namespace {

namespace fs = std::filesystem;

int CountEntries(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, WritesAndReplacesWithoutLeavingTemporaries) {
  const test::ScopedTempDir temp("atomic_replace");
  const fs::path& dir = temp.path();
  const fs::path file = dir / "out.txt";
  WriteFileAtomically(file.string(), "first");
  EXPECT_EQ(test::ReadFileBytes(file), "first");
  WriteFileAtomically(file.string(), std::string("second\0binary", 13));
  EXPECT_EQ(test::ReadFileBytes(file), std::string("second\0binary", 13));
  EXPECT_EQ(CountEntries(dir), 1);
  struct stat st {};
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
  fs::remove_all(dir);
}

TEST(AtomicFile, FailureThrowsNamingThePathAndLeavesNothing) {
  const test::ScopedTempDir temp("atomic_fail");
  const fs::path& dir = temp.path();
  const fs::path file = dir / "missing_subdir" / "out.txt";
  try {
    WriteFileAtomically(file.string(), "x");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
  EXPECT_EQ(CountEntries(dir), 0);

  // Renaming over a directory fails after the temporary was written: it must be removed.
  const fs::path target_dir = dir / "is_a_dir";
  fs::create_directories(target_dir / "child");
  EXPECT_THROW(WriteFileAtomically(target_dir.string(), "x"), std::runtime_error);
  EXPECT_EQ(CountEntries(dir), 1);
  fs::remove_all(dir);
}

// The outputs of one command: when one cannot be written, none is replaced and no temporary
// file is left (identify --report/--out/--into, simulate --out/--summary, generate).
TEST(AtomicFile, SeveralFilesAllOrNothingWhenWritingFails) {
  const test::ScopedTempDir temp("atomic_several");
  const fs::path& dir = temp.path();
  const fs::path a = dir / "a.txt", b = dir / "b.txt";
  WriteFileAtomically(a.string(), "old a");
  const fs::path unwritable = dir / "missing_subdir" / "c.txt";
  try {
    WriteFilesAtomically(
        {{a.string(), "new a"}, {b.string(), "new b"}, {unwritable.string(), "c"}});
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(unwritable.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(test::ReadFileBytes(a), "old a");
  EXPECT_FALSE(fs::exists(b));
  EXPECT_EQ(CountEntries(dir), 1);  // a.txt only: no temporaries

  WriteFilesAtomically({{a.string(), "new a"}, {b.string(), "new b"}});
  EXPECT_EQ(test::ReadFileBytes(a), "new a");
  EXPECT_EQ(test::ReadFileBytes(b), "new b");
  EXPECT_EQ(CountEntries(dir), 2);
  WriteFilesAtomically({});
  fs::remove_all(dir);
}

}  // namespace
}  // namespace phri
