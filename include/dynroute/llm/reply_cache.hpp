// ReplyCache: a language model's replies kept by prompt, so that a decision whose prompt was
// asked before needs no request.
//
// Contract
//   insert(prompt, reply) keeps the reply unless the prompt is already kept or the capacity is 0;
//   beyond `capacity` entries the oldest leaves first. find(prompt) returns the kept reply or
//   nullptr. Not synchronised: its owner (LlmPolicy) guards it.
//   Complexity: O(1) expected per call, plus the prompt's hash.
#pragma once

#include <cstddef>
#include <deque>
#include <string>
#include <unordered_map>
#include <utility>

#include "dynroute/llm/backend.hpp"

namespace dynroute::llm {

class ReplyCache {
 public:
  explicit ReplyCache(std::size_t capacity) : capacity_(capacity) {}

  const LlmReply* find(const std::string& prompt) const {
    const auto it = by_prompt_.find(prompt);
    return it == by_prompt_.end() ? nullptr : &it->second;
  }
  bool contains(const std::string& prompt) const { return by_prompt_.count(prompt) != 0; }
  void insert(const std::string& prompt, LlmReply reply) {
    if (capacity_ == 0 || contains(prompt)) return;
    by_prompt_.emplace(prompt, std::move(reply));
    oldest_first_.push_back(prompt);
    while (oldest_first_.size() > capacity_) {
      by_prompt_.erase(oldest_first_.front());
      oldest_first_.pop_front();
    }
  }
  std::size_t size() const noexcept { return by_prompt_.size(); }

 private:
  std::size_t capacity_;
  std::unordered_map<std::string, LlmReply> by_prompt_;
  std::deque<std::string> oldest_first_;
};

}  // namespace dynroute::llm
