// The settings file on disk: loading it, and saving settings atomically (the Modbus "save
// configuration" command), so that a crash or a power cut during a save leaves either the old
// file or the new one, never a mix or an empty file.
//
// save_settings_file(path, settings): posix::write_file_atomically (posix/atomic_file.hpp says
//   how: the symlink followed, a temporary beside the file with the old file's permission bits,
//   fsync, rename, the directory's fsync, the temporaries of dead savers removed; every failure
//   an Error with the path as `where` and the failed call with its errno text as `what`) of
//   to_toml(settings, CanIdKeys::kNonDefault): the CAN ids at node_id's CANopen defaults are
//   left out, so that they follow a node_id edited by hand later (gyrogate --print-config prints
//   every id). An empty path is an error (where "settings file"). Any failure before the rename
//   leaves the old file untouched.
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
