// LlmPolicy<Backend, Fallback>: a language model as a DecisionPolicy. It asks the model through
// any LlmBackend, validates the reply, and falls back to another policy (rules by default) on any
// failure, saying why in the rationale.
//
// Contract
//   decide(ctx): scores the candidates with a BayesianPolicy (the posterior goes into the prompt
//   and into the rationale), builds the prompt (llm/prompt.hpp), and takes the reply from this
//   batch's prefetched replies, else from the cache of earlier replies to the same prompt, else
//   asks the backend now. The reply must parse (llm/reply.hpp) and its choice must be admissible
//   (decision::admissible: no forbidden edge, the most mandatory edges, where some candidate
//   allows it). Then the Decision is the model's: policy "llm", rationale from decision::explain
//   with the posterior, the model's reason in Rationale::model_reason and in the text. Otherwise
//   (an LlmError from the backend or the checks) the fallback decides and its rationale's
//   fallbacks begins with "llm: CAUSE: what happened"; the cause is counted in stats().
//   prefetch(batch): the navigator's hook for a batch of decisions (called before their
//   decide()): every prompt not cached is sent at once, at most max_concurrency in flight, and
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
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <variant>
#include <vector>

#include "dynroute/decision/policy.hpp"
#include "dynroute/llm/backend.hpp"
#include "dynroute/llm/prompt.hpp"
#include "dynroute/llm/reply.hpp"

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
  ~LlmPolicy();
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
  struct Failed {
    LlmFailure cause;
    std::string message;
  };
  // A reply, a failure with its cause, or an exception other than LlmError (rethrown by the
  // decide() that meets it: a worker thread must not let it escape).
  using Outcome = std::variant<LlmReply, Failed, std::exception_ptr>;
  struct Job {
    LlmRequest request;
    std::size_t batch;
  };

  std::vector<double> posterior_of(const decision::DecisionContext& ctx,
                                   std::size_t& bayes_choice) const;
  Outcome ask(const LlmRequest& request);
  std::optional<Outcome> known(const std::string& prompt);
  void remember(const std::string& prompt, const LlmReply& reply, std::size_t choices);
  decision::Decision conclude(const decision::DecisionContext& ctx, const LlmReply& reply,
                              const std::vector<double>& posterior, std::size_t bayes_choice);
  decision::Decision fall_back(const decision::DecisionContext& ctx, LlmFailure cause,
                               const std::string& message);
  void work();

  Backend* backend_;
  Fallback fallback_;
  LlmOptions o_;
  decision::BayesianPolicy bayes_;

  mutable std::mutex mutex_;  // guards everything below
  std::condition_variable wake_, done_;
  LlmStats stats_;
  std::unordered_map<std::string, LlmReply> cache_;
  std::deque<std::string> cache_order_;
  std::unordered_map<std::string, Outcome> batch_outcomes_;  // this batch's, by prompt
  std::deque<Job> jobs_;
  std::size_t batch_ = 0, pending_ = 0, busy_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <LlmBackend B, decision::DecisionPolicy F>
LlmPolicy<B, F>::LlmPolicy(B& backend, F fallback, LlmOptions options, decision::BayesOptions bayes)
    : backend_(&backend), fallback_(std::move(fallback)), o_(options), bayes_(bayes) {
  if (o_.max_concurrency < 1 || !(o_.batch_deadline > 0)) {
    throw InvalidArgument("LlmPolicy: max_concurrency " + std::to_string(o_.max_concurrency) +
                          " must be >= 1 and batch_deadline " + std::to_string(o_.batch_deadline) +
                          " s > 0");
  }
}

template <LlmBackend B, decision::DecisionPolicy F>
LlmPolicy<B, F>::~LlmPolicy() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    jobs_.clear();
  }
  wake_.notify_all();
  for (std::thread& w : workers_) w.join();  // waits for requests in flight
}

template <LlmBackend B, decision::DecisionPolicy F>
std::vector<double> LlmPolicy<B, F>::posterior_of(const decision::DecisionContext& ctx,
                                                  std::size_t& bayes_choice) const {
  const decision::Decision bayes = bayes_.decide(ctx);
  bayes_choice = bayes.chosen;
  std::vector<double> posterior(ctx.candidates.size(), 0.0);
  for (std::size_t i = 0; i < posterior.size() && i < bayes.rationale.scores.size(); ++i) {
    posterior[i] = bayes.rationale.scores[i].posterior;
  }
  return posterior;
}

template <LlmBackend B, decision::DecisionPolicy F>
typename LlmPolicy<B, F>::Outcome LlmPolicy<B, F>::ask(const LlmRequest& request) {
  const auto start = std::chrono::steady_clock::now();
  Outcome outcome;
  try {
    outcome = backend_->complete(request);
  } catch (const LlmError& e) {
    outcome = Failed{e.cause(), e.what()};
  } catch (...) {
    outcome = std::current_exception();
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::lock_guard lock(mutex_);  // counted and cached at once: stats() never sees one alone
  ++stats_.requests;
  stats_.latency_ms.push_back(ms);
  if (const auto* reply = std::get_if<LlmReply>(&outcome)) {
    stats_.prompt_tokens += std::max(0L, reply->prompt_tokens);
    stats_.completion_tokens += std::max(0L, reply->completion_tokens);
    remember(request.user, *reply, request.choices);
  }
  return outcome;
}

template <LlmBackend B, decision::DecisionPolicy F>
auto LlmPolicy<B, F>::known(const std::string& prompt) -> std::optional<Outcome> {
  // This batch's reply; else a cached one (also a reply that came after the batch's deadline);
  // else this batch's failure.
  std::lock_guard lock(mutex_);
  const auto batch = batch_outcomes_.find(prompt);
  const bool in_batch = batch != batch_outcomes_.end();
  if (in_batch && std::holds_alternative<LlmReply>(batch->second)) return batch->second;
  if (const auto it = cache_.find(prompt); it != cache_.end()) {
    if (!in_batch) ++stats_.cache_hits;
    return it->second;
  }
  if (in_batch) return batch->second;
  return std::nullopt;
}

// Caches a reply that parses (a malformed one is not worth keeping); called with mutex_ held.
template <LlmBackend B, decision::DecisionPolicy F>
void LlmPolicy<B, F>::remember(const std::string& prompt, const LlmReply& reply,
                               std::size_t choices) {
  if (o_.cache_entries == 0 || cache_.count(prompt) != 0) return;
  try {
    parse_reply(reply.content, choices);
  } catch (const LlmError&) {
    return;
  }
  cache_.emplace(prompt, reply);
  cache_order_.push_back(prompt);
  while (cache_order_.size() > o_.cache_entries) {
    cache_.erase(cache_order_.front());
    cache_order_.pop_front();
  }
}

template <LlmBackend B, decision::DecisionPolicy F>
decision::Decision LlmPolicy<B, F>::decide(const decision::DecisionContext& ctx) {
  decision::detail::require_candidates(ctx);
  std::size_t bayes_choice = 0;
  const std::vector<double> posterior = posterior_of(ctx, bayes_choice);
  const LlmRequest request = build_request(ctx, posterior);
  {
    std::lock_guard lock(mutex_);
    ++stats_.decisions;
  }
  std::optional<Outcome> outcome = known(request.user);
  if (!outcome) outcome = ask(request);
  if (const auto* error = std::get_if<std::exception_ptr>(&*outcome))
    std::rethrow_exception(*error);
  if (const auto* failed = std::get_if<Failed>(&*outcome)) {
    return fall_back(ctx, failed->cause, failed->message);
  }
  try {
    return conclude(ctx, std::get<LlmReply>(*outcome), posterior, bayes_choice);
  } catch (const LlmError& e) {
    return fall_back(ctx, e.cause(), e.what());
  }
}

template <LlmBackend B, decision::DecisionPolicy F>
decision::Decision LlmPolicy<B, F>::conclude(const decision::DecisionContext& ctx,
                                             const LlmReply& reply,
                                             const std::vector<double>& posterior,
                                             std::size_t bayes_choice) {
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
  decision::Decision d{
      choice.index, decision::explain(ctx, choice.index, "llm", "the model's choice", &posterior)};
  d.rationale.model_reason = choice.reason;
  d.rationale.text += " The model's reason: " + choice.reason;
  std::lock_guard lock(mutex_);
  ++stats_.by_model;
  if (choice.index == bayes_choice) ++stats_.agree_with_bayes;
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
  std::vector<LlmRequest> todo;
  for (const decision::DecisionContext* ctx : batch) {
    if (ctx == nullptr || ctx->candidates.empty()) continue;
    std::size_t bayes_choice = 0;
    LlmRequest request = build_request(*ctx, posterior_of(*ctx, bayes_choice));
    const bool seen = std::any_of(todo.begin(), todo.end(),
                                  [&](const LlmRequest& r) { return r.user == request.user; });
    if (!seen) todo.push_back(std::move(request));
  }
  std::unique_lock lock(mutex_);
  ++batch_;
  batch_outcomes_.clear();
  pending_ = 0;
  std::vector<std::string> sent;
  for (LlmRequest& request : todo) {
    if (cache_.count(request.user) != 0) continue;
    sent.push_back(request.user);
    jobs_.push_back({std::move(request), batch_});
    ++pending_;
  }
  if (pending_ == 0) return;
  // max_concurrency idle workers for this batch, beside those still busy with late replies.
  while (workers_.size() < busy_ + o_.max_concurrency) workers_.emplace_back([this] { work(); });
  wake_.notify_all();
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(o_.batch_deadline));
  done_.wait_until(lock, until, [this] { return pending_ == 0; });
  jobs_.clear();  // not sent yet: late as well
  for (const std::string& prompt : sent) {
    batch_outcomes_.emplace(
        prompt, Failed{LlmFailure::deadline, "deadline: no reply within the batch's " +
                                                 std::to_string(o_.batch_deadline) + " s"});
  }
  if (pending_ > 0) ++batch_;  // replies still coming belong to no batch now
  pending_ = 0;
}

template <LlmBackend B, decision::DecisionPolicy F>
void LlmPolicy<B, F>::work() {
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
    if (stopping_) return;
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    ++busy_;
    lock.unlock();
    Outcome outcome = ask(job.request);
    lock.lock();
    --busy_;
    if (job.batch == batch_) {
      batch_outcomes_.emplace(job.request.user, std::move(outcome));
      if (--pending_ == 0) done_.notify_all();
    }
  }
}

}  // namespace dynroute::llm
