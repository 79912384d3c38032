// renderer/util/image_end.cpp
#include "renderer/util/image_end.h"

#include <algorithm>
#include <fstream>

#include "renderer/util/error.h"

namespace relief {

std::string png_or_jpeg(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char head[4] = {};
    in.read(reinterpret_cast<char*>(head), 4);
    if (!in) return "";
    if (head[0] == 0xFF && head[1] == 0xD8) return "jpeg";
    if (head[0] == 0x89 && head[1] == 'P' && head[2] == 'N' && head[3] == 'G') return "png";
    return "";
}

bool image_cut_off(const std::string& path, const std::string& format) {
    if (format != "png" && format != "jpeg") return false;
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) return true;
    const std::streamoff size = in.tellg();
    const std::streamoff n = std::min<std::streamoff>(size, 4096);
    std::string tail(size_t(std::max<std::streamoff>(n, 0)), '\0');
    in.seekg(size - n);
    in.read(tail.data(), n);
    if (!in) return true;
    return tail.find(format == "png" ? "IEND" : "\xFF\xD9") == std::string::npos;
}

void check_not_cut_off(const std::string& path) {
    const std::string format = png_or_jpeg(path);
    if (!format.empty() && image_cut_off(path, format))
        throw InputError(path + ": the " + std::string(format == "png" ? "PNG" : "JPEG") +
                         " file is cut off (its end marker is missing); write or export it "
                         "again");
}

}  // namespace relief
