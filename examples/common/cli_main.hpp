// How every command-line tool here parses and fails: CLI11's message and exit status 2 for a bad
// command line (0 for --help), "tool: message" on stderr and exit status 2 for any error the run
// throws. And the numeric checks whose messages name a readable range.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>
#include <string>

namespace driver_kit {

// Parses, calls check() (which may throw CLI::ParseError for combinations CLI11 cannot state),
// then returns run()'s exit status.
template <class Check, class Run>
int cli_main(CLI::App& app, int argc, char** argv, const char* tool, const Check& check,
             const Run& run) {
  try {
    app.parse(argc, argv);
    check();
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return run();
  } catch (const std::exception& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return 2;
  }
}

// A number > 0 (CLI::PositiveNumber names the largest double in full in its message).
inline CLI::Validator positive() {
  return CLI::Validator(
      [](std::string& value) {
        double x = 0;
        if (!CLI::detail::lexical_cast(value, x) || !(x > 0)) {
          return "Value " + value + " must be a number > 0";
        }
        return std::string();
      },
      "> 0", "POSITIVE");
}

// A number >= 0.
inline CLI::Validator non_negative() {
  return CLI::Validator(
      [](std::string& value) {
        double x = 0;
        if (!CLI::detail::lexical_cast(value, x) || !(x >= 0)) {
          return "Value " + value + " must be a number >= 0";
        }
        return std::string();
      },
      ">= 0", "NONNEGATIVE");
}

}  // namespace driver_kit
