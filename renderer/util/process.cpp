// renderer/util/process.cpp
#include "renderer/util/process.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace relief {

std::string host_name() {
    char name[256] = {};
    if (gethostname(name, sizeof name - 1) != 0) return "unknown-host";
    std::string s(name);
    for (char& c : s)
        if (c == '/' || c == ' ') c = '_';
    return s.empty() ? "unknown-host" : s;
}

bool process_gone(const std::string& host, long pid) {
    return host == host_name() && pid > 0 && kill(pid_t(pid), 0) != 0 && errno == ESRCH;
}

namespace {

// The registry is read by a signal handler, so it is a fixed array of slots: a slot is taken
// with a compare-exchange (0 free, 1 being written, 2 holding a path), and the handler only
// unlinks the paths of slots in state 2.
constexpr int kSlots = 64;
constexpr size_t kPathMax = 4096;
std::atomic<int> g_state[kSlots];
char g_paths[kSlots][kPathMax];

extern "C" void remove_registered_and_reraise(int sig) {
    for (int i = 0; i < kSlots; ++i)
        if (g_state[i].load() == 2) unlink(g_paths[i]);
    signal(sig, SIG_DFL);
    raise(sig);
}

}  // namespace

void remove_on_signal(const std::string& path) {
    if (path.size() + 1 > kPathMax) return;
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (g_state[i].compare_exchange_strong(expected, 1)) {
            std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
            g_state[i].store(2);
            return;
        }
    }
}

void forget_on_signal(const std::string& path) {
    for (int i = 0; i < kSlots; ++i) {
        // The slot is claimed (2 -> 1) before its path is read, so that no other thread can
        // be writing it; a slot holding another path is handed back. (A signal meanwhile
        // skips the claimed slot; a later run removes that file as a dead run's.)
        int expected = 2;
        if (!g_state[i].compare_exchange_strong(expected, 1)) continue;
        if (path == g_paths[i]) {
            g_state[i].store(0);
            return;
        }
        g_state[i].store(2);
    }
}

void install_signal_cleanup() {
    struct sigaction action = {};
    action.sa_handler = remove_registered_and_reraise;
    sigemptyset(&action.sa_mask);
    // A second signal while the files are being removed must not end the process half-way.
    sigaddset(&action.sa_mask, SIGINT);
    sigaddset(&action.sa_mask, SIGTERM);
    sigaddset(&action.sa_mask, SIGHUP);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &action, nullptr);
    // A file size limit (ulimit -f) would end the process in the middle of a write; ignored,
    // the write fails with EFBIG instead, is reported as such, and its temporary file goes.
    signal(SIGXFSZ, SIG_IGN);
}

}  // namespace relief
