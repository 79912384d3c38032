// renderer/compare/lock.cpp
#include "renderer/compare/lock.h"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"
#include "renderer/util/process.h"

namespace relief {

namespace {

namespace fs = std::filesystem;

constexpr const char* kPrefix = ".relief-compare.lock.";

struct LockInfo {
    std::string key, host, started;
    long pid = 0;
    long long started_ns = 0;  ///< for the order of two runs that see each other
};

LockInfo read_lock(const fs::path& path) {
    LockInfo info;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        const size_t eq = line.find('=');
        if (eq == std::string::npos) continue;
        const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
        if (k == "key") info.key = v;
        if (k == "host") info.host = v;
        if (k == "started") info.started = v;
        if (k == "pid") info.pid = std::atol(v.c_str());
        if (k == "started_ns") info.started_ns = std::atoll(v.c_str());
    }
    return info;
}

/// A lock whose holder cannot still be running: its heartbeat stopped, or its pid is gone on
/// this host.
bool stale(const fs::path& path, const LockInfo& info) {
    std::error_code ec;
    const auto written = fs::last_write_time(path, ec);
    if (ec) return true;  // vanished meanwhile
    const auto age = fs::file_time_type::clock::now() - written;
    if (age > std::chrono::seconds(CompareLock::kStaleSeconds)) return true;
    return process_gone(info.host, info.pid);  // false for another host's pid
}

std::string now_text() {
    const std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", std::localtime(&t));
    return buf;
}

}  // namespace

CompareLock::CompareLock(const std::string& dir, const std::string& run_key) {
    const std::string host = host_name();
    const std::string name = kPrefix + host + "." + std::to_string(getpid());
    m_path = (fs::path(dir) / name).string();
    const long long started_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count();
    std::ostringstream text;
    text << "key=" << run_key << "\nhost=" << host << "\npid=" << getpid()
         << "\nstarted=" << now_text() << "\nstarted_ns=" << started_ns << "\n";
    write_text_atomically(m_path, text.str());
    remove_on_signal(m_path);
    // Now that this run is visible, look at the others.
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string other = entry.path().filename().string();
        if (other.rfind(kPrefix, 0) != 0 || other == name) continue;
        const LockInfo info = read_lock(entry.path());
        if (stale(entry.path(), info)) {
            fs::remove(entry.path(), ec);
            continue;
        }
        if (info.key == run_key) continue;  // a shard of the same job
        // The later run yields; a run that started after this one sees this lock and yields
        // itself. (Equal times: the lock name that sorts first keeps the folder.)
        const bool later =
            info.started_ns < started_ns || (info.started_ns == started_ns && other < name);
        if (later) {
            fs::remove(m_path, ec);
            forget_on_signal(m_path);
            throw InputError(dir +
                             ": another relief compare with other settings is writing "
                             "into this folder (pid " +
                             std::to_string(info.pid) + " on " + info.host + ", started " +
                             info.started +
                             "); wait for it to finish, or write into another "
                             "folder with -o (its lock: " +
                             entry.path().string() + ")");
        }
    }
    m_heartbeat = std::thread([this] {
        std::unique_lock<std::mutex> lock(m_mutex);
        while (!m_wake.wait_for(lock, std::chrono::seconds(kHeartbeatSeconds),
                                [this] { return m_stop; })) {
            std::error_code touch_ec;
            fs::last_write_time(m_path, fs::file_time_type::clock::now(), touch_ec);
        }
    });
}

CompareLock::~CompareLock() {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_stop = true;
    }
    m_wake.notify_all();
    if (m_heartbeat.joinable()) m_heartbeat.join();
    std::error_code ec;
    fs::remove(m_path, ec);
    forget_on_signal(m_path);
}

}  // namespace relief
