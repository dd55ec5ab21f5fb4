#pragma once
// One name table per enum: the names a file, an option or a message uses for its values. The
// table serves parse (an unknown name is an error listing the known ones), to_string, and the
// command line's checks (tools bind options straight into the enum through it).
#include "pa10/compensator/errors.hpp"

#include <string>
#include <utility>
#include <vector>

namespace pa10 {

template <class E>
struct EnumNames {
  std::string what;                               ///< what the value is ("loss", "network input")
  std::vector<std::pair<std::string, E>> table;   ///< name -> value, in the order a help lists them

  /// "a | b | c"
  std::string list() const {
    std::string s;
    for (const auto& [n, v] : table) s += (s.empty() ? "" : " | ") + n;
    return s;
  }
  /// The value of `name`, or nullptr where the table has none.
  const E* find(const std::string& name) const {
    for (const auto& [n, v] : table) {
      if (n == name) return &v;
    }
    return nullptr;
  }
  E parse(const std::string& name) const {
    if (const E* v = find(name)) return *v;
    throw Error("unknown " + what + " '" + name + "' (" + list() + ")");
  }
  std::string name(E value) const {
    for (const auto& [n, v] : table) {
      if (v == value) return n;
    }
    return "?";
  }
};

}  // namespace pa10
