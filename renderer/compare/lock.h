// renderer/compare/lock.h: one `relief compare` run per output folder.
//
// Two runs with different settings writing into one folder would each exit 0 and leave metrics
// that match neither. Each run holds a lock file in the folder, `.relief-compare.lock.HOST.PID`,
// holding its run key (what its renders depend on), host, pid and start time, and touches it
// every few seconds (a heartbeat that works across hosts on a shared file system). A new run
// first writes its own lock, then looks at the others: a live one with another key makes it
// refuse (exit 2, naming the holder); the shards of one job array share the key and proceed.
// A lock is stale when its heartbeat is older than kStaleSeconds, or when it names a dead pid on
// this host; stale locks are removed. Of two runs that see each other, the one that started
// later (by the start times in the locks) yields.
#pragma once

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace relief {

class CompareLock {
  public:
    /// Heartbeats older than this mean the holder is gone (a killed run, a lost host).
    static constexpr int kStaleSeconds = 60;
    static constexpr int kHeartbeatSeconds = 5;

    /// Takes the folder for a run with `run_key`; InputError naming the other run when the
    /// folder is in use by a live run with another key.
    CompareLock(const std::string& dir, const std::string& run_key);
    /// Stops the heartbeat and removes the lock file.
    ~CompareLock();
    CompareLock(const CompareLock&) = delete;
    CompareLock& operator=(const CompareLock&) = delete;

    const std::string& path() const { return m_path; }

  private:
    std::string m_path;
    std::mutex m_mutex;
    std::condition_variable m_wake;
    bool m_stop = false;
    std::thread m_heartbeat;
};

}  // namespace relief
