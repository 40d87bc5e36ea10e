// Must NOT compile: a policy must return a Decision (with its rationale), not a bare index; the
// DecisionPolicy concept rejects this type by name when it is put in a FallbackChain.
// With -DDYNROUTE_CONTROL a real policy is used and it must compile.
#include "dynroute/decision/policy.hpp"

struct IndexOnly {
  int decide(const dynroute::decision::DecisionContext&) { return 0; }
};

int main() {
#ifdef DYNROUTE_CONTROL
  dynroute::decision::FallbackChain chain(dynroute::decision::RuleBasedPolicy{});
#else
  dynroute::decision::FallbackChain chain(IndexOnly{});
#endif
  (void)chain;
}
