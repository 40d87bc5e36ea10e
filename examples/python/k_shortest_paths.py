#!/usr/bin/env python3
"""The k shortest routes between two edges of a SUMO net, and three that differ.

    python3 examples/python/k_shortest_paths.py NET.net.xml [FROM_EDGE TO_EDGE] [-k 5]

Without edges it takes the first and last edge the net lists. Costs are free-flow seconds (the
net's speed limits); the alternatives' similarity is measured in metres.
"""

import argparse

import dynroute


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("net", help="a SUMO .net.xml or .net.xml.gz")
    ap.add_argument("edges", nargs="*", help="FROM_EDGE TO_EDGE (default: first and last)")
    ap.add_argument("-k", type=int, default=5)
    args = ap.parse_args()
    net = dynroute.read_sumo_net(args.net)
    source, target = args.edges if len(args.edges) == 2 else (net.edges[0], net.edges[-1])
    print(net)
    print(f"the {args.k} shortest routes from {source} to {target}:")
    for p in dynroute.KShortestPaths(net).paths(source, target, args.k):
        print(f"  {p.cost:7.1f} s  {len(p.edges):3d} edges  {' '.join(p.edges)}")
    found = dynroute.Alternatives(net).paths(source, target, k=3, theta=0.5,
                                             lengths=net.turn_lengths())
    print(f"{len(found)} alternatives sharing at most half their length:")
    for p, stretch in zip(found.paths, found.stretch):
        print(f"  {p.cost:7.1f} s  (x{stretch:.2f})  {' '.join(p.edges)}")
    print("pairwise similarity:")
    print(found.similarity.round(2))


if __name__ == "__main__":
    main()
