// Umbrella header: every part of dynroute that needs only the standard library (and Eigen).
// Optional parts are included on their own: <dynroute/io/sumo_net.hpp>, sumo_edgedata.hpp and
// sumo_routes.hpp and <dynroute/sim/queue_simulator.hpp> (pugixml, target dynroute::sumo); gzip
// input in every reader comes with the target dynroute::gzip (zlib).
#pragma once

#include "dynroute/version.hpp"

#include "dynroute/core/error.hpp"
#include "dynroute/core/format.hpp"
#include "dynroute/core/ids.hpp"
#include "dynroute/core/random.hpp"

#include "dynroute/decision/bayes.hpp"
#include "dynroute/decision/context.hpp"
#include "dynroute/decision/features.hpp"
#include "dynroute/decision/policy.hpp"
#include "dynroute/decision/rationale.hpp"

#include "dynroute/graph/concepts.hpp"
#include "dynroute/graph/reverse_view.hpp"
#include "dynroute/graph/static_digraph.hpp"
#include "dynroute/graph/weighted_graph.hpp"

#include "dynroute/io/file.hpp"
#include "dynroute/io/grid.hpp"
#include "dynroute/io/text_graph.hpp"

#include "dynroute/ksp/alternatives.hpp"
#include "dynroute/ksp/k_shortest_paths.hpp"
#include "dynroute/ksp/mandatory.hpp"
#include "dynroute/ksp/yen.hpp"

#include "dynroute/navigate/simulator.hpp"

#include "dynroute/road/edge_attributes.hpp"
#include "dynroute/road/heuristics.hpp"
#include "dynroute/road/road_network.hpp"
#include "dynroute/road/turn_graph.hpp"

#include "dynroute/search/astar.hpp"
#include "dynroute/search/bidirectional.hpp"
#include "dynroute/search/dijkstra.hpp"
#include "dynroute/search/landmarks.hpp"
#include "dynroute/search/path.hpp"
#include "dynroute/search/random_pairs.hpp"
#include "dynroute/search/reverse_tree.hpp"
#include "dynroute/search/segment_graph.hpp"
#include "dynroute/search/time_dependent.hpp"

#include "dynroute/traffic/edge_law.hpp"
#include "dynroute/traffic/markov.hpp"
#include "dynroute/traffic/markov_types.hpp"
#include "dynroute/traffic/observation.hpp"
#include "dynroute/traffic/travel_time.hpp"
