// LlmPolicy<Backend, Fallback>: a language model as a DecisionPolicy. It asks the model through
// any LlmBackend, validates the reply, and falls back to another policy (rules by default) on any
// failure, saying why in the rationale.
//
// Contract
//   decide(ctx): scores the candidates with a BayesianPolicy (the posterior goes into the prompt
//   and into the rationale; a context prefetched in this batch was scored then, once, unless its
//   vehicle, time or candidates' expected times changed since), builds the
//   prompt (llm/prompt.hpp), and takes the reply from this batch's prefetched replies, else from
//   the cache of earlier replies to the same prompt (llm/reply_cache.hpp), else asks the backend
//   now. The reply must parse (llm/reply.hpp) and its choice must be admissible
//   (decision::admissible: no forbidden edge, the most mandatory edges, where some candidate
//   allows it). Then the Decision is the model's: policy "llm", rationale from decision::explain
//   with the posterior, the model's reason in Rationale::model_reason and in the text. Otherwise
//   (an LlmError from the backend or the checks) the fallback decides and its rationale's
//   fallbacks begins with "llm: CAUSE: what happened"; the cause is counted in stats().
//   prefetch(batch): the navigator's hook for a batch of decisions (called before their
//   decide()): every prompt not cached is sent at once through a RequestPool
//   (llm/request_pool.hpp), at most max_concurrency in flight, and
//   the call returns when all replied or batch_deadline seconds passed; a prompt still
//   unanswered then falls back with cause "deadline" when its decide() comes (its reply, if it
//   comes later, still fills the cache).
//   Only replies that parse are cached (at most cache_entries; the oldest leave first). A reply
//   later than its batch's deadline still fills the cache, and a decide() that finds it there
//   uses it. A worker busy with a late reply does not count against the next batch's
//   max_concurrency. An exception other than LlmError from the backend, on a worker too, is
//   rethrown from the decide() of its prompt.
//   Thread safety: decide and prefetch are called from one thread; the workers call the backend
//   concurrently (LlmBackend requires that to be safe).
//   Checked: options (max_concurrency >= 1, batch_deadline > 0) throw InvalidArgument; an empty
//   candidate list throws InvalidArgument as every policy does; exceptions other than LlmError
//   from the backend propagate.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <exception>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <variant>
#include <vector>

#include "dynroute/decision/policy.hpp"
#include "dynroute/llm/backend.hpp"
#include "dynroute/llm/prompt.hpp"
#include "dynroute/llm/reply.hpp"
#include "dynroute/llm/reply_cache.hpp"
#include "dynroute/llm/request_pool.hpp"

namespace dynroute::llm {

struct LlmOptions {
  std::size_t max_concurrency = 4;   // requests in flight for a batch
  double batch_deadline = 30;        // s a batch waits for its replies
  std::size_t cache_entries = 4096;  // replies kept by prompt (0: none)
};

struct LlmStats {
  std::size_t decisions = 0;  // decide() calls
  std::size_t by_model = 0;   // decided by the model (the rest fell back)
  std::size_t requests = 0;   // sent to the backend
  std::size_t cache_hits = 0;
  std::size_t agree_with_bayes = 0;  // model decisions equal to BayesianPolicy's choice
  std::array<std::size_t, llm_failure_count> fallbacks{};  // by LlmFailure
  long prompt_tokens = 0, completion_tokens = 0;           // summed where the server said
  std::vector<double> latency_ms;                          // per request, in completion order
  std::size_t fallback_total() const {
    std::size_t n = 0;
    for (std::size_t f : fallbacks) n += f;
    return n;
  }
};

template <LlmBackend Backend, decision::DecisionPolicy Fallback = decision::RuleBasedPolicy>
class LlmPolicy {
 public:
  // `backend` is the caller's and must outlive the policy.
  explicit LlmPolicy(Backend& backend, Fallback fallback = {}, LlmOptions options = {},
                     decision::BayesOptions bayes = {});
  LlmPolicy(const LlmPolicy&) = delete;
  LlmPolicy& operator=(const LlmPolicy&) = delete;

  decision::Decision decide(const decision::DecisionContext& ctx);
  void prefetch(std::span<const decision::DecisionContext* const> batch);

  std::string_view name() const noexcept { return "llm"; }
  LlmStats stats() const {
    std::lock_guard lock(mutex_);
    return stats_;
  }

 private:
  // A context made ready for the model: its prompt, the posterior shown in it, Bayes' choice.
  struct Prepared {
    LlmRequest request;
    std::vector<double> posterior;
    std::size_t bayes_choice = 0;
    // Which context it was made from: its vehicle, time and candidates' expected times.
    std::string vehicle;
    double time = 0;
    std::vector<double> expected_times;
    bool made_from(const decision::DecisionContext& ctx) const;
  };

  static const LlmOptions& checked(const LlmOptions& options);
  Prepared prepare(const decision::DecisionContext& ctx) const;
  Prepared prepared_for(const decision::DecisionContext& ctx);
  void record(const LlmRequest& request, const RequestOutcome& outcome, double ms);
  std::optional<RequestOutcome> known(const std::string& prompt);
  decision::Decision conclude(const decision::DecisionContext& ctx, const LlmReply& reply,
                              const Prepared& prepared);
  decision::Decision fall_back(const decision::DecisionContext& ctx, LlmFailure cause,
                               const std::string& message);

  Fallback fallback_;
  LlmOptions o_;
  decision::BayesianPolicy bayes_;

  // This batch's (decide and prefetch run on one thread): contexts scored by prefetch, by
  // address, and the outcomes of its requests, by prompt.
  std::unordered_map<const decision::DecisionContext*, Prepared> prepared_;
  std::unordered_map<std::string, RequestOutcome> batch_outcomes_;

  mutable std::mutex mutex_;  // guards stats_ and cache_ (the pool's workers record into them)
  LlmStats stats_;
  ReplyCache cache_;
  RequestPool<Backend> pool_;  // last: its workers stop before the members they record into
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <LlmBackend B, decision::DecisionPolicy F>
const LlmOptions& LlmPolicy<B, F>::checked(const LlmOptions& o) {
  if (o.max_concurrency < 1 || !(o.batch_deadline > 0)) {
    throw InvalidArgument("LlmPolicy: max_concurrency " + std::to_string(o.max_concurrency) +
                          " must be >= 1 and batch_deadline " + std::to_string(o.batch_deadline) +
                          " s > 0");
  }
  return o;
}

template <LlmBackend B, decision::DecisionPolicy F>
LlmPolicy<B, F>::LlmPolicy(B& backend, F fallback, LlmOptions options, decision::BayesOptions bayes)
    : fallback_(std::move(fallback)),
      o_(checked(options)),
      bayes_(bayes),
      cache_(o_.cache_entries),
      pool_(backend, o_.max_concurrency,
            [this](const LlmRequest& request, const RequestOutcome& outcome, double ms) {
              record(request, outcome, ms);
            }) {}

template <LlmBackend B, decision::DecisionPolicy F>
auto LlmPolicy<B, F>::prepare(const decision::DecisionContext& ctx) const -> Prepared {
  decision::BayesianChoice bayes = bayes_.choose(ctx);
  Prepared p;
  p.posterior = decision::posteriors(bayes.scores);
  p.bayes_choice = bayes.chosen;
  p.request = build_request(ctx, p.posterior);
  p.vehicle = ctx.vehicle;
  p.time = ctx.time;
  for (const decision::Candidate& c : ctx.candidates) p.expected_times.push_back(c.expected_time);
  return p;
}

template <LlmBackend B, decision::DecisionPolicy F>
bool LlmPolicy<B, F>::Prepared::made_from(const decision::DecisionContext& ctx) const {
  if (vehicle != ctx.vehicle || time != ctx.time) return false;
  if (expected_times.size() != ctx.candidates.size()) return false;
  for (std::size_t i = 0; i < expected_times.size(); ++i) {
    if (expected_times[i] != ctx.candidates[i].expected_time) return false;
  }
  return true;
}

// The context's preparation from this batch's prefetch (used once), else made now.
template <LlmBackend B, decision::DecisionPolicy F>
auto LlmPolicy<B, F>::prepared_for(const decision::DecisionContext& ctx) -> Prepared {
  const auto it = prepared_.find(&ctx);
  if (it == prepared_.end() || !it->second.made_from(ctx)) return prepare(ctx);
  Prepared p = std::move(it->second);
  prepared_.erase(it);
  return p;
}

// Counts a request and caches its reply if it parses (a malformed one is not worth keeping), at
// once: stats() never sees one without the other. Called by the pool, on its workers too.
template <LlmBackend B, decision::DecisionPolicy F>
void LlmPolicy<B, F>::record(const LlmRequest& request, const RequestOutcome& outcome, double ms) {
  std::lock_guard lock(mutex_);
  ++stats_.requests;
  stats_.latency_ms.push_back(ms);
  const auto* reply = std::get_if<LlmReply>(&outcome);
  if (reply == nullptr) return;
  stats_.prompt_tokens += std::max(0L, reply->prompt_tokens);
  stats_.completion_tokens += std::max(0L, reply->completion_tokens);
  try {
    parse_reply(reply->content, request.choices);
  } catch (const LlmError&) {
    return;
  }
  cache_.insert(request.user, *reply);
}

template <LlmBackend B, decision::DecisionPolicy F>
auto LlmPolicy<B, F>::known(const std::string& prompt) -> std::optional<RequestOutcome> {
  // This batch's reply; else a cached one (also a reply that came after the batch's deadline);
  // else this batch's failure.
  const auto batch = batch_outcomes_.find(prompt);
  const bool in_batch = batch != batch_outcomes_.end();
  if (in_batch && std::holds_alternative<LlmReply>(batch->second)) return batch->second;
  {
    std::lock_guard lock(mutex_);
    if (const LlmReply* cached = cache_.find(prompt)) {
      if (!in_batch) ++stats_.cache_hits;
      return *cached;
    }
  }
  if (in_batch) return batch->second;
  return std::nullopt;
}

template <LlmBackend B, decision::DecisionPolicy F>
decision::Decision LlmPolicy<B, F>::decide(const decision::DecisionContext& ctx) {
  decision::detail::require_candidates(ctx);
  const Prepared prepared = prepared_for(ctx);
  {
    std::lock_guard lock(mutex_);
    ++stats_.decisions;
  }
  std::optional<RequestOutcome> outcome = known(prepared.request.user);
  if (!outcome) outcome = pool_.ask(prepared.request);
  if (const auto* error = std::get_if<std::exception_ptr>(&*outcome))
    std::rethrow_exception(*error);
  if (const auto* failed = std::get_if<FailedRequest>(&*outcome)) {
    return fall_back(ctx, failed->cause, failed->message);
  }
  try {
    return conclude(ctx, std::get<LlmReply>(*outcome), prepared);
  } catch (const LlmError& e) {
    return fall_back(ctx, e.cause(), e.what());
  }
}

template <LlmBackend B, decision::DecisionPolicy F>
decision::Decision LlmPolicy<B, F>::conclude(const decision::DecisionContext& ctx,
                                             const LlmReply& reply, const Prepared& prepared) {
  const ModelChoice choice = parse_reply(reply.content, ctx.candidates.size());
  const std::vector<std::size_t> legal = decision::admissible(ctx);
  if (std::find(legal.begin(), legal.end(), choice.index) == legal.end()) {
    const decision::Candidate& chosen = ctx.candidates[choice.index];
    const decision::Candidate& better = ctx.candidates[legal.front()];
    const bool forbidden = !chosen.forbidden_hit.empty() && better.forbidden_hit.empty();
    throw LlmError(LlmFailure::illegal,
                   "path" + std::to_string(choice.index + 1) +
                       (forbidden ? " uses forbidden edge " + chosen.forbidden_hit[0]
                                  : " covers fewer mandatory edges") +
                       " while path" + std::to_string(legal.front() + 1) + " does not");
  }
  decision::Decision d{choice.index, decision::explain(ctx, choice.index, "llm",
                                                       "the model's choice", prepared.posterior)};
  d.rationale.model_reason = choice.reason;
  d.rationale.text += " The model's reason: " + choice.reason;
  std::lock_guard lock(mutex_);
  ++stats_.by_model;
  if (choice.index == prepared.bayes_choice) ++stats_.agree_with_bayes;
  return d;
}

template <LlmBackend B, decision::DecisionPolicy F>
decision::Decision LlmPolicy<B, F>::fall_back(const decision::DecisionContext& ctx,
                                              LlmFailure cause, const std::string& message) {
  decision::Decision d = fallback_.decide(ctx);
  d.rationale.fallbacks.insert(d.rationale.fallbacks.begin(), "llm: " + message);
  std::lock_guard lock(mutex_);
  ++stats_.fallbacks[static_cast<std::size_t>(cause)];
  return d;
}

template <LlmBackend B, decision::DecisionPolicy F>
void LlmPolicy<B, F>::prefetch(std::span<const decision::DecisionContext* const> batch) {
  prepared_.clear();
  batch_outcomes_.clear();
  std::vector<LlmRequest> todo;
  for (const decision::DecisionContext* ctx : batch) {
    if (ctx == nullptr || ctx->candidates.empty() || prepared_.count(ctx) != 0) continue;
    const Prepared& p = prepared_.emplace(ctx, prepare(*ctx)).first->second;
    const std::string& prompt = p.request.user;
    const bool seen = std::any_of(todo.begin(), todo.end(),
                                  [&](const LlmRequest& r) { return r.user == prompt; });
    std::lock_guard lock(mutex_);
    if (!seen && !cache_.contains(prompt)) todo.push_back(p.request);
  }
  std::vector<std::string> sent;
  for (const LlmRequest& r : todo) sent.push_back(r.user);
  batch_outcomes_ = pool_.run_batch(std::move(todo), o_.batch_deadline);
  for (const std::string& prompt : sent) {
    batch_outcomes_.emplace(
        prompt, FailedRequest{LlmFailure::deadline, "deadline: no reply within the batch's " +
                                                        std::to_string(o_.batch_deadline) + " s"});
  }
}

}  // namespace dynroute::llm
