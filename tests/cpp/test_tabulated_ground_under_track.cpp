// The k_G table's lazy build under concurrent callers (railvib/ground/tabulated_ground_under_track.hpp):
// threads asking at once for overlapping sets of blocks get, bit for bit, the values of a
// one-thread build, every block is built once, and a caller stopped in the middle of a build
// leaves the others' work intact and its own blocks to be built later.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <exception>
#include <memory>
#include <thread>
#include <vector>

#include "check.hpp"
#include "railvib/ground/layered_ground.hpp"
#include "railvib/ground/layered_ground_under_track.hpp"
#include "railvib/ground/tabulated_ground_under_track.hpp"
#include "railvib/interrupt.hpp"
#include "railvib/thread_budget.hpp"

using namespace railvib;

namespace {

std::shared_ptr<const ground::LayeredGroundUnderTrack> table2_ground() {
  using namespace railvib::ground;
  LayeredGround g({Layer{Material{30e6, 0.47, 1550.0, 0.1}, 2.0}}, Material{360e6, 0.49, 2000.0, 0.1});
  return std::make_shared<LayeredGroundUnderTrack>(g, 1.35, 1e-5);
}

std::unique_ptr<ground::TabulatedGroundUnderTrack> new_table(std::shared_ptr<const ground::LayeredGroundUnderTrack> exact) {
  std::vector<Real> slowness;
  for (int m = 0; m < 72; ++m) slowness.push_back(1e-3 * std::pow(1.05, m));  // 5 blocks per row, the last short
  return std::make_unique<ground::TabulatedGroundUnderTrack>(exact, slowness, 1.0125, 2.0 * pi * 1.0, 2.0 * pi * 100.0);
}

// The requests of caller c: `calls` batches of pairs, as a moving-load line's samples (each
// pair at its own frequency), over rows and slownesses that overlap those of callers c - 1 and
// c + 1, so that callers meet on the same blocks and rows.
struct Request {
  std::vector<Real> beta, omega;
};
std::vector<Request> requests_of(int caller, int calls) {
  std::vector<Request> out(calls);
  for (int call = 0; call < calls; ++call)
    for (int p = 0; p < 6; ++p) {
      const Real f = 3.0 + 1.5 * caller + 0.4 * call + 0.07 * p;                        // Hz
      const Real s = 1e-3 * std::pow(1.05, 4.3 + 9.0 * ((caller + call + p) % 7));   // s/m, node ratio 1.05
      out[call].omega.push_back(2.0 * pi * f);
      out[call].beta.push_back(s * out[call].omega.back());
    }
  return out;
}

// Evaluates every request of every caller, in order, on one thread.
std::vector<std::vector<Complex>> one_thread(const ground::TabulatedGroundUnderTrack& table,
                                             const std::vector<std::vector<Request>>& requests) {
  ThreadBudgetScope budget(1);
  std::vector<std::vector<Complex>> out;
  for (const auto& caller : requests)
    for (const Request& r : caller) {
      out.emplace_back(r.beta.size());
      table.stiffness(r.beta.data(), r.omega.data(), r.beta.size(), out.back().data());
    }
  return out;
}

}  // namespace

TEST(table_built_by_concurrent_callers_equals_a_one_thread_build) {
  const auto exact = table2_ground();
  constexpr int callers = 6, calls = 5;
  std::vector<std::vector<Request>> requests;
  for (int c = 0; c < callers; ++c) requests.push_back(requests_of(c, calls));
  const auto reference_table = new_table(exact);
  const auto reference = one_thread(*reference_table, requests);

  const auto table = new_table(exact);
  Interrupt counter;  // never stopped: counts the blocks every caller builds
  std::atomic<int> arrived{0};
  std::vector<std::vector<std::vector<Complex>>> got(callers);
  std::vector<std::exception_ptr> failure(callers);
  std::vector<std::thread> threads;
  for (int c = 0; c < callers; ++c)
    threads.emplace_back([&, c] {
      InterruptScope scope(&counter);
      ThreadBudgetScope budget(1 + c % 2);  // some callers spread their builds over two threads
      ++arrived;
      while (arrived.load() < callers) std::this_thread::yield();  // all start together
      try {
        for (const Request& r : requests[c]) {
          got[c].emplace_back(r.beta.size());
          table->stiffness(r.beta.data(), r.omega.data(), r.beta.size(), got[c].back().data());
        }
      } catch (...) {
        failure[c] = std::current_exception();
      }
    });
  for (auto& t : threads) t.join();
  std::size_t k = 0;
  for (int c = 0; c < callers; ++c) {
    CHECK(!failure[c]);
    CHECK(got[c].size() == static_cast<std::size_t>(calls));
    for (std::size_t call = 0; call < got[c].size(); ++call, ++k)
      for (std::size_t i = 0; i < got[c][call].size(); ++i) CHECK(got[c][call][i] == reference[k][i]);  // bit for bit
  }
  // the same blocks as the one-thread build, each built once
  const std::size_t blocks = reference_table->built_blocks().first.size();
  CHECK(blocks > 20);  // the requests span many blocks: a test of overlap, not of one block
  CHECK(table->built_blocks().first == reference_table->built_blocks().first);
  CHECK(table->built_blocks().second == reference_table->built_blocks().second);
  CHECK(counter.done(WorkUnit::table_blocks) == blocks);
  CHECK(counter.planned(WorkUnit::table_blocks) == blocks);
  CHECK(table->nodes_built() == reference_table->nodes_built());
  CHECK(table->build_threads() >= 2);  // six callers at once: the builds did overlap
}

TEST(table_caller_stopped_mid_build_leaves_the_others_and_its_blocks_for_later) {
  const auto exact = table2_ground();
  constexpr int callers = 4, calls = 4;
  std::vector<std::vector<Request>> requests;
  for (int c = 0; c < callers; ++c) requests.push_back(requests_of(c, calls));
  const auto reference_table = new_table(exact);
  const auto reference = one_thread(*reference_table, requests);

  const auto table = new_table(exact);
  // Caller 0 asks for everything the others ask for, in one call, and is stopped after 20 ms
  // (its build, on one thread, takes far longer); the others, at once, ask for theirs.
  Request everything;
  for (const auto& caller : requests)
    for (const Request& r : caller) {
      everything.beta.insert(everything.beta.end(), r.beta.begin(), r.beta.end());
      everything.omega.insert(everything.omega.end(), r.omega.begin(), r.omega.end());
    }
  std::atomic<int> arrived{0};
  std::atomic<bool> stopped{false};
  std::vector<std::vector<std::vector<Complex>>> got(callers);
  std::vector<std::exception_ptr> failure(callers);
  std::vector<std::thread> threads;
  for (int c = 0; c < callers; ++c)
    threads.emplace_back([&, c] {
      const auto start = std::chrono::steady_clock::now();
      Interrupt interrupt([&] { return c == 0 && std::chrono::steady_clock::now() - start > std::chrono::milliseconds(20); },
                          std::chrono::milliseconds(1));
      InterruptScope scope(&interrupt);
      ThreadBudgetScope budget(1);
      ++arrived;
      while (arrived.load() < callers) std::this_thread::yield();
      try {
        if (c == 0) {
          std::vector<Complex> out(everything.beta.size());
          table->stiffness(everything.beta.data(), everything.omega.data(), out.size(), out.data());
          return;
        }
        for (const Request& r : requests[c]) {
          got[c].emplace_back(r.beta.size());
          table->stiffness(r.beta.data(), r.omega.data(), r.beta.size(), got[c].back().data());
        }
      } catch (const Interrupted&) {
        if (c == 0) stopped = true;
        else failure[c] = std::current_exception();
      } catch (...) {
        failure[c] = std::current_exception();
      }
    });
  for (auto& t : threads) t.join();
  CHECK(stopped.load());  // the first caller was stopped ...
  std::size_t k = calls;  // (reference: caller 0's requests first)
  for (int c = 1; c < callers; ++c) {
    CHECK(!failure[c]);  // ... the others finished, with the one-thread values
    CHECK(got[c].size() == static_cast<std::size_t>(calls));
    for (std::size_t call = 0; call < got[c].size(); ++call, ++k)
      for (std::size_t i = 0; i < got[c][call].size(); ++i) CHECK(got[c][call][i] == reference[k][i]);
  }
  // Only complete blocks were published, and what the stopped caller had claimed is free:
  // asked again, the whole set is built, bit for bit as on one thread.
  const auto again = one_thread(*table, requests);
  CHECK(again == reference);
  CHECK(table->built_blocks().first == reference_table->built_blocks().first);
  CHECK(table->built_blocks().second == reference_table->built_blocks().second);
}
