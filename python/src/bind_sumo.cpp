// dynroute._dynroute.SumoRun: a dynroute-sumo run whose loop is the user's own TraCI loop (the
// Python class dynroute.sumo.Navigator wraps it). Options, scenario, adapter, driver and report are
// dynroute-sumo's own (examples/sumo); only the Api differs (traci_api.hpp).
#include <pybind11/stl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dynroute_git_commit.h"
#include "graph.hpp"
#include "python_policy.hpp"
#include "sumo/run.hpp"
#include "traci_api.hpp"

namespace dynroute::python {
namespace {

using traci_api::Api;

// dynroute-sumo's run options from an argument list, checked as the tool checks them; a bad one
// is an InvalidArgument with CLI11's message.
sumo_driver::Options parse_options(const std::vector<std::string>& args) {
  CLI::App app{"dynroute.sumo.Navigator"};
  sumo_driver::Options o;
  sumo_driver::add_run_options(app, o);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parses from the back
  try {
    app.parse(reversed);
    sumo_driver::check_run_options(o);
  } catch (const CLI::CallForHelp&) {
    throw InvalidArgument(
        "dynroute.sumo.Navigator: help is no option here; the options are "
        "dynroute-sumo's (dynroute-sumo --help lists them), as keywords");
  } catch (const CLI::Error& e) {
    throw InvalidArgument("dynroute.sumo.Navigator: " + std::string(e.what()));
  }
  if (o.traci) throw InvalidArgument("dynroute.sumo.Navigator: traci: pass the module instead");
  if (o.threads != 1) {
    throw InvalidArgument("dynroute.sumo.Navigator: threads " + std::to_string(o.threads) +
                          ": the navigator calls the TraCI module, so it runs on one thread");
  }
  return o;
}

// The navigator with a Python policy; its counts go into metrics.json ("python_policy").
class PythonStepper : public sumo_driver::Stepper {
 public:
  PythonStepper(const sumo_driver::PreparedRun& p, sumo_driver::SumoSimulator<Api>& sim,
                sumo_driver::DriveResult& result, py::object callable, std::string name)
      : result_(result), inner_(p.net, p.tg, sim, true, p.drive, result, callable, name) {}
  void step() override { inner_.step(); }
  std::span<const navigate::DecisionOutcome> resolved() const override { return inner_.resolved(); }
  void record() override {
    inner_.record();
    result_.python_policy = stats_json(inner_.policy());
  }

 private:
  sumo_driver::DriveResult& result_;
  sumo_driver::NavigatedStepper<Api, PythonPolicy> inner_;
};

// One call into a run at a time: a policy (or another thread, while the policy runs Python
// code) that calls step(), close() or finished from inside the run's own step gets an error, not
// a navigator torn down under its own update.
class Busy {
 public:
  Busy(bool& flag, const char* what) : flag_(flag) {
    if (flag_) {
      throw InvalidArgument(std::string("Navigator.") + what +
                            ": the run is inside its own step (called from a policy, or from "
                            "another thread while the step runs)");
    }
    flag_ = true;
  }
  ~Busy() { flag_ = false; }
  Busy(const Busy&) = delete;
  Busy& operator=(const Busy&) = delete;

 private:
  bool& flag_;
};

class SumoRun {
 public:
  // policy: None (the policy --policy names), or a callable deciding as a PythonPolicy.
  SumoRun(py::object module, const std::vector<std::string>& args, const std::string& module_name,
          py::object policy, const std::string& policy_name)
      : module_(traci_api::load_module(std::move(module))),
        module_name_(module_name),
        policy_(std::move(policy)),
        policy_name_(policy_name) {
    sumo_driver::Options o = parse_options(args);
    if (!policy_.is_none()) {
      if (!PyCallable_Check(policy_.ptr())) {
        throw InvalidArgument("dynroute.sumo.Navigator: policy: expected a name or a callable");
      }
      o.policy = "python:" + policy_name_;
    }
    o.command = "dynroute.sumo.Navigator(" + module_name;
    for (const std::string& a : args) o.command += " " + a;
    o.command += ")";
    prepared_ = sumo_driver::prepare_run(o);
    session_.emplace(prepared_->net, prepared_->tg, prepared_->drive, isatty(fileno(stderr)) != 0);
  }

  // SUMO's command line without "sumo": the scenario, its outputs, seed and time window.
  std::vector<std::string> sumo_args() const {
    const auto& cmd = prepared_->drive.sumo_command;
    return {cmd.begin() + 1, cmd.end()};
  }

  bool finished() {
    if (closed_) return true;
    const Busy busy(busy_, "finished");
    traci_api::Bind bound(module_);
    begin();
    return !session_->running();
  }

  // The decisions' outcomes resolved in this step, as outcomes.jsonl's lines (dicts).
  py::list step() {
    if (closed_) throw InvalidArgument("SumoRun.step: the run is closed");
    const Busy busy(busy_, "step");
    traci_api::Bind bound(module_);
    begin();
    session_->advance();
    return resolved();
  }

  // Ends the run (after the user closed SUMO, which writes tripinfo.xml) and writes metrics.json;
  // the tool's exit status: 0, or 3 if the run stopped early.
  int close() {
    if (closed_) throw InvalidArgument("SumoRun.close: the run is closed already");
    if (!started_) {
      throw InvalidArgument("SumoRun.close: the run never started (start SUMO, then step it)");
    }
    const Busy busy(busy_, "close");
    traci_api::Bind bound(module_);
    closed_ = true;
    const sumo_driver::DriveResult r = session_->finish();
    failure_ = r.failure;
    return sumo_driver::report_run(*prepared_, {DYNROUTE_GIT_COMMIT, "python:" + module_name_}, r);
  }

  const std::string& out() const { return prepared_->options.out; }
  const std::string& failure() const { return failure_; }

 private:
  py::list resolved() const {
    nlohmann::json lines = nlohmann::json::array();
    for (const navigate::DecisionOutcome& o : session_->resolved()) {
      lines.push_back(sumo_driver::outcome_json(prepared_->net, prepared_->tg, o));
    }
    if (lines.empty()) return py::list();
    return py::list(py::module_::import("json").attr("loads")(lines.dump()));
  }

  // The session starts at the first call after the user started SUMO.
  void begin() {
    if (started_) return;
    sumo_driver::DriveSession<Api>::StepperFactory make;
    if (!policy_.is_none()) {
      make = [this](sumo_driver::SumoSimulator<Api>& sim, sumo_driver::DriveResult& result) {
        return std::make_unique<PythonStepper>(*prepared_, sim, result, policy_, policy_name_);
      };
    }
    try {
      session_->start(make);
    } catch (const py::error_already_set&) {
      throw;  // the module's own Python errors (KeyboardInterrupt, a bug) pass through
    } catch (const std::exception& e) {
      throw Error(std::string(e.what()) +
                  " (start SUMO first: traci.start(['sumo'] + nav.sumo_args()))");
    }
    started_ = true;
  }

  traci_api::Module module_;
  std::string module_name_;
  py::object policy_;
  std::string policy_name_;
  std::unique_ptr<sumo_driver::PreparedRun> prepared_;
  std::optional<sumo_driver::DriveSession<Api>> session_;
  std::string failure_;
  bool started_ = false, closed_ = false, busy_ = false;
};

}  // namespace

void bind_sumo(py::module_& m) {
  py::class_<SumoRun>(m, "SumoRun", R"doc(
The engine of dynroute.sumo.Navigator: a dynroute-sumo run (its options as an argument list, e.g.
["--sumocfg", "grid.sumocfg", "--policy", "bayes"]) stepped by the user's TraCI loop through
`module` (traci, or libsumo's Python module). Use dynroute.sumo.Navigator.

>>> dynroute.SumoRun(object(), ["--policy", "bayes"], "traci", None, "")
Traceback (most recent call last):
dynroute.InvalidArgument: the TraCI module has no simulation: pass the traci module or libsumo's Python module
)doc")
      .def(py::init<py::object, const std::vector<std::string>&, const std::string&, py::object,
                    const std::string&>(),
           py::arg("module"), py::arg("args"), py::arg("module_name"),
           py::arg("policy") = py::none(), py::arg("policy_name") = "")
      .def("sumo_args", &SumoRun::sumo_args,
           "SUMO's options for this run (start SUMO with 'sumo' and these).")
      .def_property_readonly("finished", &SumoRun::finished,
                             "Whether the run is over: SUMO expects no more vehicles, the end "
                             "time is reached, or it failed.")
      .def("step", &SumoRun::step,
           "Call after each simulationStep(): the navigator's step. Returns the decisions' "
           "outcomes resolved in it, as dicts (the lines of outcomes.jsonl).")
      .def("close", &SumoRun::close,
           "After closing SUMO: reads its outputs, prints the table, writes metrics.json; the "
           "exit status dynroute-sumo would give (0, or 3 if the run stopped early).")
      .def_property_readonly("out", &SumoRun::out, "The output folder.")
      .def_property_readonly("failure", &SumoRun::failure,
                             "Why the run stopped early (after close), or ''.");
}

}  // namespace dynroute::python
