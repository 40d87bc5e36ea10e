// The LLM layer without a server: the reply parser against hand-written replies, the prompt, and
// LlmPolicy's validation, fallbacks, cache, concurrency and deadline against a scripted backend
// (test_llm_http and the llm_server test talk to real servers).
#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "dynroute/llm/policy.hpp"
#include "dynroute/llm/prompt.hpp"
#include "dynroute/llm/reply.hpp"

namespace test_llm {

using namespace dynroute;
using namespace dynroute::llm;
using decision::Candidate;
using decision::DecisionContext;

TEST_CASE("parse_reply reads the object and nothing else") {
  CHECK(parse_reply(R"({"choice": 2, "reason": "fewer lights"})", 3).index == 1);
  CHECK(parse_reply(" \n{\"reason\":\"r\",\"choice\":1}\n", 3).index == 0);
  CHECK(parse_reply("```json\n{\"choice\": 3, \"reason\": \"x\"}\n```", 3).index == 2);
  CHECK(parse_reply(R"({"choice": "2", "reason": "quoted number"})", 2).index == 1);
  CHECK(parse_reply(R"({"extra": {"a": [1, 2.5e3, null, true]}, "choice": 1, "reason": ""})", 1)
            .index == 0);
  const ModelChoice escaped =
      parse_reply(R"({"choice": 1, "reason": "a\"b\\n\u00e9\ud83d\ude97"})", 1);
  CHECK(escaped.reason == "a\"b\\n\xc3\xa9\xf0\x9f\x9a\x97");
  // Cut to the byte limit, never inside the four-byte car.
  CHECK(parse_reply(R"({"choice": 1, "reason": "ab\ud83d\ude97"})", 1, 4).reason == "ab");
  CHECK(parse_reply(R"({"choice": 1, "reason": "abcdef"})", 1, 4).reason == "abcd");
}

TEST_CASE("bad-input matrix for parse_reply: each names its cause") {
  struct Case {
    const char* reply;
    LlmFailure cause;
    const char* says;
  };
  const std::string deep = std::string(R"({"choice": 1, "reason": "r", "x": )") +
                           std::string(40, '[') + std::string(40, ']') + "}";
  const std::vector<Case> cases = {
      {"", LlmFailure::malformed, "expected '{' at offset 0"},
      {"Once upon a time", LlmFailure::malformed, "expected '{' at offset 0"},
      {R"({"choice": 1, "reason": "r"} and more)", LlmFailure::malformed, "text after the object"},
      {R"({"choice": 1, "reason": "r")", LlmFailure::malformed, "expected '}'"},
      {R"({"reason": "r"})", LlmFailure::malformed, "no integer \"choice\""},
      {R"({"choice": 1.5, "reason": "r"})", LlmFailure::malformed,
       "\"choice\" '1.5' is not an integer"},
      {R"({"choice": "two", "reason": "r"})", LlmFailure::malformed, "\"choice\" 'two' is not"},
      {R"({"choice": [1], "reason": "r"})", LlmFailure::malformed, "no integer \"choice\""},
      {R"({"choice": 1})", LlmFailure::malformed, "no string \"reason\""},
      {R"({"choice": 1, "reason": 7})", LlmFailure::malformed, "\"reason\" is not a string"},
      {R"({"choice": 1, "reason": "\ud83d"})", LlmFailure::malformed, "unpaired high surrogate"},
      {R"({"choice": 1, "reason": "\x"})", LlmFailure::malformed, "unknown escape"},
      {R"({"choice": 01, "reason": "r"})", LlmFailure::malformed, "expected '}'"},
      {deep.c_str(), LlmFailure::malformed, "nesting deeper than 32"},
      {R"({"choice": 0, "reason": "r"})", LlmFailure::out_of_range,
       "choice 0 is not a path in [1, 3]"},
      {R"({"choice": 4, "reason": "r"})", LlmFailure::out_of_range,
       "choice 4 is not a path in [1, 3]"},
      {R"({"choice": -2, "reason": "r"})", LlmFailure::out_of_range, "choice -2"},
  };
  for (const Case& c : cases) {
    CAPTURE(c.reply);
    try {
      parse_reply(c.reply, 3);
      FAIL("accepted");
    } catch (const LlmError& e) {
      CHECK(e.cause() == c.cause);
      CHECK(std::string(e.what()).find(c.says) != std::string::npos);
    }
  }
}

namespace {

Candidate candidate(std::vector<std::string> edges, double time, int lights) {
  Candidate c;
  c.edges = std::move(edges);
  c.nodes.resize(c.edges.size());
  c.expected_time = time;
  c.variance = 16;
  c.traffic_lights = lights;
  c.static_cost = time;
  c.time_samples = {time - 3, time, time + 3};
  return c;
}

DecisionContext context(std::string vehicle = "veh_42") {
  DecisionContext ctx;
  ctx.vehicle = std::move(vehicle);
  ctx.current_edge = "A3A2";
  ctx.next_junction = {"A2", "traffic_light_right_on_red", true};
  ctx.target_edge = "B2C2";
  ctx.candidates = {candidate({"A3A2", "A2B2", "B2C2"}, 60.4, 2),
                    candidate({"A3A2", "A2A1", "A1B1", "B1B2", "B2C2"}, 95.6, 3),
                    candidate({"A3A2", "A2A1", "A1A0", "A0B0", "B0B1", "B1B2", "B2C2"}, 130, 4)};
  return ctx;
}

// A backend whose answer the test scripts; counts calls and the most requests in flight at once.
struct ScriptedBackend {
  std::function<LlmReply(const LlmRequest&)> answer;
  std::atomic<int> calls{0}, in_flight{0}, most_in_flight{0};
  LlmReply complete(const LlmRequest& r) {
    ++calls;
    const int now = ++in_flight;
    int seen = most_in_flight.load();
    while (now > seen && !most_in_flight.compare_exchange_weak(seen, now)) {
    }
    struct Leave {
      std::atomic<int>& n;
      ~Leave() { --n; }
    } leave{in_flight};
    return answer(r);
  }
};
static_assert(LlmBackend<ScriptedBackend>);
static_assert(decision::BatchDecisionPolicy<LlmPolicy<ScriptedBackend>>);
static_assert(!decision::BatchDecisionPolicy<decision::BayesianPolicy>);

LlmReply says(std::string content) { return {std::move(content), 100, 12}; }

}  // namespace

TEST_CASE("the prompt lists the paths with rounded numbers and the preferences") {
  DecisionContext ctx = context();
  ctx.preferences.avoid = {"A1B1"};
  ctx.preferences.mandatory = {"A2A1"};
  const std::vector<double> posterior = {0.7, 0.2, 0.1};
  const LlmRequest r = build_request(ctx, posterior);
  CHECK(r.choices == 3);
  CHECK(r.user.find("Vehicle veh_42 has arrived at intersection A2.") == 0);
  CHECK(r.user.find("are traffic_light_right_on_red") != std::string::npos);
  CHECK(r.user.find("- path1: [A3A2, A2B2, B2C2]; expected time 60 s (spread 4 s); 2 traffic "
                    "lights; posterior 0.70\n") != std::string::npos);
  CHECK(r.user.find("- path2: [A3A2, A2A1, A1B1, B1B2, B2C2]; expected time 96 s") !=
        std::string::npos);
  CHECK(r.user.find("Forbidden edges: [A1B1]. Mandatory edges: [A2A1].") != std::string::npos);
  CHECK(r.system.find("\"choice\"") != std::string::npos);
  // Numbers that round alike give the same prompt (and share a cached reply).
  DecisionContext close = context();
  close.preferences = ctx.preferences;
  close.candidates[0].expected_time = 60.2;
  CHECK(build_request(close, posterior).user == r.user);
  CHECK_THROWS_WITH_AS(build_request(ctx, std::vector<double>{0.5}),
                       "build_request: 1 posteriors for 3 candidates", InvalidArgument);
}

TEST_CASE("LlmPolicy takes a valid reply and keeps the model's reason") {
  ScriptedBackend backend;
  backend.answer = [](const LlmRequest&) {
    return says(R"({"choice": 1, "reason": "the direct road is free"})");
  };
  LlmPolicy policy(backend);
  const decision::Decision d = policy.decide(context());
  CHECK(d.chosen == 0);
  CHECK(d.rationale.policy == "llm");
  CHECK(d.rationale.fallbacks.empty());
  CHECK(d.rationale.model_reason == "the direct road is free");
  CHECK(d.rationale.text.find("The model's reason: the direct road is free") != std::string::npos);
  REQUIRE(d.rationale.rankings.size() == 3);  // time, lights and the posterior
  const LlmStats s = policy.stats();
  CHECK(s.by_model == 1);
  CHECK(s.agree_with_bayes == 1);  // path1 is also the Bayesian choice here
  CHECK(s.prompt_tokens == 100);
  CHECK(s.completion_tokens == 12);
  CHECK(s.fallback_total() == 0);
}

TEST_CASE("every failure ends in the fallback's decision, with its cause counted") {
  struct Case {
    const char* name;
    std::function<LlmReply(const LlmRequest&)> answer;
    LlmFailure cause;
  };
  const auto thrower = [](LlmFailure f) {
    return [f](const LlmRequest&) -> LlmReply { throw LlmError(f, "scripted"); };
  };
  const std::vector<Case> cases = {
      {"unreachable", thrower(LlmFailure::unreachable), LlmFailure::unreachable},
      {"timeout", thrower(LlmFailure::timeout), LlmFailure::timeout},
      {"http 500", thrower(LlmFailure::http_status), LlmFailure::http_status},
      {"not a completion", thrower(LlmFailure::bad_response), LlmFailure::bad_response},
      {"circuit open", thrower(LlmFailure::circuit_open), LlmFailure::circuit_open},
      {"a story", [](const LlmRequest&) { return says("Once upon a time"); },
       LlmFailure::malformed},
      {"path 9", [](const LlmRequest&) { return says(R"({"choice": 9, "reason": "r"})"); },
       LlmFailure::out_of_range},
      {"forbidden", [](const LlmRequest&) { return says(R"({"choice": 1, "reason": "r"})"); },
       LlmFailure::illegal},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    ScriptedBackend backend;
    backend.answer = c.answer;
    LlmPolicy policy(backend);
    DecisionContext ctx = context();
    ctx.preferences.avoid = {"A2B2"};
    ctx.candidates[0].forbidden_hit = {"A2B2"};
    const decision::Decision d = policy.decide(ctx);
    CHECK(d.rationale.policy == "rules");
    CHECK(d.chosen == 1);  // the rules avoid the forbidden path1
    REQUIRE_FALSE(d.rationale.fallbacks.empty());
    CHECK(d.rationale.fallbacks[0].find("llm: " + std::string(failure_name(c.cause))) == 0);
    const LlmStats s = policy.stats();
    CHECK(s.fallbacks[static_cast<std::size_t>(c.cause)] == 1);
    CHECK(s.fallback_total() == 1);
    CHECK(s.by_model == 0);
  }
}

TEST_CASE("a forbidden choice is legal when every candidate is forbidden") {
  ScriptedBackend backend;
  backend.answer = [](const LlmRequest&) { return says(R"({"choice": 2, "reason": "r"})"); };
  LlmPolicy policy(backend);
  DecisionContext ctx = context();
  ctx.preferences.avoid = {"A3A2"};
  for (auto& c : ctx.candidates) c.forbidden_hit = {"A3A2"};
  CHECK(policy.decide(ctx).chosen == 1);
  CHECK(policy.stats().by_model == 1);
}

TEST_CASE("the same prompt is asked once; replies are cached, failures are not") {
  ScriptedBackend backend;
  int answered = 0;
  backend.answer = [&](const LlmRequest&) {
    if (answered++ == 0) throw LlmError(LlmFailure::timeout, "first call");
    return says(R"({"choice": 2, "reason": "r"})");
  };
  LlmPolicy policy(backend);
  CHECK(policy.decide(context()).rationale.policy == "rules");  // the timeout
  CHECK(policy.decide(context()).chosen == 1);                  // asked again, answered
  CHECK(policy.decide(context()).chosen == 1);                  // from the cache
  CHECK(backend.calls == 2);
  const LlmStats s = policy.stats();
  CHECK(s.cache_hits == 1);
  CHECK(s.requests == 2);
  CHECK(s.agree_with_bayes == 0);  // path2 is not the Bayesian choice
}

TEST_CASE("prefetch sends a batch concurrently, bounded, and its replies serve decide()") {
  ScriptedBackend backend;
  std::mutex m;
  std::condition_variable cv;
  int arrived = 0;
  backend.answer = [&](const LlmRequest&) {
    // Hold each request until three are in flight (or a second passed): the bound is visible.
    std::unique_lock lock(m);
    ++arrived;
    cv.notify_all();
    cv.wait_for(lock, std::chrono::seconds(1), [&] { return arrived >= 3; });
    return says(R"({"choice": 1, "reason": "r"})");
  };
  LlmOptions options;
  options.max_concurrency = 3;
  LlmPolicy policy(backend, decision::RuleBasedPolicy{}, options);
  std::vector<DecisionContext> batch;
  for (int i = 0; i < 6; ++i) batch.push_back(context("veh_" + std::to_string(i)));
  batch.push_back(context("veh_0"));  // a repeated prompt is sent once
  std::vector<const DecisionContext*> pointers;
  for (const auto& c : batch) pointers.push_back(&c);
  const auto start = std::chrono::steady_clock::now();
  policy.prefetch(pointers);
  // It returned when the replies were in, not at the 30 s deadline.
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
  CHECK(backend.calls == 6);
  CHECK(backend.most_in_flight == 3);
  for (const auto& c : batch) CHECK(policy.decide(c).rationale.policy == "llm");
  CHECK(backend.calls == 6);  // decide() asked nothing more
  policy.prefetch(pointers);  // all cached now: nothing is sent
  CHECK(backend.calls == 6);
  for (const auto& c : batch) CHECK(policy.decide(c).rationale.policy == "llm");
  const LlmStats s = policy.stats();
  CHECK(s.requests == 6);
  CHECK(s.cache_hits == 7);  // the second batch, all from the cache (the first: its own replies)
  CHECK(s.latency_ms.size() == s.requests);
}

TEST_CASE("a reply later than the batch deadline becomes a fallback") {
  ScriptedBackend backend;
  std::mutex m;
  std::condition_variable cv;
  bool release = false;
  backend.answer = [&](const LlmRequest&) {
    std::unique_lock lock(m);
    cv.wait_for(lock, std::chrono::seconds(5), [&] { return release; });
    return says(R"({"choice": 1, "reason": "late"})");
  };
  LlmOptions options;
  options.batch_deadline = 0.05;
  LlmPolicy policy(backend, decision::RuleBasedPolicy{}, options);
  const DecisionContext ctx = context();
  const DecisionContext* one[] = {&ctx};
  policy.prefetch(one);
  const decision::Decision d = policy.decide(ctx);
  CHECK(d.rationale.policy == "rules");
  CHECK(d.rationale.fallbacks.at(0).find("llm: deadline") == 0);
  CHECK(policy.stats().fallbacks[static_cast<std::size_t>(LlmFailure::deadline)] == 1);
  {
    std::lock_guard lock(m);
    release = true;
  }
  cv.notify_all();
}

TEST_CASE("LlmPolicy rejects options it cannot work with") {
  ScriptedBackend backend;
  LlmOptions options;
  options.max_concurrency = 0;
  CHECK_THROWS_AS(LlmPolicy(backend, decision::RuleBasedPolicy{}, options), InvalidArgument);
  options = {};
  options.batch_deadline = 0;
  CHECK_THROWS_AS(LlmPolicy(backend, decision::RuleBasedPolicy{}, options), InvalidArgument);
}

namespace {

// An independent check that a message can go into JSON: well-formed UTF-8, shortest forms only.
bool valid_utf8(const std::string& text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto b = static_cast<unsigned char>(text[i]);
    const std::size_t n = b < 0x80                 ? 1
                          : b >= 0xC2 && b <= 0xDF ? 2
                          : b >= 0xE0 && b <= 0xEF ? 3
                          : b >= 0xF0 && b <= 0xF4 ? 4
                                                   : 0;
    if (n == 0 || i + n > text.size()) return false;
    for (std::size_t k = 1; k < n; ++k) {
      if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return false;
    }
    i += n;
  }
  return true;
}

std::string nested_arrays(int levels) {
  return R"({"choice": 1, "reason": "r", "x": )" + std::string(levels, '[') +
         std::string(levels, ']') + "}";
}

}  // namespace

TEST_CASE("parse_reply edge cases: fences, integers, nesting, text that must stay valid UTF-8") {
  const auto cause = [](const std::string& reply) {
    try {
      parse_reply(reply, 3);
    } catch (const LlmError& e) {
      return e.cause();
    }
    return LlmFailure::deadline;  // (accepted)
  };
  CHECK(cause("```json\n{\"choice\": 1, \"reason\": \"r\"}\n```\nHope this helps!") ==
        LlmFailure::malformed);
  CHECK(cause("```python\n{\"choice\": 1, \"reason\": \"r\"}\n```") == LlmFailure::malformed);
  CHECK(cause(R"({"choice": 123456789012345678901234, "reason": "r"})") ==
        LlmFailure::out_of_range);
  CHECK(cause(R"({"choice": "02", "reason": "r"})") == LlmFailure::malformed);
  CHECK(cause(R"({"choice": 1, "reason": "\udc00"})") == LlmFailure::malformed);
  CHECK(cause("{\"choice\": 1, \"reason\": \"a\tb\"}") == LlmFailure::malformed);  // raw tab
  // The object is level 1: 31 arrays inside reach level 32, 32 arrays go deeper.
  CHECK(cause(nested_arrays(31)) == LlmFailure::deadline);
  CHECK(cause(nested_arrays(32)) == LlmFailure::malformed);
  // A message quoting a reply cut inside a two-byte character is still valid UTF-8.
  const std::string story = std::string(79, 'x') + "\xc3\xa9" + " et la suite";
  try {
    parse_reply(story, 3);
    FAIL("accepted");
  } catch (const LlmError& e) {
    CHECK(valid_utf8(e.what()));
    CHECK(std::string(e.what()).find(std::string(79, 'x') + "...'") != std::string::npos);
  }
  // A reason with bytes that are not UTF-8 keeps its text, the bytes replaced.
  const ModelChoice odd = parse_reply("{\"choice\": 1, \"reason\": \"ok \xff\xfe done\"}", 3);
  CHECK(odd.reason == "ok ?? done");
  CHECK(parse_reply(R"({"choice": 1, "reason": "\u00e9\u00e9"})", 1, 3).reason == "\xc3\xa9");
}

TEST_CASE("a choice that covers fewer mandatory edges than another candidate is illegal") {
  ScriptedBackend backend;
  backend.answer = [](const LlmRequest&) { return says(R"({"choice": 1, "reason": "r"})"); };
  LlmPolicy policy(backend);
  DecisionContext ctx = context();
  ctx.preferences.mandatory = {"A2A1"};
  ctx.candidates[1].mandatory_covered = {"A2A1"};
  ctx.candidates[2].mandatory_covered = {"A2A1"};
  const decision::Decision d = policy.decide(ctx);
  CHECK(d.rationale.policy == "rules");
  CHECK(d.chosen == 1);
  CHECK(d.rationale.fallbacks.at(0).find("path1 covers fewer mandatory edges") !=
        std::string::npos);
  CHECK(policy.stats().fallbacks[static_cast<std::size_t>(LlmFailure::illegal)] == 1);
}

TEST_CASE("a malformed reply is not cached: the same prompt asks the model again") {
  ScriptedBackend backend;
  backend.answer = [&](const LlmRequest&) {
    return says(backend.calls == 1 ? "oops" : R"({"choice": 2, "reason": "r"})");
  };
  LlmPolicy policy(backend);
  CHECK(policy.decide(context()).rationale.policy == "rules");
  CHECK(policy.decide(context()).rationale.policy == "llm");
  CHECK(backend.calls == 2);
}

TEST_CASE("an exception that is not an LlmError reaches decide(), also from a prefetch worker") {
  ScriptedBackend backend;
  backend.answer = [](const LlmRequest&) -> LlmReply { throw std::runtime_error("out of memory"); };
  LlmPolicy policy(backend);
  const DecisionContext ctx = context();
  const DecisionContext* one[] = {&ctx};
  policy.prefetch(one);  // the worker must not terminate the process
  CHECK_THROWS_WITH_AS(policy.decide(ctx), "out of memory", std::runtime_error);
  CHECK_THROWS_WITH_AS(policy.decide(context("other")), "out of memory", std::runtime_error);
}

TEST_CASE(
    "a late reply fills the cache, and a worker waiting on it does not starve the next batch") {
  ScriptedBackend backend;
  std::mutex m;
  std::condition_variable cv;
  bool release = false;
  backend.answer = [&](const LlmRequest& r) {
    if (r.user.find("veh_slow") != std::string::npos) {
      std::unique_lock lock(m);
      cv.wait_for(lock, std::chrono::seconds(5), [&] { return release; });
    }
    return says(R"({"choice": 1, "reason": "r"})");
  };
  LlmOptions options;
  options.max_concurrency = 1;
  options.batch_deadline = 0.5;
  LlmPolicy policy(backend, decision::RuleBasedPolicy{}, options);
  const DecisionContext slow = context("veh_slow"), fast = context("veh_fast");
  const DecisionContext* first[] = {&slow};
  policy.prefetch(first);
  CHECK(policy.decide(slow).rationale.fallbacks.at(0).find("llm: deadline") == 0);
  const DecisionContext* second[] = {&fast};
  policy.prefetch(second);  // the one worker is still held by veh_slow: another takes veh_fast
  CHECK(policy.decide(fast).rationale.policy == "llm");
  {
    std::lock_guard lock(m);
    release = true;
  }
  cv.notify_all();
  // Once the late reply is in, the same prompt is decided by the model from the cache (until
  // then this batch's failure for it stands, which asks nothing).
  const DecisionContext* third[] = {&fast};
  policy.prefetch(third);  // a new batch, in which veh_slow's prompt has no failure (cached fast)
  for (int i = 0; i < 500 && policy.stats().requests < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  REQUIRE(policy.stats().requests == 2);  // (counted together with its caching)
  CHECK(policy.decide(slow).rationale.policy == "llm");
  CHECK(backend.calls == 2);
}

TEST_CASE("the reply cache keeps its capacity, oldest out first; capacity 0 keeps nothing") {
  ReplyCache cache(2);
  cache.insert("a", says("1"));
  cache.insert("b", says("2"));
  cache.insert("a", says("changed"));  // kept already: the first reply stays
  REQUIRE(cache.find("a") != nullptr);
  CHECK(cache.find("a")->content == "1");
  cache.insert("c", says("3"));  // over capacity: "a", the oldest, leaves
  CHECK(cache.find("a") == nullptr);
  CHECK(cache.find("b")->content == "2");
  CHECK(cache.find("c")->content == "3");
  CHECK(cache.size() == 2);
  ReplyCache none(0);
  none.insert("a", says("1"));
  CHECK_FALSE(none.contains("a"));
  // Through the policy: with one entry, the second prompt pushes out the first, which is asked
  // again.
  ScriptedBackend backend;
  backend.answer = [](const LlmRequest&) { return says(R"({"choice": 1, "reason": "r"})"); };
  LlmOptions options;
  options.cache_entries = 1;
  LlmPolicy policy(backend, decision::RuleBasedPolicy{}, options);
  for (const char* vehicle : {"veh_a", "veh_a", "veh_b", "veh_a"}) policy.decide(context(vehicle));
  CHECK(backend.calls == 3);
  CHECK(policy.stats().cache_hits == 1);
}

TEST_CASE(
    "a prefetched context is decided on its prefetched prompt; another decision is prepared anew") {
  ScriptedBackend backend;
  std::vector<std::string> prompts;
  std::mutex m;
  backend.answer = [&](const LlmRequest& r) {
    std::lock_guard lock(m);
    prompts.push_back(r.user);
    return says(R"({"choice": 1, "reason": "r"})");
  };
  LlmPolicy policy(backend);
  DecisionContext ctx = context();
  const DecisionContext* one[] = {&ctx};
  policy.prefetch(one);
  CHECK(policy.decide(ctx).rationale.policy == "llm");
  CHECK(backend.calls == 1);  // decided on the prefetched reply
  // The same address now holds another vehicle's decision: it gets its own prompt.
  ctx = context("veh_other");
  CHECK(policy.decide(ctx).rationale.policy == "llm");
  REQUIRE(prompts.size() == 2);
  CHECK(prompts[1].find("veh_other") != std::string::npos);
  // The same address, vehicle and candidates but a later decision with other numbers: anew too.
  policy.prefetch(one);
  ctx.time = 90;
  ctx.candidates[0].expected_time = 80;
  CHECK(policy.decide(ctx).rationale.policy == "llm");
  REQUIRE(prompts.size() == 3);  // (the prefetch sent nothing: veh_other's reply is cached)
  CHECK(prompts[2].find("expected time 80 s") != std::string::npos);
}

TEST_CASE("a late reply of one batch does not count for the next; unsent ones are dropped") {
  ScriptedBackend backend;
  std::mutex m;
  std::condition_variable cv;
  bool release = false;
  backend.answer = [&](const LlmRequest& r) {
    std::unique_lock lock(m);
    if (r.user.find("veh_slow") != std::string::npos) {
      cv.wait_for(lock, std::chrono::seconds(5), [&] { return release; });
    } else if (r.user.find("veh_b") != std::string::npos) {
      release = true;  // lets veh_slow's late reply in while this batch still waits for b's
      cv.notify_all();
      lock.unlock();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return says(R"({"choice": 1, "reason": "r"})");
  };
  LlmOptions options;
  options.max_concurrency = 1;
  options.batch_deadline = 0.2;
  LlmPolicy policy(backend, decision::RuleBasedPolicy{}, options);
  // Batch 1: veh_slow is in flight at the deadline and veh_never, behind it, was never sent.
  const DecisionContext slow = context("veh_slow"), never = context("veh_never");
  const DecisionContext* first[] = {&slow, &never};
  policy.prefetch(first);
  CHECK(backend.calls == 1);
  CHECK(policy.decide(never).rationale.fallbacks.at(0).find("llm: deadline") == 0);
  CHECK(backend.calls == 1);  // its failure stands for this batch: not asked again
  // Batch 2: veh_slow's late reply comes in first; the batch still waits for veh_b's own.
  const DecisionContext b = context("veh_b");
  const DecisionContext* second[] = {&b};
  policy.prefetch(second);
  CHECK(policy.decide(b).rationale.policy == "llm");
  for (int i = 0; i < 500 && policy.stats().requests < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // time for a dropped one to go
  const LlmStats s = policy.stats();
  CHECK(s.requests == 2);
  CHECK(backend.calls == 2);  // veh_never was dropped, never sent
  CHECK(s.latency_ms.size() == 2);
}

}  // namespace test_llm
