// A whole file on disk, written so that a crash or a power cut during the write leaves either the
// old file or the new one, never a mix or an empty file; and a whole file read back. The
// settings file's save (config/settings_file) is built on these.
//
// write_file_atomically(path, text):
//   1. The file written is `path`, or where it points when `path` is a symbolic link (the link
//      stays a link; at most 8 links deep, else ELOOP).
//   2. A temporary file is created beside it, in the same directory (so the rename below is
//      atomic: same file system), named ".<name>.tmp-<pid>-<n>", with O_CREAT | O_EXCL |
//      O_NOFOLLOW | O_CLOEXEC, then given the old file's permission bits (fchmod; not the
//      umask's), or 0644 when there is no old file. Owner and group are the writer's.
//      Before that, temporaries of the same file left by writers that no longer run (killed
//      between creating and renaming theirs: the pid in the name is no process, kill(pid, 0)
//      gives ESRCH) are removed, so that crashes do not pile them up; best effort, never an
//      error. Those of running processes are kept (a pid reused by another process keeps its
//      stale temporary until that process ends).
//   3. `text` is written whole, then fsync'ed and closed.
//   4. The temporary is renamed over the file, and the directory is fsync'ed so that the
//      rename itself is durable.
//   Any failure before the rename leaves the old file untouched and removes the temporary. A
//   failure of the directory fsync (after the rename) leaves the new file in place, maybe not
//   yet durable, and is still reported. The Error's `where` is `path`; `what` names the failed
//   call, its argument and the errno text, e.g. "open('/etc/gyrogate/.gyrogate.toml.tmp-42-1',
//   O_CREAT|O_EXCL) failed: Permission denied (EACCES)". An existing target that is not a
//   regular file (a directory, a device) is refused before anything is written.
//
// An empty `path` is an error (where "file") before anything is touched.
//
// read_whole_file(path): the file's bytes; a failure gives where = `path`, what = the call and
// the errno text.
//
// Thread-safety: no shared state but a counter of temporaries. Two concurrent writes of the same
// path each produce a whole file; the last rename wins.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "base/expected.hpp"

namespace gyrogate::posix {

[[nodiscard]] Status write_file_atomically(const std::filesystem::path& path,
                                           std::string_view text);

[[nodiscard]] Expected<std::string> read_whole_file(const std::filesystem::path& path);

}  // namespace gyrogate::posix
