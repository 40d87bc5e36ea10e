// Exception types. Every error a caller can cause throws one of these, with a message that names
// the bad value and where it came from (file:line for parsers). Internal invariants use assert.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

namespace dynroute {

// Base of every dynroute exception.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A caller passed a value the function cannot accept (id out of range, NaN weight, k == 0, ...).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

// A name (SUMO edge id, junction id, ...) that the network does not contain.
class UnknownId : public Error {
 public:
  UnknownId(std::string kind, std::string id)
      : Error("unknown " + kind + " id '" + id + "'"), kind_(std::move(kind)), id_(std::move(id)) {}
  const std::string& kind() const noexcept { return kind_; }
  const std::string& id() const noexcept { return id_; }

 private:
  std::string kind_;
  std::string id_;
};

// A file (or stream) could not be read or does not follow its format. line() is 1-based; 0 if the
// problem concerns the whole file (cannot open, truncated, ...).
class ParseError : public Error {
 public:
  ParseError(std::string source, std::size_t line, const std::string& message)
      : Error(format(source, line, message)), source_(std::move(source)), line_(line) {}
  const std::string& source() const noexcept { return source_; }
  std::size_t line() const noexcept { return line_; }

 private:
  static std::string format(const std::string& source, std::size_t line,
                            const std::string& message) {
    std::string out = source;
    if (line > 0) {
      out += ':';
      out += std::to_string(line);
    }
    out += ": ";
    out += message;
    return out;
  }
  std::string source_;
  std::size_t line_;
};

}  // namespace dynroute
