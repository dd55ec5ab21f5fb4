#pragma once
/// @file markup.hpp
/// Escaping text for XML and HTML (the URDF export, the report page).
#include <string>

namespace pa10::calib {

/// `& < > " '` as entities: safe in element text and in single- or double-quoted attributes.
inline std::string xml_escape(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      case '\'': o += "&#39;"; break;
      default: o += c;
    }
  }
  return o;
}

}  // namespace pa10::calib
