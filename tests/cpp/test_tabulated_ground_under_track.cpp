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
#include "table2_ground.hpp"
#include "railvib/ground/layered_ground.hpp"
#include "railvib/ground/layered_ground_under_track.hpp"
#include "railvib/ground/tabulated_ground_under_track.hpp"
#include "railvib/interrupt.hpp"
#include "railvib/thread_budget.hpp"

using namespace railvib;

namespace {

std::unique_ptr<ground::TabulatedGroundUnderTrack> new_table(std::shared_ptr<const ground::LayeredGroundUnderTrack> exact) {
  std::vector<Real> slowness;
  for (int m = 0; m < 72; ++m) slowness.push_back(1e-3 * std::pow(1.05, m));  // 5 blocks per row, the last short
  return std::make_unique<ground::TabulatedGroundUnderTrack>(exact, slowness, 1.0125, 2.0 * pi * 1.0, 2.0 * pi * 100.0);
}

// The batches of pairs the callers ask for, each as a moving-load line's samples (every pair
// at its own frequency): batch b spans rows over 0.35 Hz from 3 + 0.25 b Hz, so that
// neighbouring batches share rows, and the same six slownesses, so that they share blocks.
struct Request {
  std::vector<Real> beta, omega;
};
std::vector<Request> batches(int count) {
  std::vector<Request> out(count);
  for (int b = 0; b < count; ++b)
    for (int p = 0; p < 6; ++p) {
      const Real f = 3.0 + 0.25 * b + 0.07 * p;                 // Hz
      const Real s = 1e-3 * std::pow(1.05, 4.3 + 11.0 * p);    // s/m, between nodes (ratio 1.05)
      out[b].omega.push_back(2.0 * pi * f);
      out[b].beta.push_back(s * out[b].omega.back());
    }
  return out;
}

// Every batch, in order, on one thread.
std::vector<std::vector<Complex>> one_thread(const ground::TabulatedGroundUnderTrack& table,
                                             const std::vector<Request>& requests) {
  ThreadBudgetScope budget(1);
  std::vector<std::vector<Complex>> out;
  for (const Request& r : requests) {
    out.emplace_back(r.beta.size());
    table.stiffness(r.beta.data(), r.omega.data(), r.beta.size(), out.back().data());
  }
  return out;
}

}  // namespace

TEST(table_built_by_concurrent_callers_equals_a_one_thread_build) {
  const auto exact = table2_ground();
  constexpr int callers = 6, count = 8;
  const std::vector<Request> requests = batches(count);
  const auto reference_table = new_table(exact);
  const auto reference = one_thread(*reference_table, requests);

  // Caller c asks for every batch, from batch c on (c, c + 1, ..., wrapping round): at any
  // moment the callers are on neighbouring batches, which share rows and blocks.
  const auto table = new_table(exact);
  Interrupt counter;  // never stopped: counts the blocks every caller builds
  std::atomic<int> arrived{0};
  std::vector<std::vector<std::vector<Complex>>> got(callers, std::vector<std::vector<Complex>>(count));
  std::vector<std::exception_ptr> failure(callers);
  std::vector<std::thread> threads;
  for (int c = 0; c < callers; ++c)
    threads.emplace_back([&, c] {
      InterruptScope scope(&counter);
      ThreadBudgetScope budget(1 + c % 2);  // some callers spread their builds over two threads
      ++arrived;
      while (arrived.load() < callers) std::this_thread::yield();  // all start together
      try {
        for (int i = 0; i < count; ++i) {
          const int b = (c + i) % count;
          got[c][b].resize(requests[b].beta.size());
          table->stiffness(requests[b].beta.data(), requests[b].omega.data(), requests[b].beta.size(), got[c][b].data());
        }
      } catch (...) {
        failure[c] = std::current_exception();
      }
    });
  for (auto& t : threads) t.join();
  for (int c = 0; c < callers; ++c) {
    CHECK(!failure[c]);
    CHECK(got[c] == reference);  // bit for bit
  }
  // the same blocks as the one-thread build, each built once
  const std::size_t blocks = reference_table->built_blocks().first.size();
  CHECK(blocks > 20);  // the batches span many blocks
  CHECK(table->built_blocks() == reference_table->built_blocks());
  CHECK(counter.done(WorkUnit::table_blocks) == blocks);
  CHECK(counter.planned(WorkUnit::table_blocks) == blocks);
  CHECK(table->nodes_built() == reference_table->nodes_built());
  CHECK(table->build_threads() >= 2);  // six callers at once: the builds did overlap
}

TEST(table_caller_stopped_mid_build_leaves_the_others_and_its_blocks_for_later) {
  const auto exact = table2_ground();
  constexpr int callers = 4, count = 8;
  const std::vector<Request> requests = batches(count);
  const auto reference_table = new_table(exact);
  const auto reference = one_thread(*reference_table, requests);

  // Caller 0 asks for every batch in one call: it claims every block and row, and its first
  // check of the interrupt comes after that, among the rows' kappa-tables (40-odd rows, each
  // checking first). It is stopped at its third check, two rows into its build, and must
  // hand its claims back; the others start only then and ask for the batches one by one, as
  // above: all they need was claimed, they wait for it or help. (With the others let in at
  // caller 0's first check and the stop at its 30th, they helped with its rows, and under
  // load took them all before caller 0 reached its stop: not stopped, the test failed.)
  const auto table = new_table(exact);
  Request everything;
  for (const Request& r : requests) {
    everything.beta.insert(everything.beta.end(), r.beta.begin(), r.beta.end());
    everything.omega.insert(everything.omega.end(), r.omega.begin(), r.omega.end());
  }
  std::atomic<bool> claimed{false}, stopped{false};
  std::atomic<std::size_t> published_at_stop{1};
  std::vector<std::vector<std::vector<Complex>>> got(callers, std::vector<std::vector<Complex>>(count));
  std::vector<std::exception_ptr> failure(callers);
  std::vector<std::thread> threads;
  for (int c = 0; c < callers; ++c)
    threads.emplace_back([&, c] {
      int checks = 0;
      Interrupt interrupt(
          [&] {
            if (c != 0) return false;
            if (++checks < 3) return false;
            if (checks == 3) {  // the stop (later checks, while it unwinds, stay stopped)
              published_at_stop = table->nodes_built();
              claimed = true;
            }
            return true;
          },
          std::chrono::nanoseconds(0));
      InterruptScope scope(&interrupt);
      ThreadBudgetScope budget(1);
      if (c != 0)
        while (!claimed.load()) std::this_thread::yield();
      try {
        if (c == 0) {
          std::vector<Complex> out(everything.beta.size());
          table->stiffness(everything.beta.data(), everything.omega.data(), out.size(), out.data());
          return;
        }
        for (int i = 0; i < count; ++i) {
          const int b = (c + i) % count;
          got[c][b].resize(requests[b].beta.size());
          table->stiffness(requests[b].beta.data(), requests[b].omega.data(), requests[b].beta.size(), got[c][b].data());
        }
      } catch (const Interrupted&) {
        if (c == 0)
          stopped = true;
        else
          failure[c] = std::current_exception();
      } catch (...) {
        failure[c] = std::current_exception();
      }
    });
  for (auto& t : threads) t.join();
  CHECK(stopped.load());  // the first caller was stopped, before any block was published ...
  CHECK(published_at_stop.load() == 0);
  for (int c = 1; c < callers; ++c) {
    CHECK(!failure[c]);  // ... the others finished, with the one-thread values
    CHECK(got[c] == reference);
  }
  // Only complete blocks were published, and what the stopped caller had claimed was freed:
  // the others' batches cover every block, built bit for bit as on one thread.
  CHECK(table->built_blocks() == reference_table->built_blocks());
}

// A process that loaded another's nodes and extends their rows (a study's second worker) takes
// the rows' kappa-tables from the first (kappa_tables, load_kappa_tables) instead of building
// them: the blocks it then builds are those the first builds, bit for bit, and so are those of
// a third table that built the kappa-tables again.
TEST(blocks_built_on_loaded_kappa_tables_equal_those_on_computed_ones) {
  const auto exact = table2_ground();
  const std::vector<Request> first_requests = batches(4);
  std::vector<Request> later = first_requests;  // the same rows, other slownesses: other blocks
  for (Request& r : later)
    for (Real& b : r.beta) b *= std::pow(1.05, 30.0);
  const auto first = new_table(exact);
  one_thread(*first, first_requests);
  const auto [index, values] = first->built_blocks();
  const auto kappa = first->kappa_tables();
  CHECK(!kappa.empty());
  const auto second = new_table(exact), third = new_table(exact);
  for (const auto& table : {second.get(), third.get()}) table->load_blocks(index.data(), index.size(), values.data());
  second->load_kappa_tables(kappa);
  CHECK(second->kappa_tables().size() == kappa.size());
  CHECK(third->kappa_tables().empty());
  const auto expected = one_thread(*first, later);
  CHECK(one_thread(*second, later) == expected);
  CHECK(one_thread(*third, later) == expected);
  CHECK(second->nodes_built() == first->nodes_built() && third->nodes_built() == first->nodes_built());

  // Contents that are not the row's kappa-table are refused whole: a row out of range, another
  // row's table, an altered table.
  const auto fourth = new_table(exact);
  auto bad = kappa;
  bad.resize(1);
  bad[0].first = fourth->frequency_nodes();
  CHECK_THROWS(fourth->load_kappa_tables(bad));
  bad[0].first = kappa[0].first + 1;
  CHECK_THROWS(fourth->load_kappa_tables(bad));
  bad[0] = kappa[0];
  bad[0].second.edges.pop_back();
  CHECK_THROWS(fourth->load_kappa_tables(bad));
  bad[0] = kappa[0];
  bad[0].second.coefficients[0][3] = Complex(std::nan(""), 0.0);
  CHECK_THROWS(fourth->load_kappa_tables(bad));
  CHECK(fourth->kappa_tables().empty());
}
