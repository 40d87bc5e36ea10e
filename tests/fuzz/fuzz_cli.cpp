// The command lines of dynroute-ksp and dynroute-sumo (the first byte picks one; the rest is split
// at newlines into at most 24 arguments), through the tools' own option definitions and checks.
// A command line is either refused with a CLI11 or dynroute error, or accepted; dynroute-ksp then
// runs it when it names a small generated grid (no files: --graph is only parsed), and an
// accepted dynroute-sumo --request is parsed against a small net, as the tool does before SUMO
// starts.
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "fuzz/net_fixture.hpp"
#include "ksp/ksp_tool.hpp"
#include "sumo/options.hpp"
#include "sumo/request.hpp"

using namespace dynroute;

namespace {

std::vector<std::string> split_arguments(std::string_view text) {
  std::vector<std::string> args;
  while (!text.empty() && args.size() < 24) {
    const std::size_t nl = text.find('\n');
    args.emplace_back(text.substr(0, nl));
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
  }
  return args;
}

// CLI11 reads the arguments back to front from a vector.
void parse(CLI::App& app, std::vector<std::string> args) {
  std::reverse(args.begin(), args.end());
  app.parse(args);
}

bool small_enough_to_run(const ksp_tool::Options& o) {
  if (o.grid.empty() || o.k > 32 || o.repeat > 20) return false;
  const auto [rows, cols] = ksp_tool::parse_grid(o.grid);
  return rows <= 12 && cols <= 12;
}

void run_ksp(const std::vector<std::string>& args) {
  CLI::App app;
  ksp_tool::Options o;
  ksp_tool::add_options(app, o);
  parse(app, args);
  ksp_tool::check_options(o);
  if (!small_enough_to_run(o)) return;
  const nlohmann::json out = ksp_tool::run(o);
  FUZZ_CHECK(out.contains(o.repeat > 0 ? "repeat" : "paths"));
}

void run_sumo(const std::vector<std::string>& args) {
  CLI::App app;
  sumo_driver::Options o;
  sumo_driver::add_run_options(app, o);
  parse(app, args);
  sumo_driver::check_run_options(o);
  if (o.request.empty()) return;
  const sumo_driver::Request r = sumo_driver::parse_request(o.request, fuzz::fixture_net());
  FUZZ_CHECK(r.share > 0 && r.share <= 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  const bool sumo = in.byte() % 2 == 1;
  const std::vector<std::string> args = split_arguments(in.rest());
  try {
    fuzz::accepts([&] { sumo ? run_sumo(args) : run_ksp(args); });
  } catch (const CLI::Error&) {
    // refused by CLI11, with its message: the tools print it and exit 2
  }
  return 0;
}
