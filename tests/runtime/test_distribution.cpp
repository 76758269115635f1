// The distributed protocol (distribution.hpp) without MPI: the ranks of a job as threads of this
// process over an in-memory transport, so that it also runs under ASan and TSan.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <array>
#include <deque>
#include <map>
#include <mutex>
#include <thread>

#include <doctest/doctest.h>

#include "cicada/runtime/diagnostics.hpp"
#include "cicada/runtime/distribution.hpp"

using namespace cicada::runtime;

namespace {

// Queues per (from, to): messages arrive in order, as MPI's between one pair of ranks.
struct Network {
  std::mutex m;
  std::condition_variable cv;
  std::map<std::pair<int, int>, std::deque<std::string>> queues;
};

class LoopTransport : public Transport {
 public:
  LoopTransport(Network& n, int rank, int size) : n_(n), rank_(rank), size_(size) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  std::string host() const override { return "loop" + std::to_string(rank_); }
  void Send(int to, const std::string& bytes) override {
    std::lock_guard<std::mutex> lock(n_.m);
    n_.queues[{rank_, to}].push_back(bytes);
    n_.cv.notify_all();
  }
  std::string Receive(int from) override {
    std::unique_lock<std::mutex> lock(n_.m);
    auto& q = n_.queues[{from, rank_}];
    n_.cv.wait(lock, [&] { return !q.empty(); });
    std::string bytes = q.front();
    q.pop_front();
    return bytes;
  }
  bool Poll(int& from) override {
    std::lock_guard<std::mutex> lock(n_.m);
    for (auto& [pair, q] : n_.queues)
      if (pair.second == rank_ && !q.empty()) {
        from = pair.first;
        return true;
      }
    return false;
  }

 private:
  Network& n_;
  int rank_, size_;
};

CandidateResult Sphere(const double* x) { return {x[0] * x[0] + x[1] * x[1], CICADA_EVAL_COMPLETE}; }

// A batch of n rows of dimension 2, row i = (i, -0.5 i).
CandidateBatch Rows(int n) {
  CandidateBatch b;
  b.dim = 2;
  b.EnsureRows(static_cast<size_t>(n));
  b.EnsureCaptures(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) b.x[i] = {double(i), -0.5 * i};
  return b;
}

// A job of `size` ranks: ranks 1.. serve on `make_scorer(rank)`'s scorer in threads; `root` runs
// as rank 0 after the start-up check, then every rank is stopped.
struct Job {
  Network net;
  std::vector<std::thread> threads;
  std::vector<std::string> verdicts;
  Job(int size, const std::function<CandidateResult(int rank, const double*)>& eval,
      const std::function<Json(int rank)>& fingerprints, const std::function<void(Distribution&)>& root,
      const std::function<Json(int rank, const std::vector<int>&)>& jobs = {})
      : verdicts(static_cast<size_t>(size)) {
    for (int r = 1; r < size; ++r)
      threads.emplace_back([&, r, size] {
        LoopTransport t(net, r, size);
        Distribution d(t);
        WorkerPool pool(2);
        LocalScorer s(pool, [&](int, const double* x) { return eval(r, x); },
                      [](int, std::vector<double>& out) { out = {42.0}; });
        verdicts[r] = d.StartUp(fingerprints(r), "");
        std::function<Json(const std::vector<int>&)> serve_jobs;
        if (jobs) serve_jobs = [&, r](const std::vector<int>& list) { return jobs(r, list); };
        if (verdicts[r].empty()) d.Serve(&s, serve_jobs);
      });
    LoopTransport t(net, 0, size);
    Distribution d(t);
    verdicts[0] = d.StartUp(fingerprints(0), "");
    if (verdicts[0].empty()) {
      try {
        root(d);
      } catch (...) {
        d.Stop();
        for (auto& th : threads) th.join();
        throw;
      }
    }
    d.Stop();
    for (auto& th : threads) th.join();
  }
};

Json Same(int) { return {{"sphere", {{"kind", "objective"}, {"version", "1.0.0"}, {"library", "a.so"}, {"hash", "1"}}}}; }

}  // namespace

TEST_CASE("distributed: a batch scored over 3 ranks equals the local scores, captures included, evenly and in chunks") {
  const int n = 23;
  CandidateBatch local = Rows(n), spread = Rows(n);
  local.capture = spread.capture = true;
  local.best_before = spread.best_before = 20.0;  // rows 0..3 beat it (f = 1.25 i^2)
  WorkerPool pool(1);
  LocalScorer here(pool, [](int, const double* x) { return Sphere(x); }, [](int, std::vector<double>& out) { out = {42.0}; });
  here.Score(local, 0, n);
  for (HandOutMode mode : {HandOutMode::Static, HandOutMode::Dynamic}) {
    Job job(3, [](int, const double* x) { return Sphere(x); }, Same, [&](Distribution& d) {
      d.SetHandOut(mode);
      for (int round = 0; round < 3; ++round) {  // the same ranks (and lane), batch after batch
        for (auto& c : spread.captured) c.clear();
        for (auto& f : spread.f) f = -1;
        DistributedScorer(d, here).Score(spread, 0, n);
        for (int i = 0; i < n; ++i) {
          CHECK(spread.f[i] == local.f[i]);
          CHECK(spread.st[i] == local.st[i]);
          CHECK(spread.captured[i] == (local.f[i] < 20.0 ? std::vector<double>{42.0} : std::vector<double>{}));
        }
      }
    });
  }
}

TEST_CASE("distributed: a rank whose evaluation fails ends the batch with its rank and host, evenly and in chunks") {
  auto eval = [](int rank, const double* x) {
    if (rank == 2) throw RunError("component 'f': boom");
    return Sphere(x);
  };
  for (HandOutMode mode : {HandOutMode::Static, HandOutMode::Dynamic}) {
    CandidateBatch b = Rows(40);
    WorkerPool pool(1);
    LocalScorer here(pool, [](int, const double* x) { return Sphere(x); });
    std::string error;
    try {
      Job job(3, eval, Same, [&](Distribution& d) {
        d.SetHandOut(mode);
        d.ScoreBatch(b, 0, 40, here);
      });
    } catch (const RunError& e) {
      error = e.what();
    }
    CHECK(error == "rank 2 (host loop2): component 'f': boom");  // and the job ended: every thread joined
  }
}

TEST_CASE("distributed: another build of a component on one rank is refused on every rank") {
  auto fingerprints = [](int rank) {
    Json j = Same(rank);
    if (rank == 1) j["sphere"]["hash"] = "2";
    return j;
  };
  bool ran = false;
  Job job(3, [](int, const double* x) { return Sphere(x); }, fingerprints, [&](Distribution&) { ran = true; });
  CHECK_FALSE(ran);
  for (const std::string& v : job.verdicts) {
    CHECK(v.find("component 'sphere' differs") != std::string::npos);
    CHECK(v.find("rank 1 (host loop1) version 1.0.0 from a.so (hash 2)") != std::string::npos);
  }
}

// Three ranks of which rank 2 takes 20 ms a row and the others 1 ms; counts who scored how
// many. `eval` is every rank's evaluator, `here` rank 0's scorer, `b` a batch of 30 rows.
struct SlowRank {
  std::array<std::atomic<int>, 3> scored{};
  std::function<CandidateResult(int, const double*)> eval = [this](int rank, const double* x) {
    std::this_thread::sleep_for(std::chrono::milliseconds(rank == 2 ? 20 : 1));
    ++scored[rank];
    return Sphere(x);
  };
  CandidateBatch b = Rows(30);
  WorkerPool pool{1};
  LocalScorer here{pool, [this](int, const double* x) { return eval(0, x); }};
};

TEST_CASE("distributed: in chunks, a slow rank scores fewer rows than its even share") {
  // Evenly, each rank would score 10 of 30 rows.
  SlowRank slow;
  auto& scored = slow.scored;
  CandidateBatch& b = slow.b;
  Job job(3, slow.eval, Same, [&](Distribution& d) {
    d.SetHandOut(HandOutMode::Dynamic);
    d.ScoreBatch(b, 0, 30, slow.here);
  });
  CHECK(scored[0] + scored[1] + scored[2] == 30);
  CHECK(scored[2] < 10);
  CHECK(scored[0] > 0);
  for (int i = 0; i < 30; ++i) CHECK(b.f[i] == Sphere(b.x[i].data()).fitness);
}

TEST_CASE("distributed: compare jobs go to whoever is idle, each run once, its record accepted once") {
  const std::vector<int> jobs = {0, 1, 2, 3, 5, 8, 13, 21, 34};  // what a resumed compare still lacks
  std::map<int, int> accepted, here;  // job -> times
  auto serve_jobs = [](int rank, const std::vector<int>& list) {
    Json out = Json::array();
    for (int j : list) out.push_back({{"job", j}, {"rank", rank}});
    return out;
  };
  Job job(3, [](int, const double* x) { return Sphere(x); }, Same, [&](Distribution& d) {
    d.RunJobs(jobs, 2, [&](const std::vector<int>& mine) {
      CHECK(mine.size() <= 2);
      for (int j : mine) ++here[j];
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }, [&](int j, const Json& record) {
      CHECK(record["job"] == j);
      CHECK(record["rank"] != 0);
      ++accepted[j];
    });
  }, serve_jobs);
  CHECK(accepted.size() + here.size() == jobs.size());  // no job elsewhere, none in both
  for (int j : jobs) CHECK((accepted.count(j) ? accepted[j] : 0) + (here.count(j) ? here[j] : 0) == 1);
  CHECK(!accepted.empty());
}

TEST_CASE("distributed: auto times both ways and keeps the faster: chunks, when a rank is slow") {
  // Evenly, each rank scores 10 of 30 rows and a batch takes rank 2's 100 ms; in chunks, rank 2
  // scores a few and a batch takes about half as long. Auto sends two batches evenly, two in
  // chunks, then keeps chunks.
  SlowRank slow_rank;
  auto& scored = slow_rank.scored;
  std::vector<int> slow;  // rank 2's rows per batch
  Job job(3, slow_rank.eval, Same, [&](Distribution& d) {
    for (int batch = 0; batch < 6; ++batch) {
      const int before = scored[2];
      d.ScoreBatch(slow_rank.b, 0, 30, slow_rank.here);
      slow.push_back(scored[2] - before);
    }
  });
  REQUIRE(slow.size() == 6);
  CHECK(slow[0] == 10);  // even
  CHECK(slow[1] == 10);
  CHECK(slow[4] < 10);  // chunks, kept
  CHECK(slow[5] < 10);
  CHECK(scored[0] + scored[1] + scored[2] == 180);
}
