// posix::TempDirectory: a private directory under TMPDIR, removed with its contents.
#include "posix/temp_directory.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <utility>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;
using gyrogate::posix::TempDirectory;

TEST(TempDirectory, IsPrivateAndGoesWithItsContents) {
  fs::path kept;
  {
    auto dir = TempDirectory::create("gyrogate-temp-test");
    ASSERT_TRUE(dir.ok()) << dir.error().message();
    kept = dir.value().path();
    EXPECT_EQ(kept.parent_path(), fs::temp_directory_path());
    EXPECT_EQ(kept.filename().string().rfind("gyrogate-temp-test-", 0), 0u) << kept;
    struct stat st {};
    ASSERT_EQ(::stat(kept.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0700u);
    fs::create_directories(kept / "sub");
    std::ofstream(kept / "sub" / "points.dat") << "1 2\n";
    // A move hands the directory over; the moved-from object removes nothing.
    TempDirectory moved(std::move(dir).value());
    EXPECT_EQ(moved.path(), kept);
  }
  EXPECT_FALSE(fs::exists(kept));
}

TEST(TempDirectory, NamesThePatternItCouldNotCreate) {
  auto dir = TempDirectory::create("gyrogate-no-such-folder/x");
  ASSERT_FALSE(dir.ok());
  // The path tried (mkdtemp has filled in the X's).
  const std::string tried = (fs::temp_directory_path() / "gyrogate-no-such-folder" / "x-").string();
  EXPECT_EQ(dir.error().where.rfind(tried, 0), 0u) << dir.error().where;
  EXPECT_EQ(dir.error().where.size(), tried.size() + 6);
  EXPECT_EQ(dir.error().what.rfind("cannot create a temporary directory: ", 0), 0u)
      << dir.error().what;
}

}  // namespace
