// What a language model is to dynroute: a prompt in, a reply text out (LlmBackend), and the ways
// asking one can fail (LlmFailure). No HTTP here: llm/openai_backend.hpp is one backend, a test's
// scripted fake is another.
//
// Contract
//   An LlmBackend is any type with `LlmReply complete(const LlmRequest&)`, safe to call from
//   several threads at once (LlmPolicy sends a batch concurrently). The request carries a system
//   and a user message and the reply's shape: {"choice": integer in [1, choices], "reason":
//   string of at most max_reason_chars}; a backend forwards that shape to its server (a JSON
//   schema) where it can. A backend that gets no usable reply throws LlmError with its cause.
//   LlmPolicy adds the causes found in the reply itself (malformed, out of range, illegal) and
//   the batch deadline.
#pragma once

#include <concepts>
#include <cstddef>
#include <string>
#include <string_view>

#include "dynroute/decision/policy.hpp"

namespace dynroute::llm {

struct LlmRequest {
  std::string system;                  // the role and the answer format
  std::string user;                    // the decision, in the shape of the paper's appendix
  std::size_t choices = 0;             // the reply's choice is in [1, choices]
  std::size_t max_reason_chars = 240;  // the reply's reason is at most this long
};

struct LlmReply {
  std::string content;      // the model's message, expected to be the JSON object
  long prompt_tokens = -1;  // as the server reports them; -1: not reported
  long completion_tokens = -1;
};

// Why a decision did not come from the model. The first five come from backends, the others
// from LlmPolicy.
enum class LlmFailure : unsigned char {
  unreachable,   // no connection (refused, reset, closed before a reply)
  timeout,       // connect or read timeout
  http_status,   // the server answered with an HTTP error
  bad_response,  // the HTTP body is not an OpenAI chat completion
  circuit_open,  // too many failures in a row: the backend is resting
  malformed,     // the model's message is not the JSON object asked for
  out_of_range,  // its choice is not one of the candidates
  illegal,       // its choice breaks a forbidden or mandatory edge while a legal one exists
  deadline,      // the batch's deadline passed before the reply came
};
inline constexpr std::size_t llm_failure_count = 9;

inline std::string_view failure_name(LlmFailure f) noexcept {
  constexpr std::string_view names[llm_failure_count] = {
      "unreachable", "timeout",      "http_status", "bad_response", "circuit_open",
      "malformed",   "out_of_range", "illegal",     "deadline"};
  return names[static_cast<std::size_t>(f)];
}

// A PolicyFailure with its cause (and, for http_status, the status): FallbackChain and
// LlmPolicy both understand it.
class LlmError : public decision::PolicyFailure {
 public:
  LlmError(LlmFailure cause, const std::string& message, int http_status = 0)
      : PolicyFailure(std::string(failure_name(cause)) + ": " + message),
        cause_(cause),
        http_status_(http_status) {}
  LlmFailure cause() const noexcept { return cause_; }
  int http_status() const noexcept { return http_status_; }

 private:
  LlmFailure cause_;
  int http_status_;
};

namespace detail {

// Up to `bytes` of `text` for an error message or a log: cut at a UTF-8 character boundary,
// invalid UTF-8 and control characters other than newline and tab replaced by '?', so that the
// text can go into JSON as it is.
inline std::string printable(std::string_view text, std::size_t bytes) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const auto lead = static_cast<unsigned char>(text[i]);
    std::size_t length = lead < 0x80           ? 1
                         : (lead >> 5) == 0x6  ? 2
                         : (lead >> 4) == 0xE  ? 3
                         : (lead >> 3) == 0x1E ? 4
                                               : 0;
    bool valid = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; valid && k < length; ++k) {
      valid = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    }
    if (valid && length == 1 && lead < 0x20 && lead != '\n' && lead != '\t') valid = false;
    if (valid && length > 1) {  // no overlong forms, surrogates or code points past U+10FFFF
      const auto second = static_cast<unsigned char>(text[i + 1]);
      valid = !(lead == 0xC0 || lead == 0xC1 || (lead == 0xE0 && second < 0xA0) ||
                (lead == 0xED && second >= 0xA0) || (lead == 0xF0 && second < 0x90) ||
                (lead == 0xF4 && second >= 0x90) || lead > 0xF4);
    }
    if (!valid) length = 1;
    if (out.size() + length > bytes) break;
    if (valid) {
      out.append(text.substr(i, length));
    } else {
      out += '?';
    }
    i += length;
  }
  return out;
}

}  // namespace detail

template <class B>
concept LlmBackend = requires(B& backend, const LlmRequest& request) {
  { backend.complete(request) } -> std::same_as<LlmReply>;
};

}  // namespace dynroute::llm
