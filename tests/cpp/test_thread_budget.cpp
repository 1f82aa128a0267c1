// The thread budget (railvib/thread_budget.hpp): a scope sets and restores it, and a k_G
// table builds its blocks on no more threads than the caller's budget, with the same numbers
// whatever the budget.
#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "check.hpp"
#include "table2_ground.hpp"
#include "railvib/ground/layered_ground.hpp"
#include "railvib/ground/layered_ground_under_track.hpp"
#include "railvib/ground/tabulated_ground_under_track.hpp"
#include "railvib/thread_budget.hpp"

using namespace railvib;

namespace {

// Pairs at many frequencies and slownesses of the paper's Table 2 ground: a few dozen blocks,
// so that a build has work for every thread it may use.
std::vector<Complex> build_under(std::size_t budget, std::size_t& threads_used) {
  using namespace railvib::ground;
  auto exact = table2_ground();
  std::vector<Real> slowness;
  for (int m = 0; m < 80; ++m) slowness.push_back(1e-3 * std::pow(1.05, m));
  TabulatedGroundUnderTrack table(exact, slowness, 1.0125, 2.0 * pi * 1.0, 2.0 * pi * 100.0);
  std::vector<Real> beta, omega;
  for (int j = 0; j < 6; ++j)
    for (int m = 5; m < 75; m += 16) {
      omega.push_back(2.0 * pi * (5.0 + 7.0 * j));
      beta.push_back(slowness[m] * 1.01 * omega.back());
    }
  std::vector<Complex> out(beta.size());
  ThreadBudgetScope scope(budget);
  table.stiffness(beta.data(), omega.data(), beta.size(), out.data());
  threads_used = table.build_threads();
  return out;
}

}  // namespace

TEST(thread_budget_scope_sets_and_restores) {
  const unsigned cores = std::thread::hardware_concurrency();
  const std::size_t every_core = cores > 0 ? cores : 1;
  CHECK(thread_budget() == every_core);  // no scope: every core, as the engine always did
  {
    ThreadBudgetScope outer(3);
    CHECK(thread_budget() == 3);
    {
      ThreadBudgetScope inner(0);  // 0 is taken as 1, never "no limit"
      CHECK(thread_budget() == 1);
    }
    CHECK(thread_budget() == 3);
    std::size_t seen = 0;
    std::thread([&] { seen = thread_budget(); }).join();  // per thread: a new thread has no scope
    CHECK(seen == every_core);
  }
  CHECK(thread_budget() == every_core);
}

TEST(thread_budget_bounds_a_table_build_and_leaves_its_numbers) {
  std::size_t one = 0, three = 0;
  const std::vector<Complex> serial = build_under(1, one);
  const std::vector<Complex> parallel = build_under(3, three);
  CHECK(one == 1);  // a one-thread caller's build stays on its thread
  CHECK(three >= 2 && three <= 3);  // dozens of blocks: more than one thread, never more than the budget
  CHECK(serial.size() == parallel.size());
  for (std::size_t i = 0; i < serial.size(); ++i) CHECK(serial[i] == parallel[i]);  // bit for bit
}
