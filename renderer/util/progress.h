// renderer/util/progress.h: progress reporting for long work. A bar with ETA on a terminal,
// plain lines (every 10%) otherwise, nothing when quiet.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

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

/// "1.23 s", "2 min 05 s", ...
std::string format_seconds(double seconds);
/// "12.3 M", "456 k", ...
std::string format_count(double count);

}  // namespace relief
