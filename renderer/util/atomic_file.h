// renderer/util/atomic_file.h: write-to-temporary-then-rename, so that an existing result is
// never left half-overwritten.
#pragma once

#include <functional>
#include <string>

namespace relief {

/// Calls `write(tmp_path)` with a temporary name in the destination's folder (same extension,
/// so format detection by extension still works), then renames it over `path`. On any failure
/// the temporary file is removed and the exception propagates; `path` is untouched.
void write_atomically(const std::string& path,
                      const std::function<void(const std::string&)>& write);

/// InputError naming `path` when write_atomically could not write it: its folder does not
/// exist, or `path` exists and is not a regular file (a folder). For checking every output of
/// a command before its work starts, so that none is written when another cannot be.
void check_output_path(const std::string& path);

/// Writes `text` to `path` through write_atomically; InputError naming the file on failure.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace relief
