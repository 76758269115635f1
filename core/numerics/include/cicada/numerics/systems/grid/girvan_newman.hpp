// Girvan-Newman community detection: Boost.Graph's betweenness_centrality_clustering removes the
// edge of highest (unweighted, Brandes) betweenness until none is left; of the partitions it
// passes through, the one of highest weighted modularity is kept.
//
// Boost's clustering computes betweenness without edge weights, so the weights enter through the
// modularity only: on a tree (a radial feeder) shortest paths are unique and betweenness would
// not depend on the weights anyway. docs/ieee123.md.
#pragma once

#include <functional>
#include <vector>

namespace cicada::numerics {

struct WeightedEdge {
  int a = 0, b = 0;
  double weight = 1.0;  // >= 0
};

struct Communities {
  std::vector<int> label;   // per vertex, 0..count-1, numbered in order of each community's lowest vertex
  int count = 0;
  double modularity = 0;    // weighted, of `label` on the whole graph
  int edges_removed = 0;    // where the kept partition appeared in the removal sequence
};

// Newman's modularity Q = sum_c [ W_c / W - (D_c / 2W)^2 ] of a labelling (W total weight, W_c
// weight inside c, D_c total weighted degree of c). 0 for a graph of zero total weight.
double Modularity(int vertex_count, const std::vector<WeightedEdge>& edges, const std::vector<int>& label);

// admissible (optional): which partitions of the removal sequence may be kept (e.g. at most K
// groups of the vertices that matter); the best admissible one is returned.
using PartitionFilter = std::function<bool(const std::vector<int>& label, int count)>;
Communities GirvanNewman(int vertex_count, const std::vector<WeightedEdge>& edges,
                         const PartitionFilter& admissible = nullptr);

}  // namespace cicada::numerics
