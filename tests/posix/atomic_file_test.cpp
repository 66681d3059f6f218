// posix::write_file_atomically and read_whole_file. The settings file's cases (symlinks, an
// unwritable directory, a failing write, a directory in the file's place) are in
// tests/config/settings_file_test.cpp, which saves through these.
#include "posix/atomic_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "posix/temp_directory.hpp"

namespace {

namespace fs = std::filesystem;
using gyrogate::posix::read_whole_file;
using gyrogate::posix::TempDirectory;
using gyrogate::posix::write_file_atomically;

TEST(AtomicFile, WritesTheWholeTextAndReadsItBack) {
  auto dir = TempDirectory::create("gyrogate-atomic-file-test");
  ASSERT_TRUE(dir.ok()) << dir.error().message();
  const fs::path file = dir.value().path() / "a.toml";
  std::string text(100000, 'x');  // more than one write(2) may take
  text += "\nend\n";
  ASSERT_TRUE(write_file_atomically(file, text).ok());
  const auto back = read_whole_file(file);
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_EQ(back.value(), text);
  struct stat st {};
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0644u);  // a new file: 0644, not the umask's
  // Only the file is left in the directory: no temporary.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.value().path()), fs::directory_iterator{}), 1);
}

TEST(AtomicFile, ReplacesTheOldFileKeepingItsModeAndRemovesDeadWritersTemporaries) {
  auto dir = TempDirectory::create("gyrogate-atomic-file-test");
  ASSERT_TRUE(dir.ok()) << dir.error().message();
  const fs::path file = dir.value().path() / "b.toml";
  std::ofstream(file) << "old\n";
  fs::permissions(file, fs::perms::owner_read | fs::perms::owner_write);
  // A temporary left by a writer whose pid is no process (pid_max is at most 2^22) and one of
  // this process's, which stays.
  const fs::path stale = dir.value().path() / ".b.toml.tmp-99999999-1";
  const fs::path own = dir.value().path() / (".b.toml.tmp-" + std::to_string(::getpid()) + "-77");
  std::ofstream(stale) << "half";
  std::ofstream(own) << "mine";
  ASSERT_TRUE(write_file_atomically(file, "new\n").ok());
  EXPECT_EQ(read_whole_file(file).value(), "new\n");
  struct stat st {};
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 07777, 0600u);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(own));
}

TEST(AtomicFile, ErrorsNameThePathAndTheCall) {
  auto dir = TempDirectory::create("gyrogate-atomic-file-test");
  ASSERT_TRUE(dir.ok()) << dir.error().message();
  const fs::path missing = dir.value().path() / "no-such-dir" / "c.toml";
  const auto w = write_file_atomically(missing, "x");
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.error().where, missing.string());
  EXPECT_NE(w.error().what.find("open("), std::string::npos) << w.error().what;
  EXPECT_NE(w.error().what.find("(ENOENT)"), std::string::npos) << w.error().what;
  const auto r = read_whole_file(missing);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, missing.string());
  EXPECT_NE(r.error().what.find("open('" + missing.string() + "') failed"), std::string::npos)
      << r.error().what;
  const auto empty = write_file_atomically("", "x");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().what, "the path is empty");
}

}  // namespace
