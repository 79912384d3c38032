// renderer/util/error.cpp
#include "renderer/util/error.h"

namespace relief {

std::string Location::str() const {
    if (path.empty()) return file;
    if (file.empty()) return path;
    return file + ": " + path;
}

void ProblemList::add(const Location& where, const std::string& message) {
    m_items.push_back(where.str() + ": " + message);
}

void ProblemList::throw_if_any(const std::string& what) const {
    if (m_items.empty()) return;
    std::string msg = what + ": " + std::to_string(m_items.size()) +
                      (m_items.size() == 1 ? " problem" : " problems");
    for (const std::string& item : m_items) msg += "\n  " + item;
    throw InputError(msg);
}

std::string join_path(const std::string& base, const std::string& key) {
    return base.empty() ? key : base + "." + key;
}
std::string join_path(const std::string& base, size_t index) {
    return base + "[" + std::to_string(index) + "]";
}

std::string join_names(const std::vector<std::string>& names) {
    std::string s;
    for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
    return s.empty() ? "(none)" : s;
}

}  // namespace relief
