// The OpenAI-compatible HTTP backend against a loopback server of our own that misbehaves on
// purpose (HTTP 500, a hang past the timeout, a closed connection, garbage, an out-of-range or a
// forbidden choice, a flaky 503), and against no server at all: the request is what the
// contract says, and every case ends in a valid Decision through the fallback, its cause counted.
#include <doctest/doctest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "dynroute/llm/openai_backend.hpp"
#include "dynroute/llm/policy.hpp"

namespace test_llm_http {

using namespace dynroute;
using namespace dynroute::llm;
using nlohmann::json;

namespace {

json completion(const std::string& content) {
  return {{"id", "x"},
          {"object", "chat.completion"},
          {"choices",
           {{{"index", 0},
             {"message", {{"role", "assistant"}, {"content", content}}},
             {"finish_reason", "stop"}}}},
          {"usage", {{"prompt_tokens", 321}, {"completion_tokens", 17}, {"total_tokens", 338}}}};
}

// The misbehaving server: the first path segment says how to answer.
class FaultServer {
 public:
  FaultServer() {
    server_.Post(R"(/(\w+)/v1/chat/completions)",
                 [this](const httplib::Request& req, httplib::Response& res) {
                   handle(req.matches[1], req, res);
                 });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
  }
  ~FaultServer() {
    server_.stop();
    thread_.join();
  }
  std::string url(const std::string& mode) const {
    return "http://127.0.0.1:" + std::to_string(port_) + "/" + mode + "/v1";
  }
  int requests(const std::string& mode) {
    std::lock_guard lock(mutex_);
    return counts_[mode];
  }
  json last_body() {
    std::lock_guard lock(mutex_);
    return last_body_;
  }
  std::string last_auth() {
    std::lock_guard lock(mutex_);
    return last_auth_;
  }

 private:
  void handle(const std::string& mode, const httplib::Request& req, httplib::Response& res) {
    int count = 0;
    {
      std::lock_guard lock(mutex_);
      count = ++counts_[mode];
      last_body_ = json::parse(req.body, nullptr, false);
      last_auth_ = req.get_header_value("Authorization");
    }
    const auto reply = [&](const std::string& content) {
      res.set_content(completion(content).dump(), "application/json");
    };
    if (mode == "ok") return reply(R"({"choice": 2, "reason": "fewer lights"})");
    if (mode == "error") return void(res.status = 500);
    if (mode == "hang") {
      std::this_thread::sleep_for(std::chrono::milliseconds(1500));
      return reply(R"({"choice": 2, "reason": "too late"})");
    }
    if (mode == "garbage") return res.set_content("<html>busy</html>", "text/html");
    if (mode == "story") return reply("Once upon a time there was a little car.");
    if (mode == "range") return reply(R"({"choice": 7, "reason": "r"})");
    if (mode == "forbidden") return reply(R"({"choice": 1, "reason": "r"})");
    if (mode == "flaky") {
      if (count == 1) return void(res.status = 503);
      return reply(R"({"choice": 3, "reason": "second try"})");
    }
    if (mode == "busy") {
      if (count == 1) return void(res.status = 429);
      return reply(R"({"choice": 3, "reason": "second try"})");
    }
    if (mode == "fail2") {
      if (count <= 2) return void(res.status = 500);
      return reply(R"({"choice": 2, "reason": "recovered"})");
    }
    if (mode == "unicode") {  // an error page in French, 300 bytes: cut at 200 inside a character
      res.status = 500;
      std::string page;
      for (int i = 0; i < 150; ++i) page += "\xc3\xa9";
      return res.set_content(page, "text/plain");
    }
    res.status = 404;
  }

  httplib::Server server_;
  int port_ = 0;
  std::thread thread_;
  std::mutex mutex_;
  std::map<std::string, int> counts_;
  json last_body_;
  std::string last_auth_;
};

// Accepts connections and closes them without a word.
class ClosingServer {
 public:
  ClosingServer() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
    REQUIRE(::listen(fd_, 8) == 0);
    socklen_t size = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &size);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] {
      while (true) {
        const int client = ::accept(fd_, nullptr, nullptr);
        if (client < 0) return;
        char buffer[256];
        (void)::recv(client, buffer, sizeof buffer, 0);
        ::close(client);
      }
    });
  }
  ~ClosingServer() {
    ::shutdown(fd_, SHUT_RDWR);
    ::close(fd_);
    thread_.join();
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/v1"; }

 private:
  int fd_ = -1, port_ = 0;
  std::thread thread_;
};

decision::DecisionContext context() {
  decision::DecisionContext ctx;
  ctx.vehicle = "veh_7";
  ctx.next_junction = {"B1", "traffic_light", true};
  ctx.target_edge = "C1D1";
  for (int i = 0; i < 3; ++i) {
    decision::Candidate c;
    c.edges = {"A1B1", "B1C1", i == 0 ? "C1D1" : "C1X" + std::to_string(i)};
    c.nodes.resize(3);
    c.expected_time = 50.0 + 10 * i;
    c.variance = 9;
    c.static_cost = c.expected_time;
    c.time_samples = {c.expected_time};
    ctx.candidates.push_back(c);
  }
  ctx.preferences.avoid = {"C1D1"};
  ctx.candidates[0].forbidden_hit = {"C1D1"};
  return ctx;
}

OpenAiOptions fast(const std::string& url) {
  OpenAiOptions o;
  o.base_url = url;
  o.read_timeout = 0.5;
  o.connect_timeout = 0.5;
  o.backoff = 0.01;
  return o;
}

}  // namespace

TEST_CASE("the request carries the messages, the schema and the key; the reply its tokens") {
  FaultServer server;
  ::setenv("DYNROUTE_TEST_LLM_KEY", "sk-test", 1);
  OpenAiOptions o = fast(server.url("ok"));
  o.api_key_env = "DYNROUTE_TEST_LLM_KEY";
  o.model = "llama-3-8b";
  OpenAiBackend backend(o);
  LlmPolicy policy(backend);
  const decision::Decision d = policy.decide(context());
  CHECK(d.chosen == 1);
  CHECK(d.rationale.policy == "llm");
  CHECK(d.rationale.model_reason == "fewer lights");
  const json body = server.last_body();
  CHECK(body["model"] == "llama-3-8b");
  CHECK(body["messages"][0]["role"] == "system");
  CHECK(body["messages"][1]["role"] == "user");
  CHECK(body["messages"][1]["content"].get<std::string>().find("- path3: [A1B1, B1C1, C1X2]") !=
        std::string::npos);
  CHECK(body["temperature"] == 0);
  const json& schema = body["response_format"]["json_schema"]["schema"];
  CHECK(body["response_format"]["type"] == "json_schema");
  CHECK(schema["properties"]["choice"]["maximum"] == 3);
  CHECK(schema["properties"]["choice"]["minimum"] == 1);
  CHECK(schema["required"] == json::array({"choice", "reason"}));
  CHECK(server.last_auth() == "Bearer sk-test");
  CHECK(body["seed"] == 42);
  CHECK(body["max_tokens"] == 128);
  CHECK(body["messages"][0]["content"].get<std::string>().find("\"choice\"") != std::string::npos);
  CHECK(body["response_format"]["json_schema"]["name"] == "route_choice");
  CHECK(body["response_format"]["json_schema"]["strict"] == true);
  CHECK(schema["properties"]["reason"]["maxLength"] == 240);
  CHECK(schema["additionalProperties"] == false);
  const LlmStats s = policy.stats();
  CHECK(s.prompt_tokens == 321);
  CHECK(s.completion_tokens == 17);
  ::unsetenv("DYNROUTE_TEST_LLM_KEY");
  OpenAiBackend keyless(o);  // the variable is unset now: no Authorization header
  keyless.complete({"s", "u", 3, 240});
  CHECK(server.last_auth().empty());
}

TEST_CASE("fault matrix: every misbehaviour ends in a fallback decision, its cause counted") {
  FaultServer server;
  ClosingServer closing;
  struct Case {
    std::string name, url;
    LlmFailure cause;
  };
  const std::vector<Case> cases = {
      {"HTTP 500", server.url("error"), LlmFailure::http_status},
      {"hang past the read timeout", server.url("hang"), LlmFailure::timeout},
      {"connection closed", closing.url(), LlmFailure::unreachable},
      {"no server", "http://127.0.0.1:1/v1", LlmFailure::unreachable},
      {"garbage body", server.url("garbage"), LlmFailure::bad_response},
      {"a story, not JSON", server.url("story"), LlmFailure::malformed},
      {"choice out of range", server.url("range"), LlmFailure::out_of_range},
      {"forbidden candidate", server.url("forbidden"), LlmFailure::illegal},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    OpenAiOptions o = fast(c.url);
    o.retries = 0;
    OpenAiBackend backend(o);
    LlmPolicy policy(backend);
    const decision::Decision d = policy.decide(context());
    CHECK(d.rationale.policy == "rules");
    CHECK(d.chosen == 1);  // the rules' choice: path1 is forbidden
    REQUIRE(d.rationale.fallbacks.size() == 1);
    CHECK(d.rationale.fallbacks[0].rfind("llm: " + std::string(failure_name(c.cause)), 0) == 0);
    const LlmStats s = policy.stats();
    CHECK(s.fallbacks[static_cast<std::size_t>(c.cause)] == 1);
    CHECK(s.decisions == 1);
    CHECK(s.by_model + s.fallback_total() == s.decisions);  // no decision lost
  }
}

TEST_CASE("a 503 is retried with backoff; a 500 only as often as retries says") {
  FaultServer server;
  OpenAiOptions o = fast(server.url("flaky"));
  o.retries = 1;
  OpenAiBackend backend(o);
  LlmPolicy policy(backend);
  CHECK(policy.decide(context()).chosen == 2);
  CHECK(server.requests("flaky") == 2);
  OpenAiOptions e = fast(server.url("error"));
  e.retries = 2;
  OpenAiBackend failing(e);
  CHECK_THROWS_AS(failing.complete({"s", "u", 3, 240}), LlmError);
  CHECK(server.requests("error") == 3);
  OpenAiOptions busy = fast(server.url("busy"));  // 429: retried
  busy.retries = 1;
  busy.backoff = 0.2;
  OpenAiBackend patient(busy);
  const auto start = std::chrono::steady_clock::now();
  CHECK(patient.complete({"s", "u", 3, 240}).content.find("second try") != std::string::npos);
  CHECK(std::chrono::steady_clock::now() - start >= std::chrono::milliseconds(200));  // backoff
  CHECK(server.requests("busy") == 2);
  OpenAiOptions missing = fast(server.url("nope"));  // 404: a client error is not retried
  missing.retries = 2;
  OpenAiBackend lost(missing);
  try {
    lost.complete({"s", "u", 3, 240});
    FAIL("no error");
  } catch (const LlmError& error) {
    CHECK(error.cause() == LlmFailure::http_status);
    CHECK(error.http_status() == 404);
  }
  CHECK(server.requests("nope") == 1);
}

TEST_CASE("an error page that is not plain ASCII still makes a message JSON can hold") {
  FaultServer server;
  OpenAiOptions o = fast(server.url("unicode"));
  o.retries = 0;
  OpenAiBackend backend(o);
  LlmPolicy policy(backend);
  const decision::Decision d = policy.decide(context());
  REQUIRE(d.rationale.fallbacks.size() == 1);
  CHECK_NOTHROW(json(d.rationale.fallbacks).dump());  // decisions.jsonl is written this way
  CHECK(d.rationale.fallbacks[0].find("\xc3\xa9\xc3\xa9") != std::string::npos);
}

namespace {

LlmFailure cause_of(OpenAiBackend& backend) {
  try {
    backend.complete({"s", "u", 3, 240});
  } catch (const LlmError& e) {
    return e.cause();
  }
  return LlmFailure::deadline;  // (no failure: the call succeeded)
}

}  // namespace

TEST_CASE("the circuit opens after repeated failures and closes after a success") {
  FaultServer server;
  OpenAiOptions o = fast(server.url("fail2"));
  o.retries = 0;
  o.breaker_failures = 2;
  o.breaker_cooldown = 1;
  OpenAiBackend backend(o);
  CHECK(cause_of(backend) == LlmFailure::http_status);
  CHECK(cause_of(backend) == LlmFailure::http_status);
  CHECK(cause_of(backend) == LlmFailure::circuit_open);  // not sent
  CHECK(server.requests("fail2") == 2);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  CHECK(cause_of(backend) == LlmFailure::deadline);  // half open: one call through, answered
  CHECK(cause_of(backend) == LlmFailure::deadline);  // closed again
  CHECK(server.requests("fail2") == 4);
}

TEST_CASE("half open lets one call through; the others fail at once until it is answered") {
  FaultServer server;
  OpenAiOptions o = fast(server.url("hang"));  // each call hangs past its 0.5 s read timeout
  o.retries = 0;
  o.breaker_failures = 1;
  o.breaker_cooldown = 0.3;
  OpenAiBackend backend(o);
  CHECK(cause_of(backend) == LlmFailure::timeout);  // opens the circuit
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  std::vector<std::thread> callers;
  std::atomic<int> resting{0};
  for (int i = 0; i < 4; ++i) {
    callers.emplace_back([&] {
      if (cause_of(backend) == LlmFailure::circuit_open) ++resting;
    });
  }
  for (auto& t : callers) t.join();
  CHECK(resting == 3);
  CHECK(server.requests("hang") == 2);
  // (the server's hanging handlers finish before it stops)
}

TEST_CASE("OpenAiBackend rejects options it cannot use, naming them") {
  OpenAiOptions o;
  o.base_url = "127.0.0.1:8080";
  CHECK_THROWS_WITH_AS(
      OpenAiBackend{o},
      "OpenAiBackend: base_url '127.0.0.1:8080' is not http(s)://host[:port][/path]",
      InvalidArgument);
  o = {};
  o.read_timeout = 0;
  CHECK_THROWS_AS(OpenAiBackend{o}, InvalidArgument);
  o = {};
  o.breaker_failures = 0;
  CHECK_THROWS_AS(OpenAiBackend{o}, InvalidArgument);
}

}  // namespace test_llm_http
