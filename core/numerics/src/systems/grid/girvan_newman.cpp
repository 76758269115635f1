#include "cicada/numerics/systems/grid/girvan_newman.hpp"

#include <stdexcept>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/bc_clustering.hpp>
#include <boost/graph/connected_components.hpp>

namespace cicada::numerics {
namespace {

using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::undirectedS, boost::no_property,
                                    boost::property<boost::edge_index_t, std::size_t>>;

// Components numbered in order of their lowest vertex (deterministic labels).
std::vector<int> Components(const Graph& g, int* count) {
  std::vector<int> raw(boost::num_vertices(g));
  boost::connected_components(g, raw.data());
  std::vector<int> map(raw.size(), -1), label(raw.size());
  int next = 0;
  for (size_t v = 0; v < raw.size(); ++v) {
    if (map[raw[v]] < 0) map[raw[v]] = next++;
    label[v] = map[raw[v]];
  }
  *count = next;
  return label;
}

// Called by the clustering before each removal: scores the current components.
struct KeepBest {
  using centrality_type = double;
  int n;
  const std::vector<WeightedEdge>* edges;
  Communities* best;
  int* removed;
  const PartitionFilter* admissible;
  template <class E>
  bool operator()(double, E, const Graph& g) {
    int count = 0;
    std::vector<int> label = Components(g, &count);
    const bool ok = !*admissible || (*admissible)(label, count);
    const double q = Modularity(n, *edges, label);
    if (ok && (best->label.empty() || q > best->modularity + 1e-12)) {
      best->label = std::move(label);
      best->count = count;
      best->modularity = q;
      best->edges_removed = *removed;
    }
    ++*removed;
    return false;
  }
};

}  // namespace

double Modularity(int n, const std::vector<WeightedEdge>& edges, const std::vector<int>& label) {
  int groups = 0;
  for (int l : label) groups = std::max(groups, l + 1);
  std::vector<double> inside(groups, 0.0), degree(groups, 0.0);
  double total = 0;
  for (const auto& e : edges) {
    total += e.weight;
    degree[label[e.a]] += e.weight;
    degree[label[e.b]] += e.weight;
    if (label[e.a] == label[e.b]) inside[label[e.a]] += e.weight;
  }
  (void)n;
  if (total <= 0) return 0.0;
  double q = 0;
  for (int c = 0; c < groups; ++c) q += inside[c] / total - (degree[c] / (2 * total)) * (degree[c] / (2 * total));
  return q;
}

Communities GirvanNewman(int n, const std::vector<WeightedEdge>& edges, const PartitionFilter& admissible) {
  Graph g(n);
  for (size_t i = 0; i < edges.size(); ++i) {
    const auto& e = edges[i];
    if (e.a < 0 || e.b < 0 || e.a >= n || e.b >= n) throw std::invalid_argument("GirvanNewman: edge vertex out of range");
    if (!(e.weight >= 0)) throw std::invalid_argument("GirvanNewman: negative or NaN edge weight");
    boost::add_edge(e.a, e.b, i, g);
  }
  Communities best;
  int removed = 0;
  if (edges.empty()) {
    best.label = Components(g, &best.count);
    return best;
  }
  std::vector<double> centrality(edges.size());
  boost::betweenness_centrality_clustering(
      g, KeepBest{n, &edges, &best, &removed, &admissible},
      boost::make_iterator_property_map(centrality.begin(), boost::get(boost::edge_index, g)));
  if (best.label.empty()) throw std::invalid_argument("GirvanNewman: no partition of the removal sequence is admissible");
  return best;
}

}  // namespace cicada::numerics
