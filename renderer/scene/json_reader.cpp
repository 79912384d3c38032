// renderer/scene/json_reader.cpp: strict JSON parsing with locations, and checked reads.
#include "renderer/scene/json_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace relief {

using nlohmann::json;

namespace {

/// Deeper nesting than any scene needs; bounded so hostile input cannot exhaust the stack.
constexpr size_t kMaxJsonDepth = 128;
/// Overflowing numbers reported before giving up on re-parsing.
constexpr int kMaxOverflows = 64;

struct LineColumn {
    size_t line = 1, column = 1;
};

LineColumn line_column(const std::string& text, size_t offset) {
    LineColumn lc;
    for (size_t i = 0; i < offset && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++lc.line;
            lc.column = 1;
        } else {
            ++lc.column;
        }
    }
    return lc;
}

/// Builds the DOM like nlohmann's own parser while tracking the JSON path of every value, so
/// that duplicate keys and overflowing numbers can be reported where they are.
class LocatingSax final : public nlohmann::json_sax<json> {
  public:
    json root;
    std::vector<std::pair<std::string, std::string>> problems;  ///< (path, message)
    bool overflow = false;   ///< stopped at a number too large for a double
    bool too_deep = false;   ///< stopped at kMaxJsonDepth
    std::string error_path;  ///< where it stopped
    std::string error_message;
    size_t error_offset = 0;
    std::string error_token;

    bool null() override { return put(json(nullptr)); }
    bool boolean(bool v) override { return put(json(v)); }
    bool number_integer(number_integer_t v) override { return put(json(v)); }
    bool number_unsigned(number_unsigned_t v) override { return put(json(v)); }
    bool number_float(number_float_t v, const string_t&) override { return put(json(v)); }
    bool string(string_t& v) override { return put(json(std::move(v))); }
    bool binary(binary_t& v) override {
        return put(json::binary(static_cast<binary_t::container_type&>(v)));
    }

    bool start_object(size_t) override { return open(json::object()); }
    bool start_array(size_t) override { return open(json::array()); }
    bool end_object() override { return close(); }
    bool end_array() override { return close(); }

    bool key(string_t& k) override {
        Frame& f = m_stack.back();
        f.key = k;
        if (f.node->contains(k))
            problems.emplace_back(key_path(f.path, k),
                                  "duplicate key (a JSON object must not repeat a key)");
        return true;
    }

    bool parse_error(size_t position, const std::string& token,
                     const nlohmann::detail::exception& ex) override {
        error_offset = position;
        error_token = token;
        error_path = m_stack.empty() ? "" : child_path();
        error_message = ex.what();
        overflow = ex.id == 406;
        // Drop nlohmann's "[json.exception.parse_error.101] " prefix.
        const size_t close_bracket = error_message.find("] ");
        if (error_message.rfind("[json.exception.", 0) == 0 && close_bracket != std::string::npos)
            error_message = error_message.substr(close_bracket + 2);
        return false;
    }

  private:
    struct Frame {
        json* node;
        std::string path;
        std::string key;
        size_t index = 0;
    };

    std::string child_path() const {
        const Frame& f = m_stack.back();
        return f.node->is_array() ? join_path(f.path, f.index) : key_path(f.path, f.key);
    }

    /// Stores a value in its parent and returns where it now lives.
    json* place(json&& v) {
        if (m_stack.empty()) {
            root = std::move(v);
            return &root;
        }
        Frame& f = m_stack.back();
        if (f.node->is_array()) {
            f.node->push_back(std::move(v));
            ++f.index;
            return &f.node->back();
        }
        json& slot = (*f.node)[f.key];
        slot = std::move(v);
        return &slot;
    }

    bool put(json&& v) {
        place(std::move(v));
        return true;
    }

    bool open(json&& container) {
        const std::string path = m_stack.empty() ? "" : child_path();
        if (m_stack.size() >= kMaxJsonDepth) {
            too_deep = true;
            error_path = path;
            return false;
        }
        json* node = place(std::move(container));
        m_stack.push_back(Frame{node, path, "", 0});
        return true;
    }

    bool close() {
        m_stack.pop_back();
        return true;
    }

    std::vector<Frame> m_stack;
};

/// Overwrites the overflowing number token that ends at `end` with "null" plus spaces, so
/// that offsets of everything after it are unchanged.
bool blank_token(std::string& text, size_t end, const std::string& token) {
    size_t start = end >= token.size() ? end - token.size() : std::string::npos;
    if (start == std::string::npos || text.compare(start, token.size(), token) != 0)
        start = text.rfind(token, end);
    if (start == std::string::npos || token.size() < 4) return false;
    text.replace(start, token.size(), "null" + std::string(token.size() - 4, ' '));
    return true;
}

size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diagonal = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t above = row[j];
            const size_t cost = std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1;
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + cost});
            diagonal = above;
        }
    }
    return row[b.size()];
}

std::string unknown_value_message(const std::string& what, const std::string& value,
                                  const std::vector<std::string>& values) {
    std::string msg =
        "unknown " + what + " \"" + value + "\"; expected one of " + join_names(values);
    const std::string guess = closest_name(value, values);
    if (!guess.empty()) msg += " (did you mean \"" + guess + "\"?)";
    return msg;
}

}  // namespace

void JsonContext::error(const std::string& path, const std::string& message) {
    if (m_reported.count(path)) return;
    m_problems.add(m_file, path, message);
}

bool JsonContext::is_reported(const std::string& item) const {
    for (const std::string& path : m_reported) {
        const std::string prefix = Location{m_file, path}.str() + ": ";
        if (item.rfind(prefix, 0) == 0) return true;
    }
    return false;
}

void JsonContext::absorb(const ProblemList& other) {
    for (const std::string& item : other.items()) {
        if (is_reported(item)) continue;
        // Items are "location: message"; splitting at the first ": " and adding the halves
        // back reproduces the item exactly.
        const size_t split = item.find(": ");
        if (split == std::string::npos)
            m_problems.add(Location{item, ""}, "");
        else
            m_problems.add(Location{item.substr(0, split), ""}, item.substr(split + 2));
    }
}

json parse_json(const std::string& text, JsonContext& ctx) {
    std::string work = text;
    for (int attempt = 0;; ++attempt) {
        LocatingSax sax;
        const bool ok = json::sax_parse(work, &sax, json::input_format_t::json, true, false);
        if (ok) {
            for (const auto& [path, message] : sax.problems) ctx.error(path, message);
            return std::move(sax.root);
        }
        const LineColumn lc = line_column(text, sax.error_offset);
        const std::string where = "line " + std::to_string(lc.line) + ", column " +
                                  std::to_string(lc.column) + ", byte " +
                                  std::to_string(sax.error_offset);
        if (sax.too_deep) {
            ctx.error(sax.error_path,
                      "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
            return json();
        }
        if (sax.overflow && attempt < kMaxOverflows &&
            blank_token(work, sax.error_offset, sax.error_token)) {
            ctx.error(sax.error_path, "number " + sax.error_token +
                                          " is out of range (not a finite double) at " + where);
            ctx.mark_reported(sax.error_path);
            continue;
        }
        // A syntax error: the message from nlohmann already says "parse error at line L,
        // column C"; the byte offset is added for editors that jump by offset.
        ctx.problems().add(ctx.file(), "",
                           "invalid JSON: " + sax.error_message + " (byte " +
                               std::to_string(sax.error_offset) + ")");
        return json();
    }
}

bool Range::contains(double x) const {
    const bool above_lo = lo_open ? x > lo : x >= lo;
    const bool below_hi = hi_open ? x < hi : x <= hi;
    return above_lo && below_hi;
}

std::string Range::requirement(int significant_digits) const {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    const auto text = [&](double x) { return format_number(x, significant_digits); };
    if (has_lo && has_hi)
        return "must be in " + std::string(lo_open ? "(" : "[") + text(lo) + ", " + text(hi) +
               (hi_open ? ")" : "]");
    if (has_lo) return std::string("must be ") + (lo_open ? "> " : ">= ") + text(lo);
    if (has_hi) return std::string("must be ") + (hi_open ? "< " : "<= ") + text(hi);
    return "must be finite";
}

std::string describe_json(const json& v) {
    switch (v.type()) {
        case json::value_t::null:
            return "null";
        case json::value_t::boolean:
            return v.get<bool>() ? "true" : "false";
        case json::value_t::string: {
            std::string s = v.get<std::string>();
            if (s.size() > 40) s = s.substr(0, 37) + "...";
            return "string " + json(s).dump();
        }
        case json::value_t::array:
            return "an array of " + std::to_string(v.size());
        case json::value_t::object:
            return "an object";
        case json::value_t::number_integer:
        case json::value_t::number_unsigned:
            return v.dump();
        case json::value_t::number_float:
            return format_number(v.get<double>());
        default:
            return "a " + std::string(v.type_name());
    }
}

std::string format_number(double x, int significant_digits) {
    if (significant_digits <= 0) return fmt::format("{}", x);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", significant_digits, x);
    return buf;
}

std::string key_path(const std::string& base, const std::string& key) {
    const bool plain =
        !key.empty() && (std::isalpha(static_cast<unsigned char>(key[0])) || key[0] == '_') &&
        std::all_of(key.begin(), key.end(),
                    [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
    return plain ? join_path(base, key) : base + "[" + json(key).dump() + "]";
}

std::string closest_name(const std::string& word, const std::vector<std::string>& names) {
    std::string best;
    // A typo is a few edits away (more for longer words), or the start of the name.
    // Among equals, the fewest edits: `--sp` is `--spp` rather than `--spp-range`.
    size_t best_distance = std::max<size_t>(2, word.size() / 3) + 1, best_edits = SIZE_MAX;
    for (const std::string& name : names) {
        const bool prefix = word.size() >= 3 && name.size() > word.size() &&
                            name.compare(0, word.size(), word) == 0;
        const size_t edits = edit_distance(word, name);
        const size_t d = prefix ? 1 : edits;
        if (d < best_distance || (d == best_distance && edits < best_edits)) {
            best_distance = d;
            best_edits = edits;
            best = name;
        }
    }
    return best;
}

bool read_number(JsonContext& ctx, const json& v, const std::string& path, const Range& range,
                 double& out) {
    if (!v.is_number()) {
        ctx.error(path, "expected a number, got " + describe_json(v));
        return false;
    }
    const double x = v.get<double>();
    if (!std::isfinite(x)) {
        ctx.error(path, "must be finite, got " + describe_json(v));
        return false;
    }
    if (std::abs(x) > kMaxFileMagnitude) {
        ctx.error(path, "must be within +-1e18 (Relief computes in 32-bit floats), got " +
                            describe_json(v));
        return false;
    }
    if (x != 0.0 && std::abs(x) < 1e-30) {
        ctx.error(path, "is too close to zero for a 32-bit float (below 1e-30 in magnitude), got " +
                            describe_json(v));
        return false;
    }
    if (!range.contains(x)) {
        ctx.error(path, range.requirement() + ", got " + describe_json(v));
        return false;
    }
    out = x;
    return true;
}

bool read_integer(JsonContext& ctx, const json& v, const std::string& path, const Range& range,
                  long long& out) {
    const bool integral =
        v.is_number_integer() || (v.is_number_float() && std::isfinite(v.get<double>()) &&
                                  std::floor(v.get<double>()) == v.get<double>());
    if (!integral) {
        ctx.error(path, "expected an integer, got " + describe_json(v));
        return false;
    }
    double x = 0.0;
    if (!read_number(ctx, v, path, range, x)) return false;
    // Ranges of integer keys are far inside +-2^53, so the double is exact here.
    out = (long long)x;
    return true;
}

bool read_string(JsonContext& ctx, const json& v, const std::string& path, std::string& out) {
    if (!v.is_string()) {
        ctx.error(path, "expected a string, got " + describe_json(v));
        return false;
    }
    out = v.get<std::string>();
    return true;
}

bool read_enum(JsonContext& ctx, const json& v, const std::string& path,
               const std::vector<std::string>& values, const std::string& what, std::string& out) {
    std::string s;
    if (!read_string(ctx, v, path, s)) return false;
    if (std::find(values.begin(), values.end(), s) == values.end()) {
        ctx.error(path, unknown_value_message(what, s, values));
        return false;
    }
    out = s;
    return true;
}

bool read_vec3(JsonContext& ctx, const json& v, const std::string& path, const Range& range,
               vec3& out) {
    if (!v.is_array() || v.size() != 3) {
        ctx.error(path, "expected [x, y, z], got " + describe_json(v));
        return false;
    }
    vec3 r(0.0f);
    bool ok = true;
    for (size_t i = 0; i < 3; ++i) {
        double x = 0.0;
        if (read_number(ctx, v[i], join_path(path, i), range, x))
            r[int(i)] = float(x);
        else
            ok = false;
    }
    if (ok) out = r;
    return ok;
}

ObjectReader::ObjectReader(JsonContext& ctx, const json& value, std::string path)
    : m_ctx(ctx), m_path(std::move(path)) {
    if (value.is_object())
        m_object = &value;
    else
        ctx.error(m_path, "expected an object, got " + describe_json(value));
}

const json* ObjectReader::find(const std::string& key) {
    if (std::find(m_known.begin(), m_known.end(), key) == m_known.end()) m_known.push_back(key);
    if (!m_object) return nullptr;
    const auto it = m_object->find(key);
    return it == m_object->end() ? nullptr : &*it;
}

const json* ObjectReader::require(const std::string& key) {
    const json* v = find(key);
    if (!v && m_object) m_ctx.error(path_of(key), "required key is missing");
    return v;
}

double ObjectReader::get_number(const std::string& key, double fallback, const Range& range) {
    const json* v = find(key);
    double x = fallback;
    if (v) read_number(m_ctx, *v, path_of(key), range, x);
    return x;
}

int ObjectReader::get_int(const std::string& key, int fallback, const Range& range) {
    const json* v = find(key);
    long long x = fallback;
    if (v && !read_integer(m_ctx, *v, path_of(key), range, x)) x = fallback;
    return int(x);
}

bool ObjectReader::get_bool(const std::string& key, bool fallback) {
    const json* v = find(key);
    if (!v) return fallback;
    if (!v->is_boolean()) {
        m_ctx.error(path_of(key), "expected true or false, got " + describe_json(*v));
        return fallback;
    }
    return v->get<bool>();
}

std::string ObjectReader::get_string(const std::string& key, const std::string& fallback) {
    const json* v = find(key);
    std::string s = fallback;
    if (v && !read_string(m_ctx, *v, path_of(key), s)) s = fallback;
    return s;
}

std::string ObjectReader::get_enum(const std::string& key, const std::string& fallback,
                                   const std::vector<std::string>& values,
                                   const std::string& what) {
    const json* v = find(key);
    std::string s = fallback;
    if (v && !read_enum(m_ctx, *v, path_of(key), values, what, s)) s = fallback;
    return s;
}

vec3 ObjectReader::get_vec3(const std::string& key, const vec3& fallback) {
    const json* v = find(key);
    vec3 r = fallback;
    if (v && !read_vec3(m_ctx, *v, path_of(key), Range::any(), r)) r = fallback;
    return r;
}

Color ObjectReader::get_color(const std::string& key, const Color& fallback) {
    const json* v = find(key);
    vec3 r = fallback;
    if (!v) return r;
    if (!v->is_array() || v->size() != 3) {
        m_ctx.error(path_of(key), "expected [r, g, b], got " + describe_json(*v));
        return fallback;
    }
    if (!read_vec3(m_ctx, *v, path_of(key), Range::at_least(0.0), r)) r = fallback;
    return r;
}

void ObjectReader::finish() {
    if (!m_object || m_skip_unknown) return;
    for (const auto& [key, value] : m_object->items()) {
        if (std::find(m_known.begin(), m_known.end(), key) != m_known.end()) continue;
        if (key == "comment") {
            if (!value.is_string())
                m_ctx.error(path_of(key), "expected a string, got " + describe_json(value));
            continue;
        }
        std::string msg = "unknown key; expected one of " + join_names(m_known);
        const std::string guess = closest_name(key, m_known);
        if (!guess.empty()) msg += " (did you mean \"" + guess + "\"?)";
        m_ctx.error(path_of(key), msg);
    }
}

}  // namespace relief
