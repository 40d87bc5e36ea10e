// The user's TraCI-shaped Python module (traci, or libsumo's own Python module) as the Api of the
// SUMO adapter (examples/sumo/sumo_simulator.hpp): the same adapter, observation rules and loop as
// dynroute-sumo, calling the user's module for every SUMO query. Bookworm's Python libsumo embeds
// its own SUMO, so the binding must never call a second libsumo: only the module it is given.
//
// Contract
//   Bind bound(module) makes `module` the target of every call on this thread until `bound` ends
//   (the GIL is held throughout; a navigator in another thread binds its own). start, step and
//   close are no-ops: the user's loop starts SUMO, steps it and closes it. The module's
//   TraCIException becomes Api::Error and its FatalTraCIError Api::Fatal (the adapter's and the
//   driver's catch clauses); any other Python exception (KeyboardInterrupt, a bug in a callback)
//   passes through the run as py::error_already_set (Api::Passthrough). A module lacking one of the
//   functions gives an InvalidArgument naming it, when it is bound.
#pragma once

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "dynroute/core/error.hpp"

namespace dynroute::python::traci_api {

namespace py = pybind11;

// Every function the adapter calls, as (domain, name).
// clang-format off
#define DYNROUTE_TRACI_FUNCTIONS(X) \
  X(simulation, getTime) \
  X(simulation, getDeltaT) \
  X(simulation, getDepartedIDList) \
  X(simulation, getArrivedIDList) \
  X(simulation, getStartingTeleportIDList) \
  X(simulation, getMinExpectedNumber) \
  X(simulation, getPendingVehicles) \
  X(vehicle, getIDList) \
  X(vehicle, getRoadID) \
  X(vehicle, getLaneID) \
  X(vehicle, getLanePosition) \
  X(vehicle, getRoute) \
  X(vehicle, getRouteID) \
  X(vehicle, getRouteIndex) \
  X(vehicle, getStops) \
  X(vehicle, getVehicleClass) \
  X(vehicle, setParameter) \
  X(vehicle, setRoute) \
  X(edge, getLastStepMeanSpeed) \
  X(edge, getLastStepVehicleNumber) \
  X(lane, getLastStepHaltingNumber) \
  X(lane, getLength) \
  X(trafficlight, getNextSwitch) \
  X(trafficlight, getRedYellowGreenState)
// clang-format on

enum class Fn {
#define DYNROUTE_TRACI_ENUM(domain, name) domain##_##name,
  DYNROUTE_TRACI_FUNCTIONS(DYNROUTE_TRACI_ENUM)
#undef DYNROUTE_TRACI_ENUM
      count
};

// The bound module's functions, looked up once, and its two exception types.
struct Module {
  py::object module;
  std::array<py::object, static_cast<std::size_t>(Fn::count)> functions;
  py::object traci_exception, fatal_error;
};

// Per thread: two navigators in two threads (the GIL switches between them whenever Python code
// runs) each call their own module.
inline Module*& bound_module() {
  thread_local Module* current = nullptr;
  return current;
}

// A TraCIException of the user's module.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// A FatalTraCIError of the user's module (SUMO gone, connection closed).
class Fatal : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline py::object attribute(const py::object& from, const char* name, const std::string& path) {
  if (!py::hasattr(from, name)) {
    throw InvalidArgument("the TraCI module has no " + path +
                          ": pass the traci module or libsumo's Python module");
  }
  return from.attr(name);
}

// The module's functions and exceptions, looked up (InvalidArgument naming a missing one).
inline Module load_module(py::object module) {
  Module m;
  std::size_t i = 0;
#define DYNROUTE_TRACI_LOOKUP(domain, name) \
  m.functions[i++] = attribute(attribute(module, #domain, #domain), #name, #domain "." #name);
  DYNROUTE_TRACI_FUNCTIONS(DYNROUTE_TRACI_LOOKUP)
#undef DYNROUTE_TRACI_LOOKUP
  m.traci_exception = attribute(module, "TraCIException", "TraCIException");
  m.fatal_error = attribute(module, "FatalTraCIError", "FatalTraCIError");
  m.module = std::move(module);
  return m;
}

// Makes a module the target of the Api's calls for its lifetime.
class Bind {
 public:
  explicit Bind(Module& m) : previous_(bound_module()) { bound_module() = &m; }
  ~Bind() { bound_module() = previous_; }
  Bind(const Bind&) = delete;
  Bind& operator=(const Bind&) = delete;

 private:
  Module* previous_;
};

// Calls fn, a function of the bound module m, and converts its result to R; the module's TraCI
// exceptions become Error and Fatal.
template <class R, class... Args>
R invoke(const Module& m, const py::object& fn, Args&&... args) {
  py::object result;
  try {
    result = fn(std::forward<Args>(args)...);
  } catch (py::error_already_set& e) {
    // The exception's own message, without the traceback what() appends.
    if (e.matches(m.fatal_error)) throw Fatal(py::str(e.value()).cast<std::string>());
    if (e.matches(m.traci_exception)) throw Error(py::str(e.value()).cast<std::string>());
    throw;
  }
  if constexpr (!std::is_void_v<R>) return result.cast<R>();
}

inline const Module& bound() {
  const Module* m = bound_module();
  if (m == nullptr) throw Fatal("no TraCI module is bound (a navigator call outside its run)");
  return *m;
}

// Calls a function of the bound module's table.
template <class R, class... Args>
R call(Fn f, Args&&... args) {
  const Module& m = bound();
  return invoke<R>(m, m.functions[static_cast<std::size_t>(f)], std::forward<Args>(args)...);
}

struct Api {
  struct Simulation {
    static void start(const std::vector<std::string>&) {}  // the user's loop started SUMO
    static void step() {}                                  // and steps it,
    static void close() {}                                 // and closes it
    static double getTime() { return call<double>(Fn::simulation_getTime); }
    static double getDeltaT() { return call<double>(Fn::simulation_getDeltaT); }
    static std::vector<std::string> getDepartedIDList() {
      return call<std::vector<std::string>>(Fn::simulation_getDepartedIDList);
    }
    static std::vector<std::string> getArrivedIDList() {
      return call<std::vector<std::string>>(Fn::simulation_getArrivedIDList);
    }
    static std::vector<std::string> getStartingTeleportIDList() {
      return call<std::vector<std::string>>(Fn::simulation_getStartingTeleportIDList);
    }
    static int getMinExpectedNumber() { return call<int>(Fn::simulation_getMinExpectedNumber); }
    static std::vector<std::string> getPendingVehicles() {
      return call<std::vector<std::string>>(Fn::simulation_getPendingVehicles);
    }
    static std::pair<int, std::string> getVersion() {
      const Module& m = bound();
      return invoke<std::pair<int, std::string>>(m, m.module.attr("getVersion"));
    }
  };
  struct Vehicle {
    static std::vector<std::string> getIDList() {
      return call<std::vector<std::string>>(Fn::vehicle_getIDList);
    }
    static std::string getRoadID(const std::string& v) {
      return call<std::string>(Fn::vehicle_getRoadID, v);
    }
    static std::string getLaneID(const std::string& v) {
      return call<std::string>(Fn::vehicle_getLaneID, v);
    }
    static double getLanePosition(const std::string& v) {
      return call<double>(Fn::vehicle_getLanePosition, v);
    }
    static std::vector<std::string> getRoute(const std::string& v) {
      return call<std::vector<std::string>>(Fn::vehicle_getRoute, v);
    }
    static std::string getRouteID(const std::string& v) {
      return call<std::string>(Fn::vehicle_getRouteID, v);
    }
    static int getRouteIndex(const std::string& v) {
      return call<int>(Fn::vehicle_getRouteIndex, v);
    }
    // Only whether it has any is read: one entry per stop.
    static std::vector<py::object> getStops(const std::string& v) {
      return call<std::vector<py::object>>(Fn::vehicle_getStops, v);
    }
    static std::string getVehicleClass(const std::string& v) {
      return call<std::string>(Fn::vehicle_getVehicleClass, v);
    }
    static void setParameter(const std::string& v, const std::string& key,
                             const std::string& value) {
      call<void>(Fn::vehicle_setParameter, v, key, value);
    }
    static void setRoute(const std::string& v, const std::vector<std::string>& edges) {
      call<void>(Fn::vehicle_setRoute, v, edges);
    }
  };
  struct Edge {
    static double getLastStepMeanSpeed(const std::string& e) {
      return call<double>(Fn::edge_getLastStepMeanSpeed, e);
    }
    static int getLastStepVehicleNumber(const std::string& e) {
      return call<int>(Fn::edge_getLastStepVehicleNumber, e);
    }
  };
  struct Lane {
    static int getLastStepHaltingNumber(const std::string& l) {
      return call<int>(Fn::lane_getLastStepHaltingNumber, l);
    }
    static double getLength(const std::string& l) { return call<double>(Fn::lane_getLength, l); }
  };
  struct TrafficLight {
    static double getNextSwitch(const std::string& t) {
      return call<double>(Fn::trafficlight_getNextSwitch, t);
    }
    static std::string getRedYellowGreenState(const std::string& t) {
      return call<std::string>(Fn::trafficlight_getRedYellowGreenState, t);
    }
  };
  using Error = traci_api::Error;
  using Fatal = traci_api::Fatal;
  using Passthrough = py::error_already_set;
};

}  // namespace dynroute::python::traci_api
