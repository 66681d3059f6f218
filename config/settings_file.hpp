// The settings file on disk: loading it, and saving settings atomically (the Modbus "save
// configuration" command), so that a crash or a power cut during a save leaves either the old
// file or the new one, never a mix or an empty file.
//
// save_settings_file(path, settings):
//   1. The file written is `path`, or where it points when `path` is a symbolic link (the link
//      stays a link).
//   2. A temporary file is created beside it, in the same directory (so the rename below is
//      atomic: same file system), named ".<name>.tmp-<pid>-<n>", with O_CREAT | O_EXCL |
//      O_NOFOLLOW | O_CLOEXEC, then given the old file's permission bits (fchmod; not the
//      umask's), or 0644 when there is no old file. Owner and group are the writer's.
//      Before that, temporaries of the same file left by savers that no longer run (killed
//      between creating and renaming theirs: the pid in the name is no process, kill(pid, 0)
//      gives ESRCH) are removed, so that crashes do not pile them up; best effort, never an
//      error. Those of running processes are kept (a pid reused by another process keeps its
//      stale temporary until that process ends).
//   3. to_toml(settings, CanIdKeys::kNonDefault) is written whole, then fsync'ed and closed: the
//      CAN ids at node_id's CANopen defaults are left out, so that they follow a node_id edited
//      by hand later (gyrogate --print-config prints every id).
//   4. The temporary is renamed over the file, and the directory is fsync'ed so that the
//      rename itself is durable.
//   Any failure in steps 1-4 before the rename leaves the old file untouched and removes the
//   temporary. A failure of the directory fsync (after the rename) leaves the new file in
//   place, maybe not yet durable, and is still reported. The Error's `where` is the path; `what`
//   names the failed call, its argument and the errno text, e.g.
//   "open('/etc/gyrogate/.gyrogate.toml.tmp-42-1', O_CREAT|O_EXCL) failed: Permission denied
//   (EACCES)".
//   Precondition: validate_settings(settings) is Done (to_toml()'s own precondition).
//
// load_settings_file(path): reads the file and load_settings()'s it with the path as the
// source name; a read failure gives where = the path, what = the call and the errno text.
//
// Thread-safety: no shared state. Two concurrent saves of the same path each produce a whole
// file; the last rename wins.
#pragma once

#include <filesystem>

#include "base/expected.hpp"
#include "config/settings.hpp"

namespace gyrogate::config {

[[nodiscard]] Status save_settings_file(const std::filesystem::path& path,
                                        const Settings& settings);

[[nodiscard]] Expected<Settings> load_settings_file(const std::filesystem::path& path);

}  // namespace gyrogate::config
