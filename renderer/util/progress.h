// renderer/util/progress.h: progress reporting for long work. A bar with ETA on a terminal,
// plain lines (every 10%) otherwise, nothing when quiet.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace relief {

class Progress {
  public:
    /// `label` names the work ("render"). Output goes to stderr.
    Progress(std::string label, bool quiet);
    /// Reports the completed fraction in [0, 1]; thread-safe, rate-limited.
    void update(double fraction);
    /// Ends the bar (newline on a terminal).
    void finish();

  private:
    std::string m_label;
    bool m_quiet, m_tty;
    int m_last_decile = -1;
    bool m_finished = false;
    std::chrono::steady_clock::time_point m_start, m_last_draw;
    std::mutex m_mutex;
};

/// A phase of work without a fraction to report (loading, tessellation, the BVH): when it is
/// still running after a second, "LABEL ..." is printed, and at its end "LABEL: done in T".
/// Nothing for phases that end sooner, or when quiet.
class PhaseNote {
  public:
    PhaseNote(std::string label, bool quiet);
    ~PhaseNote();
    PhaseNote(const PhaseNote&) = delete;
    PhaseNote& operator=(const PhaseNote&) = delete;

  private:
    std::string m_label;
    std::chrono::steady_clock::time_point m_start;
    std::mutex m_mutex;
    std::condition_variable m_done_cv;
    bool m_done = false, m_printed = false;
    std::thread m_watch;
};

/// The ETA text of a progress line: "ETA T" once the estimate means something (at least 5 %
/// done and a second spent: before that, a slow start, such as the first unit of a sweep or
/// a BVH build, makes the linear estimate minutes off), "ETA ..." before.
std::string eta_text(double elapsed, double fraction);

/// "1.23 s", "2 min 05 s", ...
std::string format_seconds(double seconds);
/// "12.3 M", "456 k", ...
std::string format_count(double count);

}  // namespace relief
