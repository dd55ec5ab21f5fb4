#pragma once
/// @file text_file.hpp
/// Whole text files, as every reader and writer of the project takes them, and the ASCII case
/// folding their keywords and file extensions are compared with.
#include <string>

namespace pa10::io {

/// The bytes of `path`; throws pa10::FileError naming it ("cannot open <what>").
std::string read_text_file(const std::string& path, const std::string& what);
/// `text` to `path` as it is ('-': stdout); throws pa10::FileError naming the file when the
/// write fails.
void write_text_file(const std::string& path, const std::string& text);
/// `s` with A-Z turned to a-z (other bytes as they are).
std::string ascii_lower(std::string s);

}  // namespace pa10::io
