// renderer/util/process.h: who is running, and what a run leaves behind when it is stopped.
//
// Relief's temporary files and locks carry the host and pid of the process that made them, so
// that a later run can tell its own leftovers (a dead pid on this host) from a live run's
// files, even in a folder on a file system shared between hosts. Files a run is writing are
// registered here and removed when SIGINT, SIGTERM or SIGHUP stops it; SIGKILL cannot be
// caught, so a later run removes what is left (remove_stale_temporaries in atomic_file.h).
#pragma once

#include <string>

namespace relief {

/// This machine's host name, made safe for a file name ('/' and ' ' become '_').
std::string host_name();

/// True when `pid` on `host` can no longer be running: `host` is this one and no process has
/// that pid. A pid on another host is never called gone.
bool process_gone(const std::string& host, long pid);

/// Registers a file to be removed if a signal stops the process before forget_on_signal.
/// Holds up to 64 files; more are not registered (a later run still removes them).
void remove_on_signal(const std::string& path);
/// Takes back remove_on_signal(path) (the file was renamed into place, or removed).
void forget_on_signal(const std::string& path);

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the registered files and then
/// end the process as the signal would have (so the exit status still tells the signal), and
/// ignores SIGXFSZ, so that a write past a file size limit fails and is reported.
void install_signal_cleanup();

}  // namespace relief
