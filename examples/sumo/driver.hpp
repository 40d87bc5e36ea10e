// One SUMO run with the navigator deciding for the controlled vehicles: the loop, its progress
// display and what it measures. A template over the SUMO API (libsumo or libtraci, see
// sumo_simulator.hpp); backend_libsumo.cpp and backend_libtraci.cpp instantiate it.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "common/navigation_report.hpp"
#include "common/policies.hpp"
#include "common/sft_export.hpp"
#include "dynroute/decision/policy.hpp"
#if defined(DYNROUTE_SUMO_LLM)
#include "dynroute/llm/openai_backend.hpp"
#include "dynroute/llm/policy.hpp"
#endif
#include "dynroute/navigate/navigator.hpp"
#include "sumo/modes.hpp"
#include "sumo/sumo_simulator.hpp"

namespace sumo_driver {

// Which departing vehicles a run controls, the same ones in every mode: each requested one, and
// each picked by the seeded hash of its id (driver_kit::picked) whose class is one of `classes`
// and that has no stops (a bus keeps its route and stops).
struct ControlRule {
  double penetration = 0;
  std::uint64_t seed = 1;
  std::unordered_set<std::string> requested;
  std::vector<std::string> classes = {"passenger"};

  template <class Api>
  bool takes(const SumoSimulator<Api>& sim, const std::string& vehicle) const {
    if (requested.count(vehicle) != 0) return true;
    return driver_kit::picked(vehicle, penetration, seed) && sim.routable(vehicle, classes);
  }
};

struct DriveOptions {
  std::vector<std::string> sumo_command;  // "sumo", options...
  std::string policy;                     // static, sumo-rerouting (no navigator) or a policy
  ControlRule control;
  double end = 86400;  // s of simulated time at most
  // > 0: SUMO's rerouting device reroutes each controlled vehicle this often (set per vehicle at
  // its departure: a global period would reach every trip, whose routing device SUMO adds anyway)
  double rerouting_period = 0;
  double sample_period = 900;  // s of simulated time between DriveResult::samples
  std::string decisions_path;  // decisions.jsonl: one line per decision, written as it is made
  navigate::NavigatorOptions navigator;
  bool export_sft = false;  // keep every decision as a fine-tuning record (DriveResult::sft)
#if defined(DYNROUTE_SUMO_LLM)
  llm::OpenAiOptions llm_server;  // for policy "llm"
  llm::LlmOptions llm;
#endif
};

struct DriveResult {
  std::vector<std::string> controlled;  // taken under control (ControlRule), in departure order
  // Every vehicle SUMO inserted, with the time it did (s), and every one it had not inserted yet
  // when the run ended; the pending ones the rule would have taken.
  std::unordered_map<std::string, double> departures;
  std::vector<std::string> pending;
  std::unordered_set<std::string> pending_controlled;
  std::unordered_map<std::string, int> teleports;  // by vehicle: teleports started
  navigate::NavigatorStats stats;
  std::vector<navigate::VehicleError> errors;
  std::vector<double> latency_us;  // per decision, its own time (DecisionRecord::latency_us)
  std::vector<double> update_us;   // per step: the navigator's update, decisions included
  std::size_t refused_routes = 0;
  double end_time = 0, wall_s = 0;
  // Wall time in SUMO's steps (with the adapter's observations, observe_s of it) and in the
  // navigator's updates.
  double step_s = 0, observe_s = 0, navigator_s = 0;
  double record_s = 0;  // of navigator_s: writing decisions.jsonl (and the SFT records)
  bool complete = true;
  std::string failure;  // why the run stopped early, if it did: "SUMO: ..." or "dynroute: ..."
  std::string sumo_version;
  driver_kit::SftExport sft;
  nlohmann::json llm;  // policy "llm": what the model decided and why it did not
  std::vector<double> llm_latency_ms;
  // Every DriveOptions::sample_period s of simulated time: the process's memory and the decision
  // latency over the window (for long runs: does anything grow?).
  std::vector<nlohmann::json> samples;
};

// The process's resident set now and at its peak, in MiB (Linux /proc/self/status; 0 elsewhere).
inline std::pair<double, double> resident_mib() {
  std::ifstream status("/proc/self/status");
  std::string key;
  double now = 0, peak = 0;
  while (status >> key) {
    if (key == "VmRSS:") status >> now;
    if (key == "VmHWM:") status >> peak;
  }
  return {now / 1024, peak / 1024};
}

#if defined(DYNROUTE_SUMO_LLM)
// The LLM policy's counts for metrics.json (its latencies go under "timing").
inline nlohmann::json llm_json(const llm::LlmStats& s, const llm::OpenAiOptions& server) {
  nlohmann::json fallbacks;
  for (std::size_t i = 0; i < llm::llm_failure_count; ++i) {
    fallbacks[std::string(llm::failure_name(static_cast<llm::LlmFailure>(i)))] = s.fallbacks[i];
  }
  return {{"url", server.base_url},
          {"model", server.model},
          {"decisions", s.decisions},
          {"by_model", s.by_model},
          {"fallbacks", fallbacks},
          {"fallback_total", s.fallback_total()},
          {"requests", s.requests},
          {"cache_hits", s.cache_hits},
          {"agree_with_bayes", s.agree_with_bayes},
          {"prompt_tokens", s.prompt_tokens},
          {"completion_tokens", s.completion_tokens}};
}
#endif

// Simulated time, vehicles running and arrived, and the time left: a bar redrawn in place on a
// terminal, otherwise one line at every 10 %. Progress is the larger of the share of the time
// window and the share of the vehicles that arrived among those arrived or still expected (SUMO's
// count of running and pending ones; a run to the last arrival has no useful end time).
class Progress {
 public:
  Progress(double begin, double end, bool terminal)
      : begin_(begin), end_(end), terminal_(terminal), started_(std::chrono::steady_clock::now()) {}
  void show(double now, std::size_t running, std::size_t arrived, std::size_t expected);
  void done() const {
    if (terminal_) std::fputc('\n', stderr);
  }

 private:
  double begin_, end_;
  bool terminal_;
  std::chrono::steady_clock::time_point started_;
  int next_tenth_ = 1;
  double last_draw_ = -1;
};

inline void Progress::show(double now, std::size_t running, std::size_t arrived,
                           std::size_t expected) {
  const double by_time = (now - begin_) / std::max(1.0, end_ - begin_);
  const double by_arrivals =
      static_cast<double>(arrived) / std::max<double>(1.0, static_cast<double>(arrived + expected));
  const double share = std::clamp(std::max(by_time, by_arrivals), 0.0, 1.0);
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  const double eta = share > 0 ? elapsed * (1 - share) / share : 0;
  if (terminal_) {
    if (now - last_draw_ < 10 && share < 1) return;
    last_draw_ = now;
    const int filled = static_cast<int>(share * 30);
    std::fprintf(stderr, "\r[%-30.*s] %6.0f s  running %5zu  arrived %6zu  ETA %4.0f s", filled,
                 "##############################", now, running, arrived, eta);
    return;
  }
  if (share * 10 + 1e-9 < next_tenth_) return;
  std::fprintf(stderr, "dynroute-sumo: %3d %% (%.0f s), running %zu, arrived %zu, ETA %.0f s\n",
               next_tenth_ * 10, now, running, arrived, eta);
  while (share * 10 + 1e-9 >= next_tenth_) ++next_tenth_;
}

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The vehicles that departed in the last step and that the rule takes, recorded in the result.
template <class Api>
std::vector<std::string> take_control(const SumoSimulator<Api>& sim, const DriveOptions& o,
                                      DriveResult& result) {
  std::vector<std::string> taken;
  for (const std::string& name : sim.departed()) {
    result.departures[name] = sim.time();
    if (o.control.takes(sim, name)) taken.push_back(name);
  }
  result.controlled.insert(result.controlled.end(), taken.begin(), taken.end());
  return taken;
}

// One SUMO step, then for the vehicles taken under control SUMO's rerouting device with the
// period (the sumo-rerouting mode; a trip has the device already) or the navigator's update (the
// navigator's modes), timed.
template <class Api, class Nav>
void step_once(SumoSimulator<Api>& sim, Nav* nav, const DriveOptions& o, DriveResult& result) {
  const auto step_start = std::chrono::steady_clock::now();
  sim.step();
  result.step_s += seconds_since(step_start);
  const std::vector<std::string> taken = take_control(sim, o, result);
  for (const std::string& name : sim.vanished()) ++result.teleports[name];  // (starting one)
  if (o.rerouting_period > 0) {
    for (const std::string& name : taken) {
      sim.set_parameter(name, "has.rerouting.device", "true");
      sim.set_parameter(name, "device.rerouting.period", std::to_string(o.rerouting_period));
    }
  }
  if (nav != nullptr) {
    const auto start = std::chrono::steady_clock::now();
    driver_kit::control_and_update(*nav, taken, [](const std::string&) { return true; });
    const double us = 1e6 * seconds_since(start);
    result.navigator_s += us / 1e6;
    result.update_us.push_back(us);
  }
}

// Closes a sampling window: memory now, and the latency of the window's decisions.
template <class Api>
void sample(const SumoSimulator<Api>& sim, DriveResult& result, std::size_t& window_start) {
  const auto [rss, peak] = resident_mib();
  const std::vector<double> window(
      result.latency_us.begin() + static_cast<std::ptrdiff_t>(window_start),
      result.latency_us.end());
  result.samples.push_back({{"time_s", sim.time()},
                            {"running", sim.running()},
                            {"rss_mib", rss},
                            {"peak_rss_mib", peak},
                            {"decisions", window.size()},
                            {"latency_us", driver_kit::percentiles(window)}});
  window_start = result.latency_us.size();
}

template <class Api, class Policy>
void navigate_run(const road::RoadNetwork& net, const road::TurnGraph& tg, SumoSimulator<Api>& sim,
                  Policy* policy, const DriveOptions& o, DriveResult& result, bool terminal) {
  using Nav = navigate::Navigator<SumoSimulator<Api>, Policy>;
  std::optional<Nav> nav;
  // Streamed, not kept: a long run's decisions would otherwise grow the driver's memory.
  std::ofstream decisions(o.decisions_path);
  if (!decisions) throw dynroute::Error("cannot write " + o.decisions_path);
  if (policy != nullptr) {
    nav.emplace(net, tg, sim, *policy, o.navigator, [&](const navigate::DecisionRecord& r) {
      const auto start = std::chrono::steady_clock::now();
      result.latency_us.push_back(r.latency_us);
      decisions << driver_kit::decision_json(r).dump() << "\n";
      if (o.export_sft) result.sft.add(r);
      result.record_s += seconds_since(start);
    });
  }
  // What the navigator counted stays in the result also when SUMO fails mid-run.
  const auto record = [&] {
    if (!nav) return;
    result.stats = nav->stats();
    result.errors = nav->errors();
    result.observe_s = sim.observe_seconds();
  };
  Progress progress(sim.time(), o.end, terminal);
  double next_sample = sim.time() + o.sample_period;
  std::size_t window_start = 0;  // the first decision latency of the current window
  try {
    while (!sim.finished() && sim.time() < o.end) {
      step_once(sim, nav ? &*nav : nullptr, o, result);
      progress.show(sim.time(), sim.running(), sim.arrived_total(), sim.expected());
      if (sim.time() + 1e-9 >= next_sample) {
        sample(sim, result, window_start);
        next_sample += o.sample_period;
      }
    }
  } catch (...) {
    progress.done();
    record();
    throw;
  }
  progress.done();
  record();
}

#if defined(DYNROUTE_SUMO_LLM)
// The navigator with a language model's policy; its counts are kept also when SUMO fails mid-run.
template <class Api>
void llm_run(const road::RoadNetwork& net, const road::TurnGraph& tg, SumoSimulator<Api>& sim,
             const DriveOptions& o, DriveResult& result, bool terminal) {
  llm::OpenAiBackend backend(o.llm_server);
  llm::LlmPolicy<llm::OpenAiBackend> model(backend, decision::RuleBasedPolicy{}, o.llm);
  const auto record = [&] {
    const llm::LlmStats stats = model.stats();
    result.llm = llm_json(stats, o.llm_server);
    result.llm_latency_ms = stats.latency_ms;
  };
  try {
    navigate_run(net, tg, sim, &model, o, result, terminal);
  } catch (...) {
    record();
    throw;
  }
  record();
}
#endif

// The vehicles SUMO has not inserted yet, and which of them the rule would take.
template <class Api>
void note_pending(const SumoSimulator<Api>& sim, const DriveOptions& o, DriveResult& result) {
  try {
    for (const std::string& name : sim.pending()) {
      result.pending.push_back(name);
      if (o.control.takes(sim, name)) result.pending_controlled.insert(name);
    }
  } catch (const std::exception&) {
    return;  // SUMO is gone: nothing to ask
  }
}

// Runs SUMO to the end (or o.end) with the navigator for the controlled vehicles. A SUMO error
// mid-run ends the run with complete = false and the reason; what was gathered stays.
template <class Api>
DriveResult drive(const road::RoadNetwork& net, const road::TurnGraph& tg, const DriveOptions& o,
                  bool terminal) {
  DriveResult result;
  const auto started = std::chrono::steady_clock::now();
  // Without a navigator (static, sumo-rerouting) nothing reads the edges: their cost would
  // inflate the baseline the controller's overhead is measured against.
  SumoSimulator<Api> sim(net, tg, o.navigator.interval, navigated(o.policy));
  try {
    sim.start(o.sumo_command);
  } catch (const std::exception& e) {  // libtraci's socket errors say nothing about SUMO
    throw dynroute::Error(std::string("SUMO did not start: ") + e.what());
  }
  result.sumo_version = sim.version();
  try {
    const auto run_with = [&](auto& policy) {
      navigate_run(net, tg, sim, &policy, o, result, terminal);
    };
    if (driver_kit::with_library_policy(o.policy, run_with)) {
#if defined(DYNROUTE_SUMO_LLM)
    } else if (o.policy == "llm") {
      llm_run(net, tg, sim, o, result, terminal);
#endif
    } else {
      navigate_run<Api, decision::ArgminPolicy>(net, tg, sim, nullptr, o, result, terminal);
    }
  } catch (const dynroute::Error& e) {
    result.complete = false;
    result.failure = std::string("dynroute: ") + e.what();
  } catch (const typename Api::Error& e) {
    result.complete = false;
    result.failure = std::string("SUMO: ") + e.what();
  } catch (const typename Api::Fatal& e) {
    result.complete = false;
    result.failure = std::string("SUMO: ") + e.what();
  } catch (const std::exception& e) {  // (e.g. the connection to a SUMO server)
    result.complete = false;
    result.failure = std::string("SUMO or the connection to it: ") + e.what();
  }
  result.end_time = sim.time();
  note_pending(sim, o, result);
  result.refused_routes = sim.refused_routes();
  try {
    sim.close();  // writes SUMO's outputs
  } catch (const std::exception& e) {
    if (result.complete) result.failure = std::string("SUMO, closing: ") + e.what();
    result.complete = false;
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace sumo_driver
