// Text streams of a kernel's run state, for checkpoint and resume: whitespace-separated tokens,
// doubles as hex floats (printf %a, read back by strtod) so that every value, inf and NaN
// included, comes back bit for bit. A reader checks every size against the kernel it loads into,
// so a state made for another problem is refused instead of half-applied.
//
//   StateWriter w(os);  w.Tag("pso 1");  w.Put(generation_);  w.Put(x_);
//   StateReader r(is);  r.Tag("pso 1");  r.Get(generation_);  r.Get(x_);   // throws on mismatch
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cicada::numerics {

class StateWriter {
 public:
  explicit StateWriter(std::ostream& os) : os_(os) {}
  void Tag(const std::string& tag);  // a word that the reader must find at the same place
  void Put(double x);
  void Put(int64_t x);
  void Put(uint64_t x);
  void Put(int x) { Put(static_cast<int64_t>(x)); }
  void Put(bool x) { Put(static_cast<int64_t>(x ? 1 : 0)); }
  void Put(const std::mt19937_64& rng);
  template <class T> void Put(const std::vector<T>& v) {
    Put(static_cast<int64_t>(v.size()));
    for (const auto& e : v) Put(static_cast<T>(e));
  }
  void Put(const std::vector<bool>& v);
  template <class Derived> void Put(const Eigen::DenseBase<Derived>& m) {
    Put(static_cast<int64_t>(m.rows()));
    Put(static_cast<int64_t>(m.cols()));
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) Put(static_cast<double>(m(i, j)));
  }

 private:
  std::ostream& os_;
};

// Every Get throws std::invalid_argument ("state: ...") on a malformed or mismatched stream.
class StateReader {
 public:
  explicit StateReader(std::istream& is) : is_(is) {}
  void Tag(const std::string& tag);
  void Get(double& x);
  void Get(int64_t& x);
  void Get(int& x);
  void Get(uint64_t& x);
  void Get(bool& x);
  void Get(std::mt19937_64& rng);
  template <class T> void Get(std::vector<T>& v) {
    v.assign(static_cast<size_t>(Count()), T{});
    for (auto& e : v) Get(e);
  }
  void Get(std::vector<bool>& v);
  // Sizes must match m's current ones (the kernel built for the same problem).
  template <class Derived> void Get(Eigen::DenseBase<Derived>& m) {
    int64_t rows = 0, cols = 0;
    Get(rows);
    Get(cols);
    if (rows != m.rows() || cols != m.cols()) Mismatch("a matrix");
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) Get(m(i, j));
  }
  // The same, for a matrix whose row count changes during a run (a GA batch): resized first.
  template <class Derived> void GetResized(Eigen::PlainObjectBase<Derived>& m) {
    int64_t rows = 0, cols = 0;
    Get(rows);
    Get(cols);
    if (rows < 0 || cols != m.cols()) Mismatch("a matrix");
    m.resize(rows, cols);
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) Get(m(i, j));
  }
  [[noreturn]] static void Mismatch(const std::string& what);

 private:
  std::string Token();
  int64_t Count();  // a non-negative element count

  std::istream& is_;
};

}  // namespace cicada::numerics
