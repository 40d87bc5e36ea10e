// RequestPool<Backend>: sends a language model's requests on worker threads, a batch at a time,
// and waits for a batch until its deadline.
//
// Contract
//   run_batch(requests, deadline): the requests (distinct prompts) go to idle workers, at most
//   max_concurrency of them for this batch beside any still busy with an earlier batch's late
//   reply; the call returns, by prompt, the outcomes that came within `deadline` seconds.
//   Requests not yet sent by then are dropped; those in flight finish later and belong to no
//   batch. ask(request) sends one on the calling thread.
//   Every outcome, in time or late, goes to the handler given at construction, on the thread that
//   received it, before run_batch sees it: its owner counts and caches there.
//   An outcome is the reply, the LlmError's cause and message, or any other exception (kept, so
//   that a worker never lets one escape; its owner rethrows it).
//   Thread safety: run_batch and ask are called from one thread; the workers call the backend
//   concurrently (LlmBackend requires that to be safe). The destructor drops unsent requests and
//   waits for those in flight.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <utility>
#include <variant>
#include <vector>

#include "dynroute/llm/backend.hpp"

namespace dynroute::llm {

// A request that failed with an LlmError: its cause and message.
struct FailedRequest {
  LlmFailure cause;
  std::string message;
};
using RequestOutcome = std::variant<LlmReply, FailedRequest, std::exception_ptr>;

template <LlmBackend Backend>
class RequestPool {
 public:
  // Called with each request, its outcome and its latency in ms.
  using Handler = std::function<void(const LlmRequest&, const RequestOutcome&, double)>;

  // `backend` is the caller's and must outlive the pool.
  RequestPool(Backend& backend, std::size_t max_concurrency, Handler on_outcome)
      : backend_(&backend), max_concurrency_(max_concurrency), on_outcome_(std::move(on_outcome)) {}
  ~RequestPool();
  RequestPool(const RequestPool&) = delete;
  RequestPool& operator=(const RequestPool&) = delete;

  std::unordered_map<std::string, RequestOutcome> run_batch(std::vector<LlmRequest> requests,
                                                            double deadline);
  RequestOutcome ask(const LlmRequest& request);

 private:
  struct Job {
    LlmRequest request;
    std::size_t batch;
  };
  void work();

  Backend* backend_;
  std::size_t max_concurrency_;
  Handler on_outcome_;

  std::mutex mutex_;  // guards everything below
  std::condition_variable wake_, done_;
  std::deque<Job> jobs_;
  std::unordered_map<std::string, RequestOutcome> answered_;  // this batch's
  std::size_t batch_ = 0, pending_ = 0, busy_ = 0;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

// ---------------------------------------------------------------------------------------------
// Implementation

template <LlmBackend B>
RequestPool<B>::~RequestPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    jobs_.clear();
  }
  wake_.notify_all();
  for (std::thread& w : workers_) w.join();  // waits for requests in flight
}

template <LlmBackend B>
RequestOutcome RequestPool<B>::ask(const LlmRequest& request) {
  const auto start = std::chrono::steady_clock::now();
  RequestOutcome outcome;
  try {
    outcome = backend_->complete(request);
  } catch (const LlmError& e) {
    outcome = FailedRequest{e.cause(), e.what()};
  } catch (...) {
    outcome = std::current_exception();
  }
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  on_outcome_(request, outcome, ms);
  return outcome;
}

template <LlmBackend B>
std::unordered_map<std::string, RequestOutcome> RequestPool<B>::run_batch(
    std::vector<LlmRequest> requests, double deadline) {
  std::unique_lock lock(mutex_);
  ++batch_;
  answered_.clear();
  pending_ = requests.size();
  if (pending_ == 0) return {};
  for (LlmRequest& request : requests) jobs_.push_back({std::move(request), batch_});
  while (workers_.size() < busy_ + max_concurrency_) workers_.emplace_back([this] { work(); });
  wake_.notify_all();
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(deadline));
  done_.wait_until(lock, until, [this] { return pending_ == 0; });
  jobs_.clear();  // not sent yet: late as well
  ++batch_;       // replies still coming belong to no batch now
  pending_ = 0;
  return std::move(answered_);
}

template <LlmBackend B>
void RequestPool<B>::work() {
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
    if (stopping_) return;
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    ++busy_;
    lock.unlock();
    RequestOutcome outcome = ask(job.request);
    lock.lock();
    --busy_;
    if (job.batch == batch_) {
      answered_.emplace(job.request.user, std::move(outcome));
      if (--pending_ == 0) done_.notify_all();
    }
  }
}

}  // namespace dynroute::llm
