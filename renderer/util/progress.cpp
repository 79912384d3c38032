// renderer/util/progress.cpp
#include "renderer/util/progress.h"

#include <unistd.h>

#include <cstdio>

namespace relief {

Progress::Progress(std::string label, bool quiet)
    : m_label(std::move(label)),
      m_quiet(quiet),
      m_tty(isatty(STDERR_FILENO) != 0),
      m_start(std::chrono::steady_clock::now()),
      m_last_draw(m_start) {}

std::string format_seconds(double s) {
    char buf[64];
    if (s < 60.0)
        std::snprintf(buf, sizeof buf, "%.2f s", s);
    else if (s < 3600.0)
        std::snprintf(buf, sizeof buf, "%d min %02d s", int(s / 60), int(s) % 60);
    else
        std::snprintf(buf, sizeof buf, "%d h %02d min", int(s / 3600), (int(s) / 60) % 60);
    return buf;
}

std::string format_count(double n) {
    char buf[64];
    if (n >= 1e9)
        std::snprintf(buf, sizeof buf, "%.2f G", n / 1e9);
    else if (n >= 1e6)
        std::snprintf(buf, sizeof buf, "%.2f M", n / 1e6);
    else if (n >= 1e3)
        std::snprintf(buf, sizeof buf, "%.1f k", n / 1e3);
    else
        std::snprintf(buf, sizeof buf, "%.0f", n);
    return buf;
}

std::string eta_text(double elapsed, double fraction) {
    if (fraction >= 1.0) return "ETA 0 s";
    if (!(fraction >= 0.05) || elapsed < 1.0) return "ETA ...";
    return "ETA " + format_seconds(elapsed * (1.0 - fraction) / fraction);
}

PhaseNote::PhaseNote(std::string label, bool quiet)
    : m_label(std::move(label)), m_start(std::chrono::steady_clock::now()) {
    if (quiet) return;
    m_watch = std::thread([this] {
        std::unique_lock<std::mutex> lock(m_mutex);
        if (m_done_cv.wait_for(lock, std::chrono::seconds(1), [this] { return m_done; })) return;
        std::fprintf(stderr, "%s ...\n", m_label.c_str());
        m_printed = true;
    });
}

PhaseNote::~PhaseNote() {
    if (!m_watch.joinable()) return;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_done = true;
    }
    m_done_cv.notify_one();
    m_watch.join();
    if (m_printed) {
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
        std::fprintf(stderr, "%s: done in %s\n", m_label.c_str(), format_seconds(s).c_str());
    }
}

void Progress::update(double fraction) {
    if (m_quiet) return;
    std::lock_guard<std::mutex> lock(m_mutex);
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - m_start).count();
    if (m_tty) {
        if (fraction < 1.0 && now - m_last_draw < std::chrono::milliseconds(100)) return;
        m_last_draw = now;
        constexpr int kWidth = 30;
        const int filled = int(fraction * kWidth + 0.5);
        std::string bar(size_t(filled), '#');
        bar.resize(kWidth, '.');
        std::fprintf(stderr, "\r%s [%s] %5.1f%%  elapsed %s  %s   ", m_label.c_str(), bar.c_str(),
                     fraction * 100.0, format_seconds(elapsed).c_str(),
                     eta_text(elapsed, fraction).c_str());
        std::fflush(stderr);
    } else {
        const int decile = int(fraction * 10.0);
        if (decile <= m_last_decile) return;
        m_last_decile = decile;
        std::fprintf(stderr, "%s: %3d%% (elapsed %s, %s)\n", m_label.c_str(), decile * 10,
                     format_seconds(elapsed).c_str(), eta_text(elapsed, fraction).c_str());
    }
}

void Progress::finish() {
    if (m_quiet || m_finished) return;
    m_finished = true;
    if (m_tty) std::fprintf(stderr, "\n");
}

}  // namespace relief
