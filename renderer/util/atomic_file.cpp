// renderer/util/atomic_file.cpp
#include "renderer/util/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <stdexcept>

#include "renderer/util/error.h"
#include "renderer/util/process.h"

namespace relief {

namespace fs = std::filesystem;

namespace {

constexpr const char* kTempMark = ".relief-tmp.";

thread_local OutputGroup* t_group = nullptr;

fs::path folder_of(const fs::path& target) {
    return target.has_parent_path() ? target.parent_path() : fs::path(".");
}

/// `.NAME.relief-tmp.PID.HOST.EXT` for `target` = DIR/NAME (whose extension is EXT).
fs::path temporary_name(const fs::path& target) {
    // Appended piece by piece: GCC 12 misreads "." + std::string as an overlapping copy.
    std::string name = ".";
    name += target.filename().string();
    name += kTempMark;
    name += std::to_string(getpid());
    name += ".";
    name += host_name();
    name += target.extension().string();
    return folder_of(target) / name;
}

/// Once per folder and process, the leftovers of killed runs go.
void clean_folder_once(const fs::path& dir) {
    static std::mutex mutex;
    static std::set<std::string> cleaned;
    std::error_code ec;
    const std::string key = fs::weakly_canonical(dir, ec).string();
    {
        std::lock_guard<std::mutex> lock(mutex);
        if (!cleaned.insert(key).second) return;
    }
    remove_stale_temporaries(dir.string());
}

}  // namespace

int remove_stale_temporaries(const std::string& dir) {
    const std::string host = host_name();
    int removed = 0;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const std::string name = entry.path().filename().string();
        if (name.empty() || name[0] != '.') continue;
        const size_t mark = name.rfind(kTempMark);
        if (mark == std::string::npos) continue;
        // PID.HOST then the extension (or nothing).
        const std::string rest = name.substr(mark + std::strlen(kTempMark));
        const size_t dot = rest.find('.');
        if (dot == std::string::npos || dot == 0) continue;
        const std::string pid_text = rest.substr(0, dot);
        if (pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
        const std::string after = rest.substr(dot + 1);
        if (after.compare(0, host.size(), host) != 0) continue;
        const std::string tail = after.substr(host.size());
        if (!tail.empty() && tail[0] != '.') continue;  // another host whose name starts alike
        const long pid = std::atol(pid_text.c_str());
        if (pid == long(getpid()) || !process_gone(host, pid)) continue;
        std::error_code rm;
        if (entry.is_regular_file(rm) && fs::remove(entry.path(), rm)) ++removed;
    }
    return removed;
}

OutputGroup::OutputGroup() : m_outer(t_group) { t_group = this; }

OutputGroup::~OutputGroup() {
    t_group = m_outer;
    std::error_code ec;
    for (const auto& [tmp, target] : m_pending) {
        fs::remove(tmp, ec);
        forget_on_signal(tmp);
    }
}

void OutputGroup::commit() {
    t_group = m_outer;
    for (size_t i = 0; i < m_pending.size(); ++i) {
        const auto& [tmp, target] = m_pending[i];
        std::error_code ec;
        fs::rename(tmp, target, ec);
        if (ec) {
            // The ones already renamed are in place; the rest stay as they were.
            for (size_t k = i; k < m_pending.size(); ++k) {
                std::error_code rm;
                fs::remove(m_pending[k].first, rm);
                forget_on_signal(m_pending[k].first);
            }
            m_pending.clear();
            throw InputError(Location{target, ""}, "cannot replace it: " + ec.message());
        }
        forget_on_signal(tmp);
    }
    m_pending.clear();
}

void write_atomically(const std::string& path,
                      const std::function<void(const std::string&)>& write) {
    const fs::path target(path);
    const fs::path dir = folder_of(target);
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw std::runtime_error(path + ": folder does not exist");
    clean_folder_once(dir);
    const fs::path tmp = temporary_name(target);
    remove_on_signal(tmp.string());
    try {
        write(tmp.string());
        if (OutputGroup* group = t_group) {
            group->m_pending.emplace_back(tmp.string(), path);
            return;
        }
        fs::rename(tmp, target);
    } catch (...) {
        fs::remove(tmp, ec);
        forget_on_signal(tmp.string());
        throw;
    }
    forget_on_signal(tmp.string());
}

void check_output_path(const std::string& path) {
    const fs::path target(path);
    const fs::path dir = folder_of(target);
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw InputError(path + ": cannot write it: the folder " + dir.string() +
                         " does not exist");
    if (fs::exists(target, ec) && !fs::is_regular_file(target, ec))
        throw InputError(path + ": cannot write it: it exists and is not a regular file");
    // Permissions alone do not tell (root ignores them; a read-only mount, a full quota): a
    // file is made and removed, as write_atomically will.
    const fs::path probe = temporary_name(target);
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0) {
        const int err = errno;
        if (err != EEXIST)
            throw InputError(path + ": cannot write it: cannot create a file in " + dir.string() +
                             " (" + std::strerror(err) + ")");
        return;  // this run is writing it already
    }
    ::close(fd);
    ::unlink(probe.c_str());
}

void write_text_atomically(const std::string& path, const std::string& text) {
    write_atomically(path, [&](const std::string& tmp) {
        std::ofstream out(tmp, std::ios::binary);
        out << text;
        out.close();
        if (!out) throw InputError(Location{path, ""}, "cannot write the file");
    });
}

std::string make_temp_folder(const std::string& name) {
    std::string pattern = (fs::temp_directory_path() / (name + "-XXXXXX")).string();
    if (!mkdtemp(pattern.data()))
        throw InputError("cannot create a temporary folder in " +
                         fs::temp_directory_path().string() + ": " + std::strerror(errno));
    return pattern;
}

}  // namespace relief
