// renderer/scene/gltf_uri.cpp: glTF uris: base64 data: URIs, relative file uris resolved
// inside the asset's folder, the paths tinygltf 2.7 will request for them, and the
// file-system callbacks through which tinygltf opens only those.
#include "renderer/scene/gltf_uri.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <vector>

#include "renderer/scene/json_reader.h"

namespace relief::gltf {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// True when `file` (normalised) lies in `root` or below it.
bool inside(const fs::path& file, const fs::path& root) {
    if (root.empty()) return false;
    auto f = file.begin();
    for (auto r = root.begin(); r != root.end(); ++r, ++f) {
        if (r->empty()) continue;  // a trailing separator
        if (f == file.end() || *f != *r) return false;
    }
    return true;
}

std::vector<std::string>& roots_storage() {
    static std::vector<std::string> roots;
    return roots;
}

/// True when the real path of `file` is inside one of the asset roots.
bool inside_asset_roots(const fs::path& file) {
    std::error_code ec;
    const fs::path real = fs::weakly_canonical(file, ec);
    if (ec) return false;
    for (const std::string& root : roots_storage()) {
        const fs::path r = fs::canonical(root, ec);
        if (!ec && inside(real, r)) return true;
    }
    return false;
}

}  // namespace

bool allowed_asset_file(const std::string& file, const std::string& base_dir) {
    std::error_code ec;
    const fs::path real = fs::canonical(file, ec);
    if (ec) return false;
    const fs::path base = fs::canonical(base_dir, ec);
    return (!ec && inside(real, base)) || inside_asset_roots(real);
}

namespace {

int hex_value(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/// The decoded size of a strict base64 payload; nullopt when it is not base64.
std::optional<uint64_t> base64_size(const std::string& payload) {
    size_t n = 0;
    while (n < payload.size() && (std::isalnum(static_cast<unsigned char>(payload[n])) ||
                                  payload[n] == '+' || payload[n] == '/'))
        ++n;
    size_t pad = 0;
    while (n + pad < payload.size() && payload[n + pad] == '=') ++pad;
    if (n + pad != payload.size() || pad > 2 || n % 4 == 1) return std::nullopt;
    return uint64_t(n / 4) * 3 + (n % 4 ? n % 4 - 1 : 0);
}

/// Percent-decodes a uri path; false on a malformed escape.
bool percent_decode(const std::string& uri, std::string& out) {
    out.clear();
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] != '%') {
            out += uri[i];
            continue;
        }
        if (i + 2 >= uri.size()) return false;
        const int hi = hex_value(uri[i + 1]), lo = hex_value(uri[i + 2]);
        if (hi < 0 || lo < 0) return false;
        out += char((hi << 4) | lo);
        i += 2;
    }
    return true;
}

/// True when the uri starts with a scheme ("http:", "file:", "C:").
bool has_scheme(const std::string& uri) {
    if (uri.empty() || !std::isalpha(static_cast<unsigned char>(uri[0]))) return false;
    for (char c : uri) {
        if (c == ':') return true;
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '+' && c != '-' && c != '.')
            return false;
    }
    return false;
}

// tinygltf file-system callbacks: only files approved by the document check, by the exact
// path tinygltf asks for. Images get a one-byte placeholder; OpenImageIO opens the real file.
bool fs_file_exists(const std::string& path, void* user) {
    return static_cast<const DocumentInfo*>(user)->files.count(path) != 0;
}

std::string fs_expand_path(const std::string& path, void*) { return path; }

bool fs_read_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                  void* user) {
    const auto& files = static_cast<const DocumentInfo*>(user)->files;
    const auto it = files.find(path);
    if (it == files.end()) {
        if (err) *err += "refusing to open " + path + "\n";
        return false;
    }
    if (!it->second.is_buffer) {
        out->assign(1, 0);
        return true;
    }
    out->resize(size_t(it->second.byte_length));
    std::ifstream in(it->second.path, std::ios::binary);
    in.read(reinterpret_cast<char*>(out->data()), std::streamsize(out->size()));
    if (!in || size_t(in.gcount()) != out->size()) {
        if (err) *err += "cannot read " + it->second.path + "\n";
        return false;
    }
    return true;
}

bool fs_write_file(std::string* err, const std::string& path, const std::vector<unsigned char>&,
                   void*) {
    if (err) *err += "refusing to write " + path + "\n";
    return false;
}

}  // namespace

void set_asset_roots(const std::vector<std::string>& roots) { roots_storage() = roots; }

const std::vector<std::string>& asset_roots() { return roots_storage(); }

namespace {
LightUnits& light_units_storage() {
    static LightUnits units = LightUnits::Photometric;
    return units;
}
}  // namespace

void set_light_units(LightUnits units) { light_units_storage() = units; }

LightUnits light_units() { return light_units_storage(); }

std::string tinygltf_request_path(const std::string& base_dir, const std::string& uri) {
    // Mirrors tinygltf 2.7's dlib::urldecode ('+' becomes a space) and JoinPath.
    std::string decoded;
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '+') {
            decoded += ' ';
        } else if (uri[i] == '%' && uri.size() > i + 2) {
            const int hi = std::max(hex_value(uri[i + 1]), 0);
            const int lo = std::max(hex_value(uri[i + 2]), 0);
            decoded += char((hi << 4) | lo);
            i += 2;
        } else {
            decoded += uri[i];
        }
    }
    if (base_dir.empty()) return decoded;
    return base_dir.back() == '/' ? base_dir + decoded : base_dir + "/" + decoded;
}

std::optional<uint64_t> UriChecker::check_data_uri(const std::string& uri, const std::string& path,
                                                   std::initializer_list<const char*> mimes) const {
    const size_t comma = uri.find(',');
    const std::string header = uri.substr(0, comma);
    for (const char* mime : mimes) {
        if (header != "data:" + std::string(mime) + ";base64") continue;
        const auto size = base64_size(uri.substr(comma + 1));
        if (!size || *size == 0) {
            error(path, "the data URI's payload is not valid base64");
            return std::nullopt;
        }
        return size;
    }
    error(path, "unsupported data URI \"" + header.substr(0, 40) +
                    "\"; expected base64 data of type " +
                    join_names(std::vector<std::string>(mimes.begin(), mimes.end())));
    return std::nullopt;
}

std::string UriChecker::resolve_uri(const std::string& uri, const std::string& path) const {
    const std::string shown = describe(json(uri));
    std::string decoded;
    if (uri.empty()) {
        error(path, "is empty");
    } else if (uri.find('\0') != std::string::npos) {
        error(path, shown + " contains a NUL character");
    } else if (has_scheme(uri)) {
        error(path, shown +
                        " is not a relative file path (only relative paths "
                        "and base64 data: URIs are supported)");
    } else if (!percent_decode(uri, decoded)) {
        error(path, shown + " has a malformed percent escape");
    } else if (decoded.find('\0') != std::string::npos) {
        error(path, shown + " contains an encoded NUL character");
    } else if (decoded[0] == '/' || decoded[0] == '\\') {
        error(path, shown +
                        " is an absolute path; uris are relative to the "
                        "asset's folder");
    } else {
        int depth = 0;
        for (const fs::path& part : fs::path(decoded)) {
            if (part == "..")
                --depth;
            else if (part != "." && !part.empty())
                ++depth;
            if (depth < 0) break;
        }
        const fs::path file = (fs::path(m_ctx.base_dir) / decoded).lexically_normal();
        std::error_code ec;
        const fs::file_status status = fs::status(file, ec);
        const std::string hint = asset_roots().empty() ? "; allow a folder with --asset-root"
                                                       : "; it is in no --asset-root either";
        if (depth < 0 && !inside_asset_roots(file)) {
            error(path, shown + " leaves the asset's folder through \"..\"" + hint);
        } else if (!fs::exists(status)) {
            error(path, "file not found: " + file.string());
        } else if (fs::is_directory(status)) {
            error(path, file.string() + " is a directory, not a file");
        } else if (!fs::is_regular_file(status)) {
            error(path, file.string() + " is not a regular file");
        } else if (const fs::path real = fs::canonical(file, ec);
                   ec || (!inside(real, fs::canonical(m_ctx.base_dir, ec)) &&
                          !inside_asset_roots(real))) {
            // Without this, a link inside the folder was followed anywhere (/etc/passwd read
            // as a buffer, a value of it quoted in the error).
            error(path, shown + " is a symbolic link to " + real.string() +
                            ", outside the asset's folder" + hint);
        } else {
            return file.string();
        }
        return "";
    }
    return "";
}

void UriChecker::approve(const std::string& uri, const std::string& file, bool is_buffer,
                         uint64_t byte_length, const std::string& path) {
    const std::string key = tinygltf_request_path(m_ctx.base_dir, uri);
    auto [it, inserted] = m_info.files.try_emplace(key, ApprovedFile{file, is_buffer, byte_length});
    if (inserted) return;
    if (it->second.path != file)
        error(path,
              "uri is ambiguous for the glTF reader with another uri naming " + it->second.path);
    else if (is_buffer)
        it->second = ApprovedFile{file, true, std::max(byte_length, it->second.byte_length)};
}

tinygltf::FsCallbacks approved_files_only(DocumentInfo& info) {
    return tinygltf::FsCallbacks{&fs_file_exists, &fs_expand_path, &fs_read_file, &fs_write_file,
                                 &info};
}

}  // namespace relief::gltf
