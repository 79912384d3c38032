// renderer/util/atomic_file.h: write-to-temporary-then-rename, so that an existing result is
// never left half-overwritten, and a stopped run leaves nothing behind.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace relief {

/// Calls `write(tmp_path)` with a temporary name in the destination's folder, then renames it
/// over `path`. On any failure the temporary file is removed and the exception propagates;
/// `path` is untouched. The temporary name is `.NAME.relief-tmp.PID.HOST.EXT` (the same
/// extension, so that format detection by extension still works); it is removed if SIGINT,
/// SIGTERM or SIGHUP stops the run (install_signal_cleanup in process.h), and a later write
/// into the folder removes those a killed run of this host left (remove_stale_temporaries).
/// Inside an OutputGroup the rename waits for the group's commit().
void write_atomically(const std::string& path,
                      const std::function<void(const std::string&)>& write);

/// Outputs that are replaced together, such as an EXR and its PNG preview: while a group is
/// open on this thread, write_atomically writes the temporary files but leaves the renames to
/// commit(), which makes them one after the other once every file is written. A group that
/// ends without commit() (a later write failed) removes its temporary files, and none of its
/// outputs is replaced.
class OutputGroup {
  public:
    OutputGroup();
    ~OutputGroup();
    OutputGroup(const OutputGroup&) = delete;
    OutputGroup& operator=(const OutputGroup&) = delete;
    /// Renames every temporary file over its output, in the order they were written.
    void commit();

  private:
    friend void write_atomically(const std::string&,
                                 const std::function<void(const std::string&)>&);
    std::vector<std::pair<std::string, std::string>> m_pending;  ///< temporary, output
    OutputGroup* m_outer = nullptr;
};

/// Removes the temporary files of write_atomically in `dir` that a run on this host left when
/// it was killed (their pid is gone). Returns how many were removed. write_atomically calls it
/// once per folder and process.
int remove_stale_temporaries(const std::string& dir);

/// InputError naming `path` when write_atomically could not write it: its folder does not
/// exist or cannot be written into (tried by creating and removing a file), or `path` exists
/// and is not a regular file (a folder). For checking every output of a command before its
/// work starts, so that none is written when another cannot be, and no render is wasted.
void check_output_path(const std::string& path);

/// Writes `text` to `path` through write_atomically; InputError naming the file on failure.
void write_text_atomically(const std::string& path, const std::string& text);

/// A new private folder `NAME-XXXXXX` in the system's temporary folder (mkdtemp); its path.
/// InputError naming the temporary folder when it cannot be made. The caller removes it.
std::string make_temp_folder(const std::string& name);

}  // namespace relief
