// dynroute-sumo: the navigator in SUMO, against SUMO's static routes and its rerouting device.
//
//   dynroute-sumo --scenario manhattan --policy bayes --penetration 0.3 --seed 1 --out runs/bayes
//   dynroute-sumo --sumocfg grid4x4.sumocfg --policy sumo-rerouting --rerouting-period 60 ...
//   dynroute-sumo compare runs/static runs/sumo-rerouting runs/bayes [--chart chart.png]
//                         [--map map.png]
//
// SUMO reads the scenario's demand itself; dynroute-sumo reads only the net. The controlled
// vehicles are chosen at departure by a seeded hash of their id (probability --penetration; only
// passenger cars without stops): the same vehicles in every mode. `static` leaves them on their
// routes, `sumo-rerouting` gives exactly them SUMO's rerouting device with period
// --rerouting-period, at their departure (a global period would reach every trip: SUMO gives each
// one a routing device for its first route), argmin / rules / bayes route them with the
// navigator. --request FROM:TO:SHARE rewrites that share of the demand to one
// origin and destination (request.hpp), a group of its own and controlled in every mode.
// Prints the per-group table (all, controlled, uncontrolled, requested) and
// writes DIR/metrics.json, DIR/decisions.jsonl, DIR/tripinfo.xml and SUMO's warnings in
// DIR/sumo-warnings.log. libsumo by default, --traci for libtraci over TCP. Exit status: 0, 2 for
// bad arguments or input, 3 when SUMO failed mid-run (the metrics gathered so far are still
// written, "complete": false).
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include "dynroute_git_commit.h"
#include "sumo/backends.hpp"
#include "sumo/compare.hpp"
#include "sumo/options.hpp"
#include "sumo/run.hpp"

namespace {

using namespace sumo_driver;

int run(const Options& o) {
  const auto p = prepare_run(o);
  const bool terminal = isatty(fileno(stderr)) != 0;
  const DriveResult r = o.traci ? drive_libtraci(p->net, p->tg, p->drive, terminal)
                                : drive_libsumo(p->net, p->tg, p->drive, terminal);
  return report_run(*p, {DYNROUTE_GIT_COMMIT, o.traci ? "libtraci" : "libsumo"}, r);
}

}  // namespace

int main(int argc, char** argv) {
  // A SUMO server (libtraci) or LLM server that dies mid-run must give a write error that ends
  // the run with its metrics, not a SIGPIPE that kills the driver before it writes them.
  std::signal(SIGPIPE, SIG_IGN);
  CLI::App app{"dynroute-sumo: the dynroute navigator in SUMO"};
  Options o;
  for (int i = 0; i < argc; ++i) o.command += (i ? " " : "") + std::string(argv[i]);
  add_run_options(app, o);
  std::vector<std::string> compare_dirs;
  std::string chart;
  CLI::App* compare = app.add_subcommand("compare", "print runs side by side and chart them");
  compare->add_option("dirs", compare_dirs, "output directories of dynroute-sumo runs")
      ->required()
      ->check(CLI::ExistingDirectory);
  compare->add_option("--chart", chart,
                      "write the bar chart here (default DIR1/../comparison.png)");
  std::string map;
  compare->add_option("--map", map,
                      "write a map of the net here: each edge coloured by the vehicle-seconds the "
                      "last run spent on it minus the first's, its decisions marked");
  return driver_kit::cli_main(
      app, argc, argv, "dynroute-sumo",
      [&] {
        if (!compare->parsed()) check_run_options(o);
      },
      [&] { return compare->parsed() ? compare_runs(compare_dirs, chart, map) : run(o); });
}
