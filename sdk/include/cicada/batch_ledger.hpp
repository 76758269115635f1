// cicada/batch_ledger.hpp — the ask/tell bookkeeping of an optimizer that works one batch (a
// generation, one swarm's turn) at a time: hands the batch's rows out over as many asks as the
// host likes, takes the fitnesses back in any order and batching, and says when the batch is
// complete. Candidate ids increase from batch to batch: id = first id of the batch + row.
//
//   void DoInit(...)  { ...; ledger_.Reset(); ledger_.Start(kernel.batch_size()); }
//   int DoAsk(int max_n, double* x, int64_t* ids) {
//     return ledger_.Ask(max_n, dim, x, ids, [&](int row) { return kernel.row(row); });
//   }
//   void DoTell(int n, const int64_t* ids, const double* f, const int32_t* st) {
//     if (ledger_.Tell(n, ids, f, st)) { kernel.Tell(ledger_.fitness()); ledger_.Start(kernel.batch_size()); }
//   }
//
// Checkpointing (optimizer.h 1.1): Save writes the ledger as one text line (doubles as hex
// floats, so they come back exactly) and Load reads it back; save only when outstanding() is 0.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <istream>
#include <ostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "cicada/optimizer.h"

namespace cicada {

class BatchLedger {
 public:
  // Ids start again at 0.
  void Reset() {
    next_first_id_ = 0;
    size_ = handed_out_ = told_count_ = 0;
  }
  // A new batch of `size` rows; its ids follow the previous batch's.
  void Start(int size) {
    first_id_ = next_first_id_;
    next_first_id_ += size;
    size_ = size;
    handed_out_ = told_count_ = 0;
    told_.assign(size, false);
    fitness_.assign(size, std::numeric_limits<double>::infinity());
  }

  // Copies up to max_n rows not yet handed out into x (dim values each); row(r) points at row r.
  template <class RowFn>
  int Ask(int max_n, int dim, double* x, int64_t* ids, RowFn row) {
    if (max_n <= 0) return 0;
    if (!x || !ids) throw std::invalid_argument("ask: null output buffer");
    const int n = std::min(max_n, size_ - handed_out_);
    for (int k = 0; k < n; ++k) {
      const int r = handed_out_ + k;
      std::memcpy(x + static_cast<size_t>(k) * dim, row(r), sizeof(double) * dim);
      ids[k] = first_id_ + r;
    }
    handed_out_ += n;
    return n;
  }

  // Records fitnesses. DIVERGED carries a penalised fitness; FAILED, and any status added after
  // ABI 1.0, has none and counts as +inf. An id not handed out in this batch, or told twice, is
  // refused with std::invalid_argument before anything changes. True when the batch is complete.
  bool Tell(int n, const int64_t* ids, const double* f, const int32_t* eval_status) {
    if (n <= 0) return false;
    if (!ids || !f) throw std::invalid_argument("tell: null input buffer");
    std::vector<bool> told = told_;
    for (int k = 0; k < n; ++k) {
      const int64_t r = ids[k] - first_id_;
      if (r < 0 || r >= handed_out_ || told[r])
        throw std::invalid_argument("tell: id " + std::to_string(ids[k]) +
                                    " was not asked in this batch or was already told");
      told[r] = true;
    }
    for (int k = 0; k < n; ++k) {
      const int32_t st = eval_status ? eval_status[k] : CICADA_EVAL_COMPLETE;
      const bool has_fitness = st == CICADA_EVAL_COMPLETE || st == CICADA_EVAL_DIVERGED;
      fitness_[ids[k] - first_id_] = has_fitness ? f[k] : std::numeric_limits<double>::infinity();
    }
    told_ = std::move(told);
    told_count_ += n;
    return told_count_ == size_;
  }

  const std::vector<double>& fitness() const { return fitness_; }
  int size() const { return size_; }
  // Candidates handed out and not yet told.
  int outstanding() const { return handed_out_ - told_count_; }

  void Save(std::ostream& os) const {
    os << "ledger " << first_id_ << ' ' << next_first_id_ << ' ' << size_ << ' ' << handed_out_ << ' '
       << told_count_;
    char b[40];
    for (int r = 0; r < size_; ++r) {
      std::snprintf(b, sizeof b, "%a", fitness_[r]);
      os << ' ' << (told_[r] ? 1 : 0) << ' ' << b;
    }
    os << '\n';
  }
  // Throws std::invalid_argument on a malformed line; the ledger is unchanged then.
  void Load(std::istream& is) {
    BatchLedger l;
    std::string tag;
    is >> tag >> l.first_id_ >> l.next_first_id_ >> l.size_ >> l.handed_out_ >> l.told_count_;
    if (!is || tag != "ledger" || l.size_ < 0 || l.handed_out_ < 0 || l.handed_out_ > l.size_ ||
        l.told_count_ < 0 || l.told_count_ > l.handed_out_)
      throw std::invalid_argument("load_state: malformed ask/tell ledger");
    l.told_.assign(l.size_, false);
    l.fitness_.assign(l.size_, 0.0);
    for (int r = 0; r < l.size_; ++r) {
      int told = 0;
      std::string f;
      is >> told >> f;
      char* end = nullptr;
      l.fitness_[r] = std::strtod(f.c_str(), &end);
      if (!is || f.empty() || *end != '\0') throw std::invalid_argument("load_state: malformed ask/tell ledger");
      l.told_[r] = told != 0;
    }
    *this = std::move(l);
  }

 private:
  int64_t first_id_ = 0, next_first_id_ = 0;
  int size_ = 0, handed_out_ = 0, told_count_ = 0;
  std::vector<bool> told_;
  std::vector<double> fitness_;
};

}  // namespace cicada
