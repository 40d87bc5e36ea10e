// dynroute-ksp: k shortest paths, or k alternatives that differ, between two nodes of a road graph.
//
//   dynroute-ksp --grid 300x300 --from 0 --to 89999 -k 10 --json
//   dynroute-ksp --grid 300x300 --from 0 --to 89999 -k 10 --algorithm yen --time-cap-ms 60000
//   dynroute-ksp --graph ingolstadt21.net.xml --format sumo --from=-30482615#4 --to=-315358244
//                -k 3 --algorithm esx --theta 0.5
//   dynroute-ksp --graph NY.gr --format pace --from 1 --to 84336
//   dynroute-ksp --graph grid4x4.net.xml --format sumo --from top1B3 --to D2right2 --json
//
//   dynroute-ksp --graph ingolstadt21.net.xml --format sumo --repeat 1000 --random-pairs 7 -k 3
//                --algorithm esx --json        # per-query median / p95 / max over 1000 pairs
//
// Node ids are as in the input: 0-based for --grid, 1-based for DIMACS and PACE files, SUMO edge
// ids for SUMO nets. Exit status: 0 on success (also when the target is unreachable: "paths": []),
// 2 for bad arguments or unreadable input.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <iostream>

#include "common/cli_main.hpp"
#include "ksp/ksp_tool.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dynroute-ksp: k shortest paths and alternatives on road graphs"};
  ksp_tool::Options o;
  ksp_tool::add_options(app, o);
  return driver_kit::cli_main(
      app, argc, argv, "dynroute-ksp", [&] { ksp_tool::check_options(o); },
      [&] {
        const nlohmann::json result = ksp_tool::run(o);
        if (o.json) {
          std::cout << result.dump() << "\n";
        } else {
          ksp_tool::print_text(result);
        }
        return 0;
      });
}
