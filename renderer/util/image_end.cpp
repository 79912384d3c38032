// renderer/util/image_end.cpp
#include "renderer/util/image_end.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <vector>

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

namespace {

/// CRC-32 as PNG computes it (ISO 3309, the polynomial 0xEDB88320, reflected), table-driven.
uint32_t crc32_update(uint32_t crc, const unsigned char* data, size_t n) {
    static const auto table = [] {
        std::array<uint32_t, 256> t{};
        for (uint32_t i = 0; i < 256; ++i) {
            uint32_t c = i;
            for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            t[i] = c;
        }
        return t;
    }();
    for (size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xFFu] ^ (crc >> 8);
    return crc;
}

uint32_t big_endian(const unsigned char* p) {
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}

}  // namespace

std::string png_damage(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    if (bytes.size() < 8 || !std::equal(kSignature, kSignature + 8, bytes.begin()))
        return "cut off";
    size_t at = 8;
    while (true) {
        if (bytes.size() - at < 12) return "cut off";
        const uint32_t length = big_endian(&bytes[at]);
        const std::string type(reinterpret_cast<const char*>(&bytes[at + 4]), 4);
        if (length > bytes.size() - at - 12) return "cut off";
        const uint32_t stored = big_endian(&bytes[at + 8 + length]);
        const uint32_t crc =
            crc32_update(0xFFFFFFFFu, &bytes[at + 4], size_t(length) + 4) ^ 0xFFFFFFFFu;
        if (crc != stored)
            return "chunk " + type + " at byte " + std::to_string(at) + " fails its CRC";
        if (type == "IEND") return "";
        at += size_t(length) + 12;
    }
}

void check_not_cut_off(const std::string& path) {
    const std::string format = png_or_jpeg(path);
    if (format.empty()) return;
    const std::string damage = format == "png"               ? png_damage(path)
                               : image_cut_off(path, format) ? "cut off"
                                                             : "";
    if (damage == "cut off")
        throw InputError(path + ": the " + std::string(format == "png" ? "PNG" : "JPEG") +
                         " file is cut off (its end marker is missing); write or export it "
                         "again");
    if (!damage.empty())
        throw InputError(path + ": the PNG file is damaged (" + damage +
                         "); write or export it again");
}

}  // namespace relief
