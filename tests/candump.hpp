#pragma once
// Reading `candump -L` lines: "(1702563456.123456) vcan0 081#0102030405060708".
#include "pa10/firmware_iface/protocol.hpp"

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
    rec.f.id = static_cast<std::uint32_t>(std::stoul(line.substr(sp + 1, h - sp - 1), nullptr, 16));
    const std::string hex = line.substr(h + 1);
    rec.f.dlc = static_cast<std::uint8_t>(hex.size() / 2);
    for (int i = 0; i < rec.f.dlc && i < 8; ++i) rec.f.data[i] = static_cast<std::uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
    v.push_back(rec);
  }
  return v;
}

}  // namespace pa10::test
