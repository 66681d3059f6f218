// The settings file on disk: a save/load round trip, the old file's mode kept, a symlink kept
// as a link, and failures (an unwritable directory, a write that fails half way) that leave the
// old file as it was and no temporary file behind, with errors that name the path, the call
// and the errno. The test runs as root here: the unwritable-directory case drops to uid 65534
// in a child process, where root would write anyway.
#include "config/settings_file.hpp"

#include <fcntl.h>
#include <grp.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace gyrogate::config {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr uid_t kNobody = 65534;

class SettingsFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "gyrogate-settings-file-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    // Traversable and readable by everyone, so that an unprivileged child can stat the file.
    fs::permissions(dir_, fs::perms(0755));
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms(0755));
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // The names in the directory, sorted.
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
      out.push_back(e.path().filename().string());
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  fs::path dir_;
};

Settings changed_settings() {
  Settings s;
  s.serial.device = "/dev/ttyUSB3";
  s.serial.baud = 460800;
  s.model.compensation = false;
  s.model.bias_trim_x_dps = -0.0123;
  s.can.mode = CanTxMode::kAveraged;
  s.can.decimation = 25;
  s.modbus.unit_id = 17;
  s.modbus.word_order = protocol::ModbusWordOrder::kCDAB;
  s.modbus.allow = {"10.0.0.0/8", "192.168.1.7"};
  return s;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

mode_t file_mode(const fs::path& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0);
  return st.st_mode & 07777;
}

// What a save in a child process returned: "" for Done, else the error message. `prepare` runs
// in the child first (dropping privileges, setting limits); the parent is left as it was.
std::string save_in_child(const fs::path& path, const Settings& settings,
                          const std::function<bool()>& prepare) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    std::string message = "prepare failed";
    if (prepare()) {
      const Status s = save_settings_file(path, settings);
      message = s ? "" : s.error().message();
    }
    (void)!::write(fds[1], message.data(), message.size());
    ::close(fds[1]);
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string message;
  char buffer[512];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buffer, sizeof buffer)) > 0) {
    message.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, 0), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  return message;
}

bool drop_privileges() {
  if (::geteuid() != 0) return true;
  return ::setgroups(0, nullptr) == 0 && ::setgid(kNobody) == 0 && ::setuid(kNobody) == 0;
}

TEST_F(SettingsFileTest, RoundTripOfANewFile) {
  const fs::path path = dir_ / "gyrogate.toml";
  const Settings settings = changed_settings();
  const Status saved = save_settings_file(path, settings);
  ASSERT_TRUE(saved) << saved.error().message();
  EXPECT_EQ(read_text(path), to_toml(settings, CanIdKeys::kNonDefault));
  EXPECT_EQ(file_mode(path), 0644U);
  const Expected<Settings> back = load_settings_file(path);
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back.value(), settings);
  EXPECT_EQ(entries(), std::vector<std::string>{"gyrogate.toml"});
}

// The saved file leaves out the CAN ids at node_id's CANopen defaults (to_toml with
// CanIdKeys::kNonDefault): edited by hand later, node_id moves them, while an id set apart
// from its default stays; --print-config's text (CanIdKeys::kEvery) has every effective id.
TEST_F(SettingsFileTest, DefaultedCanIdsFollowANodeIdEditedInTheSavedFile) {
  const fs::path path = dir_ / "gyrogate.toml";
  Settings settings = changed_settings();
  settings.can.node_id = 5;
  const protocol::CanLayoutIds five = protocol::canopen_ids(5);
  settings.can.rate_id = five.rate;
  settings.can.rate_z_id = five.rate_z;
  settings.can.heartbeat_id = five.heartbeat;
  settings.can.error_id = five.error;
  settings.can.diagnostic_id = five.diagnostic;
  settings.can.aux_id = 0x300;  // not node 5's 0x285
  ASSERT_TRUE(validate_settings(settings));
  ASSERT_TRUE(save_settings_file(path, settings));

  const std::string saved = read_text(path);
  EXPECT_THAT(saved, HasSubstr("\nnode_id = 5\n"));
  EXPECT_THAT(saved, HasSubstr("\naux_id = 0x300\n"));
  for (const char* key : {"rate_id", "rate_z_id", "heartbeat_id", "error_id", "diagnostic_id"}) {
    EXPECT_EQ(saved.find(std::string("\n") + key + " ="), std::string::npos) << key << "\n"
                                                                             << saved;
  }
  const std::string every = to_toml(settings);
  for (const char* line :
       {"\nrate_id = 0x185\n", "\nrate_z_id = 0x385\n", "\naux_id = 0x300\n",
        "\nheartbeat_id = 0x705\n", "\nerror_id = 0x85\n", "\ndiagnostic_id = 0x485\n"}) {
    EXPECT_THAT(every, HasSubstr(line));
  }
  const Expected<Settings> back = load_settings_file(path);
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(back.value(), settings);

  std::string edited = saved;
  const std::size_t at = edited.find("\nnode_id = 5\n");
  ASSERT_NE(at, std::string::npos);
  edited.replace(at, std::string("\nnode_id = 5\n").size(), "\nnode_id = 9\n");
  write_text(path, edited);
  const Expected<Settings> moved = load_settings_file(path);
  ASSERT_TRUE(moved) << moved.error().message();
  const CanSettings& can = moved.value().can;
  EXPECT_EQ(can.node_id, 9);
  EXPECT_EQ(can.rate_id, 0x189U);
  EXPECT_EQ(can.rate_z_id, 0x389U);
  EXPECT_EQ(can.heartbeat_id, 0x709U);
  EXPECT_EQ(can.error_id, 0x089U);
  EXPECT_EQ(can.diagnostic_id, 0x489U);
  EXPECT_EQ(can.aux_id, 0x300U);  // not a default: stays

  // 29-bit ids do not follow the node id (as with --node-id): the file keeps all six.
  settings.can.extended_ids = true;
  ASSERT_TRUE(validate_settings(settings));
  ASSERT_TRUE(save_settings_file(path, settings));
  const std::string extended = read_text(path);
  for (const char* line :
       {"\nrate_id = 0x185\n", "\nrate_z_id = 0x385\n", "\naux_id = 0x300\n",
        "\nheartbeat_id = 0x705\n", "\nerror_id = 0x85\n", "\ndiagnostic_id = 0x485\n"}) {
    EXPECT_THAT(extended, HasSubstr(line));
  }
}

TEST_F(SettingsFileTest, ReplacesTheOldFileKeepingItsMode) {
  const fs::path path = dir_ / "gyrogate.toml";
  write_text(path, "# old\n");
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  for (int i = 0; i < 3; ++i) {
    Settings settings = changed_settings();
    settings.can.decimation = static_cast<std::uint32_t>(100 + i);
    ASSERT_TRUE(save_settings_file(path, settings));
    const Expected<Settings> back = load_settings_file(path);
    ASSERT_TRUE(back);
    EXPECT_EQ(back.value().can.decimation, 100U + static_cast<unsigned>(i));
  }
  EXPECT_EQ(file_mode(path), 0640U);
  EXPECT_EQ(entries(), std::vector<std::string>{"gyrogate.toml"});
}

TEST_F(SettingsFileTest, ARelativePathInTheCurrentDirectory) {
  const fs::path old_cwd = fs::current_path();
  fs::current_path(dir_);
  const Status saved = save_settings_file("plain.toml", changed_settings());
  fs::current_path(old_cwd);
  ASSERT_TRUE(saved) << saved.error().message();
  EXPECT_EQ(read_text(dir_ / "plain.toml"), to_toml(changed_settings(), CanIdKeys::kNonDefault));
}

TEST_F(SettingsFileTest, ASymlinkStaysALinkAndItsTargetIsReplaced) {
  fs::create_directory(dir_ / "real");
  const fs::path target = dir_ / "real" / "gyrogate.toml";
  write_text(target, "# old\n");
  const fs::path link = dir_ / "gyrogate.toml";
  fs::create_symlink("real/gyrogate.toml", link);
  ASSERT_TRUE(save_settings_file(link, changed_settings()));
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_text(target), to_toml(changed_settings(), CanIdKeys::kNonDefault));
  EXPECT_EQ(entries(), (std::vector<std::string>{"gyrogate.toml", "real"}));
  std::vector<std::string> real;
  for (const auto& e : fs::directory_iterator(dir_ / "real")) real.push_back(e.path().filename());
  EXPECT_EQ(real, std::vector<std::string>{"gyrogate.toml"});
}

TEST_F(SettingsFileTest, UnwritableDirectoryLeavesTheOldFile) {
  const fs::path path = dir_ / "gyrogate.toml";
  write_text(path, "# the old file\n");
  ASSERT_EQ(::chmod(path.c_str(), 0644), 0);
  ASSERT_EQ(::chmod(dir_.c_str(), 0555), 0);
  const std::string message = save_in_child(path, changed_settings(), drop_privileges);
  ASSERT_EQ(::chmod(dir_.c_str(), 0755), 0);
  EXPECT_THAT(message,
              HasSubstr(path.string() + ": open('" + dir_.string() + "/.gyrogate.toml.tmp-"));
  EXPECT_THAT(message, HasSubstr("O_CREAT|O_EXCL) failed: Permission denied (EACCES)"));
  EXPECT_EQ(read_text(path), "# the old file\n");
  EXPECT_EQ(entries(), std::vector<std::string>{"gyrogate.toml"});
}

TEST_F(SettingsFileTest, AWriteThatFailsRemovesTheTemporaryAndLeavesTheOldFile) {
  const fs::path path = dir_ / "gyrogate.toml";
  write_text(path, "# the old file\n");
  // A file size limit below the TOML text's size: write() fails with EFBIG.
  const auto limit_file_size = [] {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{64, 64};
    return ::setrlimit(RLIMIT_FSIZE, &limit) == 0;
  };
  const std::string message = save_in_child(path, changed_settings(), limit_file_size);
  EXPECT_THAT(message, HasSubstr(path.string() + ": write('"));
  EXPECT_THAT(message, HasSubstr("(EFBIG)"));
  EXPECT_EQ(read_text(path), "# the old file\n");
  EXPECT_EQ(entries(), std::vector<std::string>{"gyrogate.toml"});
}

TEST_F(SettingsFileTest, ADirectoryInThePlaceOfTheFileIsRefused) {
  const fs::path path = dir_ / "gyrogate.toml";
  fs::create_directory(path);
  const Status saved = save_settings_file(path, changed_settings());
  ASSERT_FALSE(saved);
  EXPECT_EQ(saved.error().where, path.string());
  EXPECT_THAT(saved.error().what, HasSubstr("is not a regular file"));
  EXPECT_TRUE(fs::is_directory(path));
  EXPECT_EQ(entries(), std::vector<std::string>{"gyrogate.toml"});
}

TEST_F(SettingsFileTest, AMissingDirectoryIsAnError) {
  const fs::path path = dir_ / "missing" / "gyrogate.toml";
  const Status saved = save_settings_file(path, changed_settings());
  ASSERT_FALSE(saved);
  EXPECT_EQ(saved.error().where, path.string());
  EXPECT_THAT(saved.error().what, HasSubstr("No such file or directory (ENOENT)"));
  EXPECT_THAT(save_settings_file("", changed_settings()).error().what, HasSubstr("empty"));
}

TEST_F(SettingsFileTest, LoadErrorsNameThePath) {
  const fs::path missing = dir_ / "missing.toml";
  const Expected<Settings> none = load_settings_file(missing);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().where, missing.string());
  EXPECT_THAT(none.error().what, HasSubstr("open('" + missing.string() + "') failed"));
  EXPECT_THAT(none.error().what, HasSubstr("(ENOENT)"));

  const fs::path bad = dir_ / "bad.toml";
  write_text(bad, "[serial]\nbaud = 0\n");
  const Expected<Settings> refused = load_settings_file(bad);
  ASSERT_FALSE(refused);
  EXPECT_THAT(refused.error().where, HasSubstr(bad.string() + ":2"));
  EXPECT_THAT(refused.error().where, HasSubstr("serial.baud"));
}

}  // namespace
}  // namespace gyrogate::config
