// What the fuzz harnesses share: a reader that turns the fuzzer's bytes into small values, and
// the two ways a harness ends. An input may make dynroute throw one of its own exceptions (that is
// the contract for bad input: returned to the fuzzer as a normal run); any other exception, a
// broken invariant (FUZZ_CHECK) or a sanitizer report is a crash that libFuzzer saves.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include "dynroute/core/error.hpp"

namespace dynroute::fuzz {

// Fails the run with the condition and where it was checked.
[[noreturn]] inline void invariant_broken(const char* what, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: invariant broken: %s\n", file, line, what);
  std::abort();
}

#define FUZZ_CHECK(cond) \
  ((cond) ? static_cast<void>(0) : ::dynroute::fuzz::invariant_broken(#cond, __FILE__, __LINE__))

// Consumes the input from the front: small integers for shapes, then the rest as text.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  bool empty() const noexcept { return pos_ >= size_; }
  // The next byte (0 once the input is used up).
  std::uint8_t byte() noexcept { return pos_ < size_ ? data_[pos_++] : 0; }
  // A value in [0, bound) from the next byte (bound <= 256).
  std::uint32_t below(std::uint32_t bound) noexcept { return bound == 0 ? 0 : byte() % bound; }
  std::string_view rest() noexcept {
    const std::string_view out(reinterpret_cast<const char*>(data_) + pos_,
                               pos_ < size_ ? size_ - pos_ : 0);
    pos_ = size_;
    return out;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// Runs body; dynroute's own exceptions are an accepted outcome (bad input reported), anything
// else escaping is a crash. Returns whether body completed.
template <class Body>
bool accepts(Body&& body) {
  try {
    body();
    return true;
  } catch (const dynroute::Error& e) {
    FUZZ_CHECK(e.what()[0] != '\0');  // every error says something
    if (std::getenv("DYNROUTE_FUZZ_VERBOSE") != nullptr)
      std::fprintf(stderr, "refused: %s\n", e.what());
    return false;
  }
}

}  // namespace dynroute::fuzz
