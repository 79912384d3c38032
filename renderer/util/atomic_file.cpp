// renderer/util/atomic_file.cpp
#include "renderer/util/atomic_file.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "renderer/util/error.h"

namespace relief {

namespace fs = std::filesystem;

void write_atomically(const std::string& path,
                      const std::function<void(const std::string&)>& write) {
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw std::runtime_error(path + ": folder does not exist");
    // Appended piece by piece: GCC 12 misreads "." + std::string as an overlapping copy.
    std::string name = ".";
    name += target.stem().string();
    name += ".tmp";
    name += std::to_string(getpid());
    name += target.extension().string();
    const fs::path tmp = dir / name;
    try {
        write(tmp.string());
        fs::rename(tmp, target);
    } catch (...) {
        fs::remove(tmp, ec);
        throw;
    }
}

void check_output_path(const std::string& path) {
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw InputError(path + ": cannot write it: the folder " + dir.string() +
                         " does not exist");
    if (fs::exists(target, ec) && !fs::is_regular_file(target, ec))
        throw InputError(path + ": cannot write it: it exists and is not a regular file");
}

void write_text_atomically(const std::string& path, const std::string& text) {
    write_atomically(path, [&](const std::string& tmp) {
        std::ofstream out(tmp, std::ios::binary);
        out << text;
        out.close();
        if (!out) throw InputError(Location{path, ""}, "cannot write the file");
    });
}

}  // namespace relief
