// renderer/scene/gltf_checker.h: typed reads of a glTF document's JSON for the document check
// (gltf_validate.cpp): each looks a member up, checks its type and range, and reports what is
// wrong with the member's JSON path. Private to renderer/scene.
#pragma once

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "renderer/scene/gltf_private.h"
#include "renderer/scene/json_reader.h"

namespace relief::gltf {

/// tinygltf keeps indices and sparse fields in an int.
inline constexpr uint64_t kMaxInt = 2147483647;
/// Numbers in messages are rounded like printf's %g: "must be in (0, 3.14159)".
inline constexpr int kMessageDigits = 6;

/// Typed member lookups that report what is wrong with the JSON path.
class Checker {
  public:
    using json = nlohmann::json;

    Checker(const std::string& file, ProblemList& problems) : m_file(file), m_problems(problems) {}

    void error(const std::string& path, const std::string& message) const {
        m_problems.add(m_file, path, message);
    }

    const json* member(const json& obj, const char* key, const std::string& path,
                       bool required) const {
        const auto it = obj.find(key);
        if (it != obj.end()) return &*it;
        if (required) error(join_path(path, key), "required member is missing");
        return nullptr;
    }

    const json* object(const json& obj, const char* key, const std::string& path,
                       bool required = false) const {
        const json* v = member(obj, key, path, required);
        if (v && !v->is_object()) {
            error(join_path(path, key), "expected an object, got " + describe(*v));
            return nullptr;
        }
        return v;
    }

    const json* array(const json& obj, const char* key, const std::string& path,
                      bool required = false, size_t min_size = 0) const {
        const json* v = member(obj, key, path, required);
        if (!v) return nullptr;
        if (!v->is_array()) {
            error(join_path(path, key), "expected an array, got " + describe(*v));
            return nullptr;
        }
        if (v->size() < min_size) {
            error(join_path(path, key), "needs at least " + std::to_string(min_size) +
                                            (min_size == 1 ? " element" : " elements"));
            return nullptr;
        }
        return v;
    }

    std::optional<uint64_t> uint_value(const json& v, const std::string& path, uint64_t min,
                                       uint64_t max) const {
        if (!v.is_number_integer() || (!v.is_number_unsigned() && v.get<int64_t>() < 0)) {
            error(path, "expected a non-negative integer, got " + describe(v));
            return std::nullopt;
        }
        const uint64_t x = v.get<uint64_t>();
        if (x < min || x > max) {
            error(path, "must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                            "], got " + std::to_string(x));
            return std::nullopt;
        }
        return x;
    }

    std::optional<uint64_t> uint(const json& obj, const char* key, const std::string& path,
                                 bool required, uint64_t min = 0,
                                 uint64_t max = std::numeric_limits<uint64_t>::max()) const {
        const json* v = member(obj, key, path, required);
        if (!v) return std::nullopt;
        return uint_value(*v, join_path(path, key), min, max);
    }

    std::optional<uint64_t> index_value(const json& v, const std::string& path, size_t count,
                                        const char* target) const {
        if (!v.is_number_integer() || (!v.is_number_unsigned() && v.get<int64_t>() < 0)) {
            error(path, std::string("expected an index into ") + target + ", got " + describe(v));
            return std::nullopt;
        }
        const uint64_t x = v.get<uint64_t>();
        if (x >= count || x > kMaxInt) {
            error(path,
                  "index " + std::to_string(x) + " is out of range: the file has " +
                      (count ? std::to_string(count) + " " + target : std::string("no ") + target));
            return std::nullopt;
        }
        return x;
    }

    std::optional<uint64_t> index(const json& obj, const char* key, const std::string& path,
                                  size_t count, const char* target, bool required = false) const {
        const json* v = member(obj, key, path, required);
        if (!v) return std::nullopt;
        return index_value(*v, join_path(path, key), count, target);
    }

    std::optional<double> number_value(const json& v, const std::string& path, Range range) const {
        if (!v.is_number()) {
            error(path, "expected a number, got " + describe(v));
            return std::nullopt;
        }
        const double x = v.get<double>();
        if (!std::isfinite(x) || !range.contains(x)) {
            error(path, range.requirement(kMessageDigits) + ", got " + describe(v));
            return std::nullopt;
        }
        if (std::abs(x) > kMaxFileMagnitude) {
            error(path,
                  "must be within +-1e18 (Relief computes in 32-bit floats), got " + describe(v));
            return std::nullopt;
        }
        return x;
    }

    std::optional<double> number(const json& obj, const char* key, const std::string& path,
                                 bool required, Range range = {}) const {
        const json* v = member(obj, key, path, required);
        if (!v) return std::nullopt;
        return number_value(*v, join_path(path, key), range);
    }

    /// A fixed-size array of numbers (size 0: any size); false after reporting.
    bool numbers(const json& obj, const char* key, const std::string& path, size_t size,
                 Range range = {}) const {
        const json* v = member(obj, key, path, false);
        if (!v) return true;
        const std::string p = join_path(path, key);
        if (!v->is_array() || (size != 0 && v->size() != size)) {
            error(p, "expected an array of " + (size ? std::to_string(size) + " " : "") +
                         "numbers, got " + describe(*v));
            return false;
        }
        bool ok = true;
        for (size_t i = 0; i < v->size(); ++i)
            ok = number_value((*v)[i], join_path(p, i), range).has_value() && ok;
        return ok;
    }

    std::optional<std::string> string(const json& obj, const char* key, const std::string& path,
                                      bool required = false) const {
        const json* v = member(obj, key, path, required);
        if (!v) return std::nullopt;
        if (!v->is_string()) {
            error(join_path(path, key), "expected a string, got " + describe(*v));
            return std::nullopt;
        }
        return v->get<std::string>();
    }

    std::optional<bool> boolean(const json& obj, const char* key, const std::string& path) const {
        const json* v = member(obj, key, path, false);
        if (!v) return std::nullopt;
        if (!v->is_boolean()) {
            error(join_path(path, key), "expected true or false, got " + describe(*v));
            return std::nullopt;
        }
        return v->get<bool>();
    }

    std::optional<int64_t> int_enum(const json& obj, const char* key, const std::string& path,
                                    std::initializer_list<int64_t> values,
                                    bool required = false) const {
        const json* v = member(obj, key, path, required);
        if (!v) return std::nullopt;
        if (v->is_number_integer())
            for (int64_t e : values)
                if (v->get<int64_t>() == e) return e;
        std::string list;
        for (int64_t e : values) list += (list.empty() ? "" : ", ") + std::to_string(e);
        error(join_path(path, key), "expected one of " + list + ", got " + describe(*v));
        return std::nullopt;
    }

    std::optional<std::string> string_enum(const json& obj, const char* key,
                                           const std::string& path,
                                           std::initializer_list<const char*> values,
                                           bool required = false) const {
        const json* v = member(obj, key, path, required);
        if (!v) return std::nullopt;
        if (v->is_string())
            for (const char* e : values)
                if (v->get<std::string>() == e) return std::string(e);
        std::string list;
        for (const char* e : values) list += (list.empty() ? "\"" : ", \"") + std::string(e) + "\"";
        error(join_path(path, key), "expected one of " + list + ", got " + describe(*v));
        return std::nullopt;
    }

  private:
    const std::string& m_file;
    ProblemList& m_problems;
};

}  // namespace relief::gltf
