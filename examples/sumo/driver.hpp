// One SUMO run with the navigator deciding for the controlled vehicles: the loop, its progress
// display and what it measures. A template over the SUMO API (libsumo or libtraci, see
// sumo_simulator.hpp); backend_libsumo.cpp and backend_libtraci.cpp instantiate it.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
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
#include "dynroute/navigate/decision_outcomes.hpp"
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
  std::string outcomes_path;   // outcomes.jsonl: one line per decision, written as it resolves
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
  navigate::OutcomeSummary outcomes;  // what became of the decisions (DecisionOutcomes)
  std::vector<double> latency_us;     // per decision, its own time (DecisionRecord::latency_us)
  std::vector<double> update_us;      // per step: the navigator's update, decisions included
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
  nlohmann::json llm;            // policy "llm": what the model decided and why it did not
  nlohmann::json python_policy;  // a Python policy (the Python binding): the same counts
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

// One decision's outcome as a line of outcomes.jsonl, its target by SUMO's edge id.
inline nlohmann::json outcome_json(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                   const navigate::DecisionOutcome& outcome) {
  return driver_kit::outcome_json(outcome, tg.sumo_id(net, outcome.target));
}

// The loop body of one run, stepped from outside: a SUMO step, the control rule, the navigator's
// update (for a navigated policy) and what they measure. The policy and the navigator live here.
class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual void step() = 0;
  // Copies the navigator's counts into the result (also after a failure mid-run); the decisions
  // still watched resolve as unfinished.
  virtual void record() = 0;
  // The decisions' outcomes resolved in the last step (none without a navigator).
  virtual std::span<const navigate::DecisionOutcome> resolved() const { return {}; }
};

template <class Api, class Policy>
class NavigatedStepper : public Stepper {
 public:
  // navigating = false: SUMO's own modes (static, sumo-rerouting), no navigator. The policy is
  // made in place from policy_args (the language model's cannot move).
  template <class... PolicyArgs>
  NavigatedStepper(const road::RoadNetwork& net, const road::TurnGraph& tg, SumoSimulator<Api>& sim,
                   bool navigating, const DriveOptions& o, DriveResult& result,
                   PolicyArgs&&... policy_args)
      : sim_(sim),
        tg_(tg),
        net_(net),
        policy_(std::forward<PolicyArgs>(policy_args)...),
        o_(o),
        result_(result) {
    // Streamed, not kept: a long run's decisions would otherwise grow the driver's memory.
    decisions_ = open_output(o.decisions_path);
    if (!navigating) return;
    outcomes_file_ = open_output(o.outcomes_path);
    nav_.emplace(net, tg, sim, policy_, o.navigator,
                 [this](const navigate::DecisionRecord& r) { keep(r); });
    sim.on_vehicle_edges([this](const std::string& vehicle, NodeId edge) {
      outcomes_.seen(vehicle, edge, sim_.time());
    });
  }
  ~NavigatedStepper() override { sim_.on_vehicle_edges({}); }  // the listener points here
  NavigatedStepper(const NavigatedStepper&) = delete;
  NavigatedStepper& operator=(const NavigatedStepper&) = delete;
  void step() override {
    step_once(sim_, nav_ ? &*nav_ : nullptr, o_, result_);
    if (!nav_) return;
    for (const std::string& name : sim_.arrived()) outcomes_.arrived(name, sim_.time());
    for (const std::string& name : sim_.vanished()) outcomes_.vanished(name, sim_.time());
    outcomes_.end_step(sim_.time());  // (the adapter's listener names every vehicle SUMO runs)
    write_resolved();
  }
  void record() override {
    if (!nav_) return;
    result_.stats = nav_->stats();
    result_.errors = nav_->errors();
    result_.observe_s = sim_.observe_seconds();
    outcomes_.finish(sim_.time());
    write_resolved();
    result_.outcomes = outcomes_.summary();
  }
  std::span<const navigate::DecisionOutcome> resolved() const override { return resolved_; }
  Policy& policy() { return policy_; }

 private:
  static std::ofstream open_output(const std::string& path) {
    std::ofstream out(path);
    if (!out) throw dynroute::Error("cannot write " + path);
    return out;
  }
  void keep(const navigate::DecisionRecord& r) {
    const auto start = std::chrono::steady_clock::now();
    result_.latency_us.push_back(r.latency_us);
    decisions_ << driver_kit::decision_json(r).dump() << "\n";
    if (o_.export_sft) result_.sft.add(r);
    outcomes_.expect(r);
    result_.record_s += seconds_since(start);
  }
  // The outcomes resolved since the last call, kept for resolved() and written to outcomes.jsonl.
  void write_resolved() {
    resolved_ = outcomes_.take();
    for (const navigate::DecisionOutcome& outcome : resolved_) {
      outcomes_file_ << outcome_json(net_, tg_, outcome).dump() << "\n";
    }
  }

  SumoSimulator<Api>& sim_;
  const road::TurnGraph& tg_;
  const road::RoadNetwork& net_;
  Policy policy_;
  const DriveOptions& o_;
  DriveResult& result_;
  std::ofstream decisions_;
  navigate::DecisionOutcomes outcomes_;
  std::ofstream outcomes_file_;
  std::vector<navigate::DecisionOutcome> resolved_;  // in the last step
  std::optional<navigate::Navigator<SumoSimulator<Api>, Policy>> nav_;
};

#if defined(DYNROUTE_SUMO_LLM)
// The navigator with a language model's policy (and the rule-based one to fall back on); its
// counts go into the result also when SUMO fails mid-run.
template <class Api>
class LlmStepper : public Stepper {
  using Model = llm::LlmPolicy<llm::OpenAiBackend>;

 public:
  LlmStepper(const road::RoadNetwork& net, const road::TurnGraph& tg, SumoSimulator<Api>& sim,
             const DriveOptions& o, DriveResult& result)
      : backend_(o.llm_server),
        o_(o),
        result_(result),
        inner_(net, tg, sim, true, o, result, backend_, decision::RuleBasedPolicy{}, o.llm) {}
  void step() override { inner_.step(); }
  std::span<const navigate::DecisionOutcome> resolved() const override { return inner_.resolved(); }
  void record() override {
    inner_.record();
    const llm::LlmStats stats = inner_.policy().stats();
    result_.llm = llm_json(stats, o_.llm_server);
    result_.llm_latency_ms = stats.latency_ms;
  }

 private:
  llm::OpenAiBackend backend_;
  const DriveOptions& o_;
  DriveResult& result_;
  NavigatedStepper<Api, Model> inner_;
};
#endif

// The stepper of the policy o.policy names.
template <class Api>
std::unique_ptr<Stepper> make_stepper(const road::RoadNetwork& net, const road::TurnGraph& tg,
                                      SumoSimulator<Api>& sim, const DriveOptions& o,
                                      DriveResult& result) {
  std::unique_ptr<Stepper> out;
  const auto with = [&](auto& policy) {
    using Policy = std::decay_t<decltype(policy)>;
    out = std::make_unique<NavigatedStepper<Api, Policy>>(net, tg, sim, true, o, result, policy);
  };
  if (driver_kit::with_library_policy(o.policy, with)) return out;
#if defined(DYNROUTE_SUMO_LLM)
  if (o.policy == "llm") return std::make_unique<LlmStepper<Api>>(net, tg, sim, o, result);
#endif
  return std::make_unique<NavigatedStepper<Api, decision::ArgminPolicy>>(net, tg, sim, false, o,
                                                                         result);
}

// An Api may name exceptions that must pass through a run untouched (the Python binding's
// KeyboardInterrupt and other Python errors): Api::Passthrough. None for libsumo and libtraci.
template <class Api>
struct PassthroughOf {
  struct None : std::exception {};
  using type = None;
};
template <class Api>
requires requires { typename Api::Passthrough; }
struct PassthroughOf<Api> {
  using type = typename Api::Passthrough;
};

// One run, stepped from outside: start(), then advance() while running(), then finish(). drive()
// does exactly that; the Python binding lets its user's TraCI loop do the stepping. A SUMO or
// dynroute error mid-run ends the run with complete = false and the reason; what was gathered
// stays.
template <class Api>
class DriveSession {
 public:
  DriveSession(const road::RoadNetwork& net, const road::TurnGraph& tg, const DriveOptions& o,
               bool terminal)
      : net_(net),
        tg_(tg),
        o_(o),
        terminal_(terminal),
        started_at_(std::chrono::steady_clock::now()),
        // Without a navigator (static, sumo-rerouting) nothing reads the edges: their cost would
        // inflate the baseline the controller's overhead is measured against.
        sim_(net, tg, o.navigator.interval, navigated(o.policy)) {}

  // Makes the stepper of a policy the driver does not know by name (the Python binding's).
  using StepperFactory = std::function<std::unique_ptr<Stepper>(SumoSimulator<Api>&, DriveResult&)>;
  // Starts SUMO (throws dynroute::Error if it does not start) and the policy's stepper
  // (make_stepper's, or make's if given).
  void start(const StepperFactory& make = {});
  // Whether another step is due: SUMO expects vehicles, the end is not reached, nothing failed.
  bool running() const { return !failed_ && !sim_.finished() && sim_.time() < o_.end; }
  // One step of the loop (SUMO's step, then the control rule and the navigator).
  void advance();
  // Ends the run: the pending vehicles (unless noted when the run ran out), SUMO closed.
  DriveResult finish();
  SumoSimulator<Api>& simulator() { return sim_; }
  // The decisions' outcomes resolved in the last advance() (Stepper::resolved); none if it did
  // not step (the run had ended).
  std::span<const navigate::DecisionOutcome> resolved() const {
    return stepper_ && stepped_ ? stepper_->resolved()
                                : std::span<const navigate::DecisionOutcome>{};
  }

 private:
  template <class Body>
  void guarded(const Body& body);
  // Ends the progress display and copies the navigator's counts into the result (on failure and
  // at the end alike).
  void stop_progress() {
    if (progress_) progress_->done();
    progress_.reset();
    if (stepper_) stepper_->record();
  }

  const road::RoadNetwork& net_;
  const road::TurnGraph& tg_;
  const DriveOptions& o_;
  bool terminal_;
  std::chrono::steady_clock::time_point started_at_;
  SumoSimulator<Api> sim_;
  DriveResult result_;
  std::unique_ptr<Stepper> stepper_;
  std::optional<Progress> progress_;
  double next_sample_ = 0;
  std::size_t window_start_ = 0;  // the first decision latency of the current window
  bool failed_ = false, pending_noted_ = false;
  bool stepped_ = false;  // the last advance() stepped
};

template <class Api>
void DriveSession<Api>::start(const StepperFactory& make) {
  try {
    sim_.start(o_.sumo_command);
  } catch (const typename PassthroughOf<Api>::type&) {
    throw;
  } catch (const std::exception& e) {  // libtraci's socket errors say nothing about SUMO
    throw dynroute::Error(std::string("SUMO did not start: ") + e.what());
  }
  result_.sumo_version = sim_.version();
  guarded(
      [&] { stepper_ = make ? make(sim_, result_) : make_stepper(net_, tg_, sim_, o_, result_); });
  progress_.emplace(sim_.time(), o_.end, terminal_);
  next_sample_ = sim_.time() + o_.sample_period;
}

// Runs body; a SUMO or dynroute error ends the run (failed_, result_.failure), keeping what the
// navigator counted.
template <class Api>
template <class Body>
void DriveSession<Api>::guarded(const Body& body) {
  const auto fail = [&](const std::string& why) {
    stop_progress();
    failed_ = true;
    result_.complete = false;
    result_.failure = why;
  };
  try {
    body();
  } catch (const typename PassthroughOf<Api>::type& e) {
    fail(std::string("interrupted: ") + e.what());  // the run ends: a later step does nothing
    throw;
  } catch (const dynroute::Error& e) {
    fail(std::string("dynroute: ") + e.what());
  } catch (const typename Api::Error& e) {
    fail(std::string("SUMO: ") + e.what());
  } catch (const typename Api::Fatal& e) {
    fail(std::string("SUMO: ") + e.what());
  } catch (const std::exception& e) {  // (e.g. the connection to a SUMO server)
    fail(std::string("SUMO or the connection to it: ") + e.what());
  }
}

template <class Api>
void DriveSession<Api>::advance() {
  stepped_ = !failed_;
  if (failed_) return;
  guarded([&] {
    stepper_->step();
    progress_->show(sim_.time(), sim_.running(), sim_.arrived_total(), sim_.expected());
    if (sim_.time() + 1e-9 >= next_sample_) {
      sample(sim_, result_, window_start_);
      next_sample_ += o_.sample_period;
    }
    if (!running() && !failed_) {  // the last step: SUMO still knows who waits to be inserted
      note_pending(sim_, o_, result_);
      pending_noted_ = true;
    }
  });
}

template <class Api>
DriveResult DriveSession<Api>::finish() {
  stop_progress();
  stepper_.reset();  // the navigator and decisions.jsonl, written out and closed
  result_.end_time = sim_.time();
  if (!pending_noted_) note_pending(sim_, o_, result_);
  result_.refused_routes = sim_.refused_routes();
  try {
    sim_.close();  // writes SUMO's outputs
  } catch (const std::exception& e) {
    if (result_.complete) result_.failure = std::string("SUMO, closing: ") + e.what();
    result_.complete = false;
  }
  result_.wall_s = seconds_since(started_at_);
  return std::move(result_);
}

// Runs SUMO to the end (or o.end) with the navigator for the controlled vehicles.
template <class Api>
DriveResult drive(const road::RoadNetwork& net, const road::TurnGraph& tg, const DriveOptions& o,
                  bool terminal) {
  DriveSession<Api> session(net, tg, o, terminal);
  session.start();
  while (session.running()) session.advance();
  return session.finish();
}

}  // namespace sumo_driver
