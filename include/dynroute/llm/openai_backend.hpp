// OpenAiBackend: an LlmBackend over any OpenAI-compatible chat completions endpoint (llama.cpp's
// llama-server, vLLM, Ollama, examples/llm/serve). Needs the dynroute::llm component
// (cpp-httplib and nlohmann_json); the core and dynroute.hpp stay free of both.
//
// Contract
//   complete(request) POSTs {base_url}/chat/completions with the model, a system and a user
//   message, temperature, seed, max_tokens and response_format {type: "json_schema",
//   json_schema: {name, strict, schema}} whose schema forces {"choice": integer in [1, choices],
//   "reason": string of at most max_reason_chars}; the API key, if the environment variable
//   api_key_env is set, goes as a bearer token. It returns choices[0].message.content and the
//   usage's token counts (-1 where absent).
//   Failures throw LlmError: unreachable (refused, reset, closed), timeout (connect or read),
//   http_status (any status but 200, with up to 200 characters of the body), bad_response (a
//   body that is not a chat completion). Unreachable, timeout, 429 and 5xx are retried up to
//   `retries` times, waiting backoff, 2 backoff, ... seconds. After breaker_failures failed
//   calls in a row the circuit opens: calls fail at once with circuit_open for
//   breaker_cooldown seconds, then one call is let through (the others still fail at once), and
//   its success closes the circuit, its failure opens it again.
//   Thread safety: complete() may run on several threads at once (one connection per call).
//   Checked: a base_url that is not http(s)://host[:port][/path], timeouts <= 0, retries < 0,
//   backoff < 0 or breaker_failures < 1 throw InvalidArgument naming the value.
#pragma once

#include <httplib.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>

#include "dynroute/core/error.hpp"
#include "dynroute/llm/backend.hpp"

namespace dynroute::llm {

struct OpenAiOptions {
  std::string base_url = "http://127.0.0.1:8080/v1";
  std::string model = "local";
  std::string api_key_env = "DYNROUTE_LLM_API_KEY";  // the variable holding the key, if any
  double connect_timeout = 2;                        // s
  double read_timeout = 30;                          // s
  int retries = 1;
  double backoff = 0.25;  // s before the first retry, doubled for each next one
  int breaker_failures = 5;
  double breaker_cooldown = 30;  // s
  double temperature = 0;
  int seed = 42;
  int max_tokens = 128;
};

class OpenAiBackend {
 public:
  explicit OpenAiBackend(OpenAiOptions options = {});

  LlmReply complete(const LlmRequest& request);
  // The JSON body complete() sends (the tests and docs/llm.md show it).
  nlohmann::json body(const LlmRequest& request) const;
  const OpenAiOptions& options() const noexcept { return o_; }

 private:
  LlmReply attempt(const std::string& body);
  void admit();
  void record(bool ok);
  static bool retryable(const LlmError& e);

  OpenAiOptions o_;
  std::string origin_, path_;  // "http://host:port" and "/v1/chat/completions"
  std::string api_key_;
  std::mutex mutex_;  // guards the breaker
  int failures_in_row_ = 0;
  bool probing_ = false;  // a half-open call is out
  std::chrono::steady_clock::time_point open_until_{};
};

// ---------------------------------------------------------------------------------------------
// Implementation

inline OpenAiBackend::OpenAiBackend(OpenAiOptions options) : o_(std::move(options)) {
  const std::string& url = o_.base_url;
  const auto scheme_end = url.find("://");
  const std::string scheme = scheme_end == std::string::npos ? "" : url.substr(0, scheme_end);
  const auto host_start = scheme_end == std::string::npos ? url.size() : scheme_end + 3;
  const auto path_start = std::min(url.find('/', host_start), url.size());
  if ((scheme != "http" && scheme != "https") || path_start == host_start) {
    throw InvalidArgument("OpenAiBackend: base_url '" + url +
                          "' is not http(s)://host[:port][/path]");
  }
  if (!(o_.connect_timeout > 0) || !(o_.read_timeout > 0) || o_.retries < 0 || !(o_.backoff >= 0) ||
      o_.breaker_failures < 1 || !(o_.breaker_cooldown >= 0)) {
    throw InvalidArgument(
        "OpenAiBackend: need timeouts > 0 (connect " + std::to_string(o_.connect_timeout) +
        " s, read " + std::to_string(o_.read_timeout) + " s), retries >= 0 (" +
        std::to_string(o_.retries) + "), backoff >= 0 and breaker_failures >= 1 (" +
        std::to_string(o_.breaker_failures) + ")");
  }
  origin_ = url.substr(0, path_start);
  std::string prefix = url.substr(path_start);
  while (!prefix.empty() && prefix.back() == '/') prefix.pop_back();
  path_ = prefix + "/chat/completions";
  if (const char* key = std::getenv(o_.api_key_env.c_str()); key != nullptr) api_key_ = key;
}

inline nlohmann::json OpenAiBackend::body(const LlmRequest& request) const {
  const nlohmann::json schema = {
      {"type", "object"},
      {"properties",
       {{"choice",
         {{"type", "integer"},
          {"minimum", 1},
          {"maximum", std::max<std::size_t>(1, request.choices)}}},
        {"reason", {{"type", "string"}, {"maxLength", request.max_reason_chars}}}}},
      {"required", {"choice", "reason"}},
      {"additionalProperties", false}};
  return {{"model", o_.model},
          {"messages",
           {{{"role", "system"}, {"content", request.system}},
            {{"role", "user"}, {"content", request.user}}}},
          {"temperature", o_.temperature},
          {"seed", o_.seed},
          {"max_tokens", o_.max_tokens},
          {"response_format",
           {{"type", "json_schema"},
            {"json_schema", {{"name", "route_choice"}, {"strict", true}, {"schema", schema}}}}}};
}

inline LlmReply OpenAiBackend::complete(const LlmRequest& request) {
  admit();
  const std::string text = body(request).dump();
  double wait = o_.backoff;
  for (int attempt_no = 0;; ++attempt_no) {
    try {
      LlmReply reply = attempt(text);
      record(true);
      return reply;
    } catch (const LlmError& e) {
      const bool again = attempt_no < o_.retries && retryable(e);
      if (!again) {
        record(false);
        throw;
      }
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    wait *= 2;
  }
}

inline bool OpenAiBackend::retryable(const LlmError& e) {
  if (e.cause() == LlmFailure::unreachable || e.cause() == LlmFailure::timeout) return true;
  return e.cause() == LlmFailure::http_status && (e.http_status() == 429 || e.http_status() >= 500);
}

inline LlmReply OpenAiBackend::attempt(const std::string& body) {
  httplib::Client client(origin_);
  const auto seconds = [](double s) {
    return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::duration<double>(s));
  };
  client.set_connection_timeout(seconds(o_.connect_timeout));
  client.set_read_timeout(seconds(o_.read_timeout));
  client.set_write_timeout(seconds(o_.read_timeout));
  if (!api_key_.empty()) client.set_bearer_token_auth(api_key_);
  const auto start = std::chrono::steady_clock::now();
  const httplib::Result result = client.Post(path_, body, "application/json");
  if (!result) {
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const httplib::Error error = result.error();
    const bool timed_out = error == httplib::Error::ConnectionTimeout ||
                           (error == httplib::Error::Read && took >= 0.9 * o_.read_timeout);
    throw LlmError(timed_out ? LlmFailure::timeout : LlmFailure::unreachable,
                   origin_ + path_ + ": " + httplib::to_string(error) + " after " +
                       std::to_string(took) + " s");
  }
  if (result->status != 200) {
    throw LlmError(LlmFailure::http_status,
                   "HTTP " + std::to_string(result->status) + " from " + origin_ + path_ + ": " +
                       detail::printable(result->body, 200),
                   result->status);
  }
  try {
    const nlohmann::json reply = nlohmann::json::parse(result->body);
    LlmReply out;
    out.content = reply.at("choices").at(0).at("message").at("content").get<std::string>();
    if (reply.contains("usage") && reply["usage"].is_object()) {
      out.prompt_tokens = reply["usage"].value("prompt_tokens", -1L);
      out.completion_tokens = reply["usage"].value("completion_tokens", -1L);
    }
    return out;
  } catch (const nlohmann::json::exception& e) {
    throw LlmError(LlmFailure::bad_response, "not a chat completion from " + origin_ + path_ +
                                                 " (" + e.what() +
                                                 "): " + detail::printable(result->body, 200));
  }
}

inline void OpenAiBackend::admit() {
  std::lock_guard lock(mutex_);
  if (failures_in_row_ < o_.breaker_failures) return;
  if (!probing_ && std::chrono::steady_clock::now() >= open_until_) {
    probing_ = true;  // half open: this one call goes through, the others wait for its outcome
    return;
  }
  throw LlmError(LlmFailure::circuit_open,
                 std::to_string(failures_in_row_) + " failed calls in a row to " + origin_ +
                     "; resting for " + std::to_string(o_.breaker_cooldown) + " s");
}

inline void OpenAiBackend::record(bool ok) {
  std::lock_guard lock(mutex_);
  probing_ = false;
  if (ok) {
    failures_in_row_ = 0;
    return;
  }
  if (++failures_in_row_ >= o_.breaker_failures) {
    open_until_ = std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(o_.breaker_cooldown));
  }
}

static_assert(LlmBackend<OpenAiBackend>);

}  // namespace dynroute::llm
