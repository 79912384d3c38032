// renderer/scene/json_reader.h: strict JSON for user-written files. Parsing reports syntax
// errors with line, column and byte offset, and duplicate keys and overflowing numbers with
// their JSON path; ObjectReader then reads typed, range-checked values and remembers which keys
// it was asked for, so that every key nobody read is reported as unknown (pbrt-v4's rule).
#pragma once

#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "renderer/math/math.h"
#include "renderer/util/error.h"

namespace relief {

/// Where problems of one input file go, and which paths already have a problem that later
/// checks should not repeat (a number that overflowed while parsing reads back as null).
class JsonContext {
  public:
    /// `file` names the input in every message; problems are added to `problems`.
    JsonContext(std::string file, ProblemList& problems)
        : m_file(std::move(file)), m_problems(problems) {}

    /// Adds a problem at a JSON path, unless that path was already reported while parsing.
    void error(const std::string& path, const std::string& message);
    /// Copies the problems of `other` (which must name the same file), skipping paths
    /// already reported while parsing.
    void absorb(const ProblemList& other);
    /// Records that `path` has been reported (see error()).
    void mark_reported(const std::string& path) { m_reported.insert(path); }

    /// The input's name, as given.
    const std::string& file() const { return m_file; }
    /// The list problems go to.
    ProblemList& problems() { return m_problems; }

  private:
    bool is_reported(const std::string& item) const;

    std::string m_file;
    ProblemList& m_problems;
    std::set<std::string> m_reported;
};

/// Parses JSON text. Malformed JSON is added as one problem with line, column and byte
/// offset; a duplicate key or a number too large for a double (1e999) is added with its JSON
/// path and parsing goes on (the number reads back as null). Returns null when the text is
/// not JSON at all.
nlohmann::json parse_json(const std::string& text, JsonContext& ctx);

/// An interval of accepted numbers, for messages like "must be in (0, 180), got 180".
struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool lo_open = false;
    bool hi_open = false;

    /// Any finite number.
    static Range any() { return {}; }
    /// x >= lo.
    static Range at_least(double lo) { return {lo, any().hi, false, false}; }
    /// x > lo.
    static Range above(double lo) { return {lo, any().hi, true, false}; }
    /// lo <= x <= hi.
    static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
    /// lo < x < hi.
    static Range open(double lo, double hi) { return {lo, hi, true, true}; }
    /// lo <= x < hi.
    static Range closed_open(double lo, double hi) { return {lo, hi, false, true}; }
    /// lo < x <= hi.
    static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }

    /// True when x lies in the interval.
    bool contains(double x) const;
    /// "must be >= 0", "must be in (0, 180)", ...; the bounds as format_number() writes them
    /// with `significant_digits`.
    std::string requirement(int significant_digits = 0) const;
};

/// A short description of a JSON value for messages: string "abc", 3.5, an array, null.
std::string describe_json(const nlohmann::json& value);

/// Formats a number as written by a person: 3, -0.5, 1e+20 (the shortest text that reads back
/// exactly), or rounded to `significant_digits` as printf's %g does when that is > 0.
std::string format_number(double x, int significant_digits = 0);

/// A JSON path of `key` inside `base`: base.key, or base["key with spaces"].
std::string key_path(const std::string& base, const std::string& key);

/// The name closest to `word` by edit distance when it looks like a typo of it, else "".
std::string closest_name(const std::string& word, const std::vector<std::string>& names);

/// The largest magnitude a number in a scene file or a glTF file may have. Relief computes in
/// 32-bit floats and Embree refuses rays beyond about 1.8e18: larger numbers turn into
/// infinities on the way (1e39 is inf as a float) and are refused where they are written.
inline constexpr double kMaxFileMagnitude = 1e18;

/// Checked reads of single values at a path; each returns false after reporting a problem.
/// Numbers beyond +-kMaxFileMagnitude, and (in scene files) nonzero numbers within 1e-30 of zero,
/// which would become 0 as floats, are refused.
bool read_number(JsonContext& ctx, const nlohmann::json& v, const std::string& path,
                 const Range& range, double& out);
bool read_integer(JsonContext& ctx, const nlohmann::json& v, const std::string& path,
                  const Range& range, long long& out);
bool read_string(JsonContext& ctx, const nlohmann::json& v, const std::string& path,
                 std::string& out);
/// A string from a fixed set; `what` names it in the message ("shape", "integrator").
bool read_enum(JsonContext& ctx, const nlohmann::json& v, const std::string& path,
               const std::vector<std::string>& values, const std::string& what, std::string& out);
/// [x, y, z] of finite numbers, each within `range`.
bool read_vec3(JsonContext& ctx, const nlohmann::json& v, const std::string& path,
               const Range& range, vec3& out);

/// Reads the keys of one JSON object. Every accessor marks its key as known, present or not;
/// finish() reports the keys nobody asked for ("comment" is always allowed).
class ObjectReader {
  public:
    /// Reports a problem when `value` is not an object; ok() is false then.
    ObjectReader(JsonContext& ctx, const nlohmann::json& value, std::string path);
    ObjectReader(const ObjectReader&) = delete;
    ObjectReader& operator=(const ObjectReader&) = delete;

    /// False when the value was not an object (already reported).
    bool ok() const { return m_object != nullptr; }
    /// The JSON path of this object.
    const std::string& path() const { return m_path; }
    /// The path of a key of this object.
    std::string path_of(const std::string& key) const { return key_path(m_path, key); }
    /// Where this reader reports problems.
    JsonContext& context() { return m_ctx; }

    /// The value of `key`, or nullptr when absent.
    const nlohmann::json* find(const std::string& key);
    /// True when `key` is present.
    bool has(const std::string& key) { return find(key) != nullptr; }
    /// The value of `key`; reports it as missing and returns nullptr when absent.
    const nlohmann::json* require(const std::string& key);

    // Typed reads: the value of `key`, or `fallback` when it is absent or (after reporting
    // the problem) wrong.

    /// A finite number within `range`.
    double get_number(const std::string& key, double fallback, const Range& range);
    /// get_number() as float.
    float get_float(const std::string& key, float fallback, const Range& range) {
        return float(get_number(key, fallback, range));
    }
    /// An integer (a number with no fractional part) within `range`.
    int get_int(const std::string& key, int fallback, const Range& range);
    /// true or false.
    bool get_bool(const std::string& key, bool fallback);
    /// Any string.
    std::string get_string(const std::string& key, const std::string& fallback);
    /// One of `values`; `what` names it in the message ("unknown shape ...").
    std::string get_enum(const std::string& key, const std::string& fallback,
                         const std::vector<std::string>& values, const std::string& what);
    /// [x, y, z] of finite numbers.
    vec3 get_vec3(const std::string& key, const vec3& fallback);
    /// [r, g, b], each >= 0.
    Color get_color(const std::string& key, const Color& fallback);

    /// Reports every key that no accessor asked for, with the keys that are valid here.
    void finish();
    /// Suppresses finish(): used when an earlier error (an unknown type) makes the set of
    /// valid keys unknowable, so that one mistake gives one message.
    void skip_unknown_keys() { m_skip_unknown = true; }

  private:
    JsonContext& m_ctx;
    const nlohmann::json* m_object = nullptr;
    std::string m_path;
    std::vector<std::string> m_known;
    bool m_skip_unknown = false;
};

}  // namespace relief
