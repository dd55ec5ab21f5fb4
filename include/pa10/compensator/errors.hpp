#pragma once
/// @file errors.hpp
/// Typed exceptions for set-up, file and protocol errors (never thrown in the control loop).
/// Every message names the file, line, field, frame or packet that was wrong.
#include <stdexcept>
#include <string>

namespace pa10 {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be read or holds bad content. `what()` is "file:line: field: message".
class FileError : public Error {
 public:
  FileError(const std::string& file, int line, const std::string& field, const std::string& msg)
      : Error(format(file, line, field, msg)), file_(file), line_(line), field_(field) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }  ///< 1-based; 0 when not applicable
  const std::string& field() const { return field_; }

 private:
  static std::string format(const std::string& file, int line, const std::string& field,
                            const std::string& msg) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    s += ": ";
    if (!field.empty()) s += field + ": ";
    return s + msg;
  }
  std::string file_;
  int line_;
  std::string field_;
};

/// A computation could not deliver a trustworthy result (e.g. calibration did not converge).
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace pa10
