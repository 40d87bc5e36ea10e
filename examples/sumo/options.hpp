// The options of a dynroute-sumo run, their command line and the checks CLI11 cannot express:
// shared by the tool and the command-line fuzzer (tests/fuzz/fuzz_cli.cpp).
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "common/cli_main.hpp"
#include "common/policies.hpp"
#include "dynroute/navigate/options.hpp"
#include "sumo/modes.hpp"

namespace sumo_driver {

struct Options {
  std::string sumocfg, scenario, policy = "bayes", out = "dynroute-sumo-out";
  std::string coordination = "off";
  double coordination_externality = dynroute::navigate::CoordinationOptions{}.externality;
  std::string earliest_way = dynroute::navigate::NavigatorOptions{}.earliest_way ? "on" : "off";
  std::string request;                        // FROM_EDGE:TO_EDGE:SHARE, see request.hpp
  std::string command;                        // the command line, for metrics.json's provenance
  double hold_gain = 0, hold_share = 0;       // the navigator's do-no-harm rule (0, 0: off)
  double saturation = 0;                      // the navigator's spillback rule (0: off)
  std::string loops = "no-yielding-u-turns";  // which looping alternatives are left out
  double keep_turn_occupancy = dynroute::navigate::NavigatorOptions{}.keep_turn_occupancy;
  double demand_until = INFINITY;      // vehicles departing from then on are left out
  std::vector<std::string> sumo_args;  // passed on to SUMO as they are
  std::string export_sft;              // fine-tuning records of the policy's decisions
  std::string llm_url = "http://127.0.0.1:8080/v1", llm_model = "local";
  double llm_timeout = 30, llm_deadline = 30;
  std::size_t llm_concurrency = 4;
  double penetration = 0.3, rerouting_period = 60;
  double end = 0;  // 0: see end_of
  double signal_lookahead = dynroute::navigate::NavigatorOptions{}.signal_lookahead;
  double signal_arrival_spread = dynroute::navigate::NavigatorOptions{}.signal_arrival_spread;
  double decision_distance = dynroute::navigate::NavigatorOptions{}.decision_distance;
  std::size_t alternatives = dynroute::navigate::NavigatorOptions{}.k;
  double horizon = dynroute::navigate::NavigatorOptions{}.horizon;
  double sample_period = 900;
  std::uint64_t seed = 1;
  std::size_t threads = 1;
  bool traci = false;
  bool redecide_unchanged = false;
  double max_speed_factor = dynroute::navigate::NavigatorOptions{}.max_speed_factor;
};

// The scenario and the policy.
inline void add_scenario_options(CLI::App& app, Options& o) {
  auto* cfg = app.add_option("--sumocfg", o.sumocfg, "the SUMO configuration to run");
  auto* scenario = app.add_option("--scenario", o.scenario, "a built-in scenario: manhattan")
                       ->check(CLI::IsMember({"manhattan"}));
  cfg->excludes(scenario);
  app.add_option("--policy", o.policy,
                 driver_kit::policy_list("static, sumo-rerouting", "llm") + " (default bayes)")
      ->check(CLI::IsMember(run_policies()));
}

// The language model's server and the fine-tuning export.
inline void add_llm_options(CLI::App& app, Options& o) {
  app.add_option("--llm-url", o.llm_url,
                 "the OpenAI-compatible server of --policy llm (default http://127.0.0.1:8080/v1; "
                 "key from $DYNROUTE_LLM_API_KEY)");
  app.add_option("--llm-model", o.llm_model, "the model name sent to it (default local)");
  app.add_option("--llm-timeout", o.llm_timeout, "s to wait for one reply (default 30)")
      ->check(driver_kit::positive());
  app.add_option("--llm-deadline", o.llm_deadline,
                 "s a batch of decisions waits for its replies; late ones fall back (default 30)")
      ->check(driver_kit::positive());
  app.add_option("--llm-concurrency", o.llm_concurrency, "requests in flight (default 4)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{256}));
  app.add_option("--export-sft", o.export_sft,
                 "write the decisions as fine-tuning data: FILE.json -> FILE.alpaca.json, "
                 "FILE.sharegpt.json and dataset_info.json beside them");
}

// Who is controlled, for how long, and how the navigator decides.
inline void add_control_options(CLI::App& app, Options& o) {
  app.add_option("--rerouting-period", o.rerouting_period,
                 "s between reroutes of SUMO's device (sumo-rerouting; default 60)")
      ->check(driver_kit::positive());
  app.add_option("--penetration", o.penetration, "share of controlled vehicles (default 0.3)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", o.seed, "seed of the controlled vehicles and of SUMO (default 1)");
  app.add_option(
         "--end", o.end,
         "stop at this simulated time, s (default: the configuration's end + 1800 s, else once "
         "every vehicle arrived, at most a day)")
      ->check(driver_kit::positive());
  app.add_option("--coordination", o.coordination, "on or off (default off)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--coordination-externality", o.coordination_externality,
                 "with coordination, the weight of the wait a vehicle adds to the vehicles booked "
                 "on its way, beside its own (default 1; 0: its own wait only)")
      ->check(driver_kit::non_negative());
  app.add_option("--threads", o.threads, "threads per batch of decisions (default 1)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{64}));
}

inline void add_navigator_options(CLI::App& app, Options& o) {
  app.add_option("--signal-lookahead", o.signal_lookahead,
                 "s ahead within which candidates wait as the signal plans say (default 90)")
      ->check(driver_kit::non_negative());
  app.add_option("--signal-arrival-spread", o.signal_arrival_spread,
                 "a planned wait is the mean over arrivals within +- this share of the time "
                 "ahead (default 0.15; 0: at the forecast arrival alone)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--earliest-way", o.earliest_way,
                 "on: the earliest way to the target by the signals' plans (a time-dependent "
                 "search) is a candidate beside the alternatives (default on)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--decision-distance", o.decision_distance,
                 "m before the end of its edge at which a vehicle decides (default 60)")
      ->check(driver_kit::non_negative());
  app.add_option("--max-speed-factor", o.max_speed_factor,
                 "the fastest a vehicle drives, times its edge's speed limit; positions are read "
                 "only when it could have reached something new (default 2; 0: every step)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--redecide-unchanged", o.redecide_unchanged,
               "decide at every junction with a choice, also when nothing changed since the "
               "vehicle's last decision (same observations, same target)");
  app.add_option("--hold-gain", o.hold_gain,
                 "do no harm: leave the plan only for at least this many s of expected gain "
                 "(default 0: off)")
      ->check(driver_kit::non_negative());
  app.add_option("--hold-share", o.hold_share,
                 "do no harm: leave the plan only for a way faster in at least this share of the "
                 "draws (default 0: off)")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--saturation", o.saturation,
                 "offer no way into an edge (off the plan) filled to this share of its storage "
                 "(default 0: off)")
      ->check(driver_kit::non_negative());
  app.add_option("--loops", o.loops,
                 "alternatives left out while another remains: no-yielding-u-turns (a turnaround "
                 "without a signal, that yields to the other streams; the default), no-u-turns "
                 "(any turnaround), no-revisits (a junction passed twice) or allowed")
      ->check(CLI::IsMember(dynroute::navigate::loops_names));
  app.add_option("--keep-turn-occupancy", o.keep_turn_occupancy,
                 "a vehicle whose edge is filled to this share of its storage changes no lanes: "
                 "it may leave the edge by its planned turn or one its lane leads into (default "
                 "0.5; 0: off)")
      ->check(driver_kit::non_negative());
  app.add_option("--alternatives", o.alternatives, "candidates per decision, k (default 3)")
      ->check(CLI::Range(std::size_t{2}, std::size_t{16}));
  app.add_option(
         "--horizon", o.horizon,
         "s of free-flow driving along the plan that candidates cover, 0: all (default 300)")
      ->check(driver_kit::non_negative());
}

// The demand, SUMO's own arguments and the outputs.
inline void add_demand_and_output_options(CLI::App& app, Options& o) {
  app.add_option("--request", o.request,
                 "FROM_EDGE:TO_EDGE:SHARE: that share of the vehicles (drawn with the seed, "
                 "always controlled) keep their departure time and travel FROM to TO");
  app.add_option("--demand-until", o.demand_until,
                 "leave out the vehicles departing at or after this time, s (the run goes on "
                 "until the others arrive)")
      ->check(driver_kit::positive());
  app.add_option("--sumo-arg", o.sumo_args,
                 "pass this on to SUMO (repeat it: --sumo-arg=--vehroute-output --sumo-arg=r.xml)")
      ->allow_extra_args(false);
  app.add_option("--sample-period", o.sample_period,
                 "s of simulated time between samples of memory and decision latency in "
                 "metrics.json's timing.samples (default 900)")
      ->check(driver_kit::positive());
  app.add_option("--out", o.out, "output directory (default dynroute-sumo-out)");
  app.add_flag("--traci", o.traci, "connect through libtraci (TCP) instead of libsumo");
}

inline void add_run_options(CLI::App& app, Options& o) {
  add_scenario_options(app, o);
  add_llm_options(app, o);
  add_control_options(app, o);
  add_navigator_options(app, o);
  add_demand_and_output_options(app, o);
}

// After parsing a run's command line: a run needs a scenario (CLI::RequiredError otherwise).
inline void check_run_options(const Options& o) {
  if (o.sumocfg.empty() && o.scenario.empty()) throw CLI::RequiredError("--sumocfg or --scenario");
}

}  // namespace sumo_driver
