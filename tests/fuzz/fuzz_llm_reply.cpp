// A language model's reply, as LlmPolicy receives it: the first byte sets which candidates use a
// forbidden edge and which cover the mandatory one, the rest is the reply's content. parse_reply
// must accept only an in-range choice with a UTF-8 reason; the policy's decision, by the model or
// by its fallback, must be a legal candidate: no forbidden edge unless all have one, then the most
// mandatory edges (checked here by its own definition, not with the library's admissible()).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dynroute/llm/policy.hpp"
#include "dynroute/llm/reply.hpp"
#include "fuzz/fuzz_support.hpp"

using namespace dynroute;

namespace {

struct ReplayBackend {
  std::string content;
  llm::LlmReply complete(const llm::LlmRequest&) const { return {content, 10, 10}; }
};

decision::DecisionContext context(std::uint8_t shape) {
  decision::DecisionContext ctx;
  ctx.vehicle = "veh";
  ctx.current_edge = "a";
  ctx.target_edge = "z";
  ctx.preferences.avoid = {"x"};
  ctx.preferences.mandatory = {"m"};
  for (int i = 0; i < 3; ++i) {
    decision::Candidate c;
    std::string middle = "e";
    middle += std::to_string(i);  // (not "e" + ...: GCC 12 warns falsely, -Wrestrict)
    c.edges = {"a", middle, "z"};
    c.nodes.resize(3);
    c.expected_time = 60.0 + 15 * i;
    c.static_cost = 50.0 + 10 * i;
    c.variance = 9;
    c.traffic_lights = i;
    if (shape & (1u << i)) c.forbidden_hit = {"x"};
    if (shape & (8u << i)) c.mandatory_covered = {"m"};
    ctx.candidates.push_back(c);
  }
  return ctx;
}

// Rank of a candidate by the rules for preferences: lower is better.
int preference_rank(const decision::Candidate& c) {
  return (c.forbidden_hit.empty() ? 0 : 10) - static_cast<int>(c.mandatory_covered.size());
}

bool valid_utf8(const std::string& s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    const std::size_t len = b < 0x80         ? 1
                            : (b >> 5) == 6  ? 2
                            : (b >> 4) == 14 ? 3
                            : (b >> 3) == 30 ? 4
                                             : 0;
    if (len == 0 || i + len > s.size()) return false;
    for (std::size_t j = 1; j < len; ++j) {
      if ((static_cast<unsigned char>(s[i + j]) >> 6) != 2) return false;
    }
    i += len;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  const std::uint8_t shape = in.byte();
  ReplayBackend backend{std::string(in.rest())};
  std::optional<std::size_t> parsed;
  fuzz::accepts([&] {
    const llm::ModelChoice choice = llm::parse_reply(backend.content, 3, 64);
    FUZZ_CHECK(choice.index < 3);
    FUZZ_CHECK(choice.reason.size() <= 64 && valid_utf8(choice.reason));
    parsed = choice.index;
  });
  const decision::DecisionContext ctx = context(shape);
  llm::LlmPolicy policy(backend);
  const decision::Decision d = policy.decide(ctx);  // never throws: failures fall back
  FUZZ_CHECK(d.chosen < ctx.candidates.size());
  int best = preference_rank(ctx.candidates[0]);
  for (const auto& c : ctx.candidates) best = std::min(best, preference_rank(c));
  FUZZ_CHECK(preference_rank(ctx.candidates[d.chosen]) == best);
  FUZZ_CHECK(valid_utf8(d.rationale.text) && valid_utf8(d.rationale.model_reason));
  FUZZ_CHECK((d.rationale.policy == "llm") == d.rationale.fallbacks.empty());
  // A reply that parses to a legal choice is taken as it is (a policy that always fell back
  // would pass every check above).
  if (parsed && preference_rank(ctx.candidates[*parsed]) == best) {
    FUZZ_CHECK(d.rationale.policy == "llm" && d.chosen == *parsed);
  }
  return 0;
}
