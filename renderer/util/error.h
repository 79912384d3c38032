// renderer/util/error.h: the project's error types and the problem list used by loaders.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace relief {

/// Where in the user's input something is: a file and a path inside it
/// (JSON path such as "materials[2].params.roughness", or "accessors[3].count").
struct Location {
    std::string file;
    std::string path;
    std::string str() const;
};

/// Bad input or usage: the tool prints the message and exits with code 2.
class InputError : public std::runtime_error {
  public:
    explicit InputError(const std::string& message) : std::runtime_error(message) {}
    InputError(const Location& where, const std::string& message)
        : std::runtime_error(where.str() + ": " + message) {}
};

/// Thrown by plugins on bad parameters, without a location; the loader adds it.
class ParamError : public std::runtime_error {
  public:
    ParamError(std::string param, const std::string& message)
        : std::runtime_error(message), m_param(std::move(param)) {}
    const std::string& param() const { return m_param; }

  private:
    std::string m_param;
};

/// Collects every problem in an input so that all are reported at once (yocto-gl validate()).
class ProblemList {
  public:
    void add(const Location& where, const std::string& message);
    void add(const std::string& file, const std::string& path, const std::string& message) {
        add(Location{file, path}, message);
    }
    bool empty() const { return m_items.empty(); }
    size_t size() const { return m_items.size(); }
    const std::vector<std::string>& items() const { return m_items; }
    /// Throws one InputError listing every problem, when there are any.
    void throw_if_any(const std::string& what) const;

  private:
    std::vector<std::string> m_items;
};

/// Joins a JSON path and a key or index: join_path("a", "b") == "a.b", join_path("a", 3) == "a[3]".
std::string join_path(const std::string& base, const std::string& key);
std::string join_path(const std::string& base, size_t index);

/// Joins names for messages: "a, b, c" (or "(none)" when there are none).
std::string join_names(const std::vector<std::string>& names);

}  // namespace relief
