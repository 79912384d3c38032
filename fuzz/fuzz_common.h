// fuzz/fuzz_common.h: what the libFuzzer targets share: a scratch folder per process, into
// which each input is written as a file (Relief's loaders read files, as users give them).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace relief::fuzz {

/// A folder of this process's own, created once (and the fixtures named by `copy_from`'s
/// regular files copied into it, so that inputs can refer to real buffers and images).
inline const std::filesystem::path& scratch(const std::string& copy_from = "") {
    static const std::filesystem::path dir = [&] {
        namespace fs = std::filesystem;
        const fs::path d = fs::temp_directory_path() / ("relief-fuzz-" + std::to_string(getpid()));
        fs::create_directories(d);
        std::error_code ec;
        if (!copy_from.empty())
            for (const auto& e : fs::directory_iterator(copy_from, ec))
                if (e.is_regular_file())
                    fs::copy_file(e.path(), d / e.path().filename(),
                                  fs::copy_options::overwrite_existing, ec);
        return d;
    }();
    return dir;
}

/// Writes the input to `name` in the scratch folder and returns its path.
inline std::string write_input(const std::string& name, const uint8_t* data, size_t size) {
    const std::string path = (scratch() / name).string();
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(data), std::streamsize(size));
    return path;
}

}  // namespace relief::fuzz
