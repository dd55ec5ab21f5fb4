#pragma once
// Reading `candump -L` lines: "(1702563456.123456) vcan0 081#0102030405060708".
#include "pa10/firmware_iface/protocol.hpp"

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace pa10::test {

struct CapturedFrame {
  double t = 0;  ///< s
  fw::Frame f;
};

inline std::vector<CapturedFrame> load_candump(const std::string& path) {
  std::ifstream in(path);
  std::vector<CapturedFrame> v;
  std::string line;
  while (std::getline(in, line)) {
    const auto l = line.find('('), r = line.find(')'), h = line.find('#');
    if (l == std::string::npos || r == std::string::npos || h == std::string::npos) continue;
    CapturedFrame rec{};
    rec.t = std::stod(line.substr(l + 1, r - l - 1));
    const auto sp = line.rfind(' ', h);
    const std::string id = line.substr(sp + 1, h - sp - 1);  // 3 hex digits: 11-bit, 8: 29-bit
    rec.f.id = static_cast<std::uint32_t>(std::stoul(id, nullptr, 16)) | (id.size() == 8 ? fw::kExtendedFlag : 0u);
    const std::string hex = line.substr(h + 1);
    rec.f.dlc = static_cast<std::uint8_t>(hex.size() / 2);
    for (int i = 0; i < rec.f.dlc && i < 8; ++i) rec.f.data[i] = static_cast<std::uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
    v.push_back(rec);
  }
  return v;
}

/// The identifier as candump writes it: 3 hex digits (11-bit) or 8 (29-bit).
inline std::string candump_id(std::uint32_t id) {
  char b[16];
  if (fw::is_extended(id)) {
    std::snprintf(b, sizeof b, "%08X", id & fw::kExtendedMask);
  } else {
    std::snprintf(b, sizeof b, "%03X", id);
  }
  return b;
}

}  // namespace pa10::test
