// igraph 0.10's igraph_get_k_shortest_paths (Yen) on every instance, one run each under the same
// time cap as textbook Yen. Each run happens in a child process: the graph is copied into igraph
// there, then the clock starts; the parent kills the child at the cap ("> cap") and so also
// survives any failure inside igraph.
#include <benchmark/benchmark.h>
#include <igraph/igraph.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <sstream>

#include "support/ksp_instances.hpp"

namespace {

// In the child: builds the igraph graph, writes "R\n" when ready, then "<seconds> <costs>\n".
template <class G, class W>
[[noreturn]] void child(int fd, const G& g, const W& w, dynroute::NodeId s, dynroute::NodeId t,
                        std::size_t k) {
  igraph_vector_int_t edges;
  igraph_vector_int_init(&edges, static_cast<igraph_integer_t>(2 * g.num_arcs()));
  igraph_vector_t weights;
  igraph_vector_init(&weights, static_cast<igraph_integer_t>(g.num_arcs()));
  for (std::uint32_t a = 0; a < g.num_arcs(); ++a) {
    VECTOR(edges)[2 * a] = g.tail(dynroute::ArcId(a)).value();
    VECTOR(edges)[2 * a + 1] = g.head(dynroute::ArcId(a)).value();
    VECTOR(weights)[a] = static_cast<double>(w(dynroute::ArcId(a)));
  }
  igraph_t ig;
  igraph_create(&ig, &edges, static_cast<igraph_integer_t>(g.num_nodes()), IGRAPH_DIRECTED);
  igraph_vector_int_list_t edge_paths;
  igraph_vector_int_list_init(&edge_paths, 0);
  if (write(fd, "R\n", 2) != 2) _exit(3);
  const auto t0 = std::chrono::steady_clock::now();
  const igraph_error_t rc = igraph_get_k_shortest_paths(&ig, &weights, nullptr, &edge_paths,
                                                        static_cast<igraph_integer_t>(k), s.value(),
                                                        t.value(), IGRAPH_OUT);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (rc != IGRAPH_SUCCESS) _exit(2);
  std::vector<double> costs;
  for (igraph_integer_t i = 0; i < igraph_vector_int_list_size(&edge_paths); ++i) {
    const igraph_vector_int_t* p = igraph_vector_int_list_get_ptr(&edge_paths, i);
    double c = 0;
    for (igraph_integer_t j = 0; j < igraph_vector_int_size(p); ++j)
      c += VECTOR(weights)[VECTOR(*p)[j]];
    costs.push_back(c);
  }
  std::ostringstream out;
  out.precision(17);
  out << seconds << " " << dynroute::bench::cost_label(costs) << "\n";
  const std::string text = out.str();
  if (write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size())) _exit(3);
  _exit(0);
}

// Reads until `want` lines arrived or the timeout (ms; < 0: none) passed. False on timeout.
bool read_lines(int fd, std::string& buf, std::size_t want, int timeout_ms) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (static_cast<std::size_t>(std::count(buf.begin(), buf.end(), '\n')) < want) {
    int wait = -1;
    if (timeout_ms >= 0) {
      wait = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                  until - std::chrono::steady_clock::now())
                                  .count());
      if (wait <= 0) return false;
    }
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, wait) <= 0) return false;
    char chunk[4096];
    const ssize_t got = read(fd, chunk, sizeof chunk);
    if (got <= 0) return static_cast<std::size_t>(std::count(buf.begin(), buf.end(), '\n')) >= want;
    buf.append(chunk, static_cast<std::size_t>(got));
  }
  return true;
}

void igraph_yen(benchmark::State& state, const dynroute::bench::KspInstance& inst) {
  dynroute::bench::with_instance(
      state, inst, [&](const auto& g, const auto& w, auto s, auto t, std::size_t k) {
        const double cap = dynroute::bench::peer_cap_seconds();
        for (auto _ : state) {
          int fds[2];
          if (pipe(fds) != 0) {
            state.SkipWithError("pipe failed");
            break;
          }
          const pid_t pid = fork();
          if (pid == 0) {
            close(fds[0]);
            child(fds[1], g, w, s, t, k);
          }
          close(fds[1]);
          std::string buf;
          const bool ready = read_lines(fds[0], buf, 1, -1);
          const bool done = ready && read_lines(fds[0], buf, 2, static_cast<int>(cap * 1000));
          if (!done) kill(pid, SIGKILL);
          int status = 0;
          waitpid(pid, &status, 0);
          close(fds[0]);
          if (!done && ready) {
            state.SkipWithError(("> cap " + std::to_string(static_cast<int>(cap)) + " s").c_str());
            break;
          }
          if (!done || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
            state.SkipWithError("igraph run failed");
            break;
          }
          std::istringstream in(buf.substr(buf.find('\n') + 1));
          double seconds = 0;
          std::string costs;
          in >> seconds >> costs;
          state.SetIterationTime(seconds);
          state.SetLabel(costs);
        }
      });
}

}  // namespace

int main(int argc, char** argv) {
  dynroute::bench::register_per_instance("igraph", igraph_yen,
                                         dynroute::bench::Runs::capped_manual_time);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
