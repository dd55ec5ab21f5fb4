#pragma once
/// @file tool_io.hpp
/// The tool file (YAML, docs/file-formats.md "Tool file"): the reflectors' nests on the flange
/// beyond the chain's own reflector (smr 0, the robot file's reflector_in_flange) and a 6-DoF
/// probe's orientation on the flange. The campaign measures every nest it names at every pose;
/// the twin carries it (with its own deviations) as the truth.
#include "pa10/io/calibration_file.hpp"

#include <string>

namespace pa10::io {

/// Parse a tool file; errors name `origin`, the line and the key.
Tool parse_tool_yaml(const std::string& text, const std::string& origin);
Tool load_tool_yaml(const std::string& path);

}  // namespace pa10::io
