// renderer/util/atomic_file.cpp
#include "renderer/util/atomic_file.h"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>

namespace relief {

namespace fs = std::filesystem;

void write_atomically(const std::string& path,
                      const std::function<void(const std::string&)>& write) {
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw std::runtime_error(path + ": folder does not exist");
    const fs::path tmp = dir / ("." + target.stem().string() + ".tmp" + std::to_string(getpid()) +
                                target.extension().string());
    try {
        write(tmp.string());
        fs::rename(tmp, target);
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
}

}  // namespace relief
