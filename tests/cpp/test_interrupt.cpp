// The cancellation hook (railvib/interrupt.hpp): a stop requested before or during a
// computation ends it with railvib::Interrupted, the poll runs only on the owner thread, and
// a k_G table's block build, on worker threads, stops and leaves the table unchanged.
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "check.hpp"
#include "table2_ground.hpp"
#include "railvib/ground/layered_ground.hpp"
#include "railvib/ground/layered_ground_under_track.hpp"
#include "railvib/ground/tabulated_ground_under_track.hpp"
#include "railvib/ground/winkler_foundation.hpp"
#include "railvib/interrupt.hpp"
#include "railvib/moving_load/moving_load_fft.hpp"

using namespace railvib;

TEST(interrupt_without_scope_is_a_no_op) {
  check_interrupt();  // nothing installed: returns
  count_work(WorkUnit::table_blocks, 3, 1);
  CHECK(current_interrupt() == nullptr);
}

TEST(interrupt_requested_stops_a_moving_load_line) {
  track::TrackStack stack({track::StackNode{{track::EulerBeam{1.26e7, 120.0, 0.01}}, 0.0}}, {});
  moving_load::MovingLoad ml(std::make_shared<track::TrackGroundCoupling>(
      stack, std::make_shared<ground::WinklerFoundation>(1e8, 1e5)));
  Interrupt interrupt;
  InterruptScope scope(&interrupt);
  const Real xi = 0.0;
  Complex w;
  ml.rail_receptance(2.0 * pi * 10.0, 30.0, &xi, 1, &w, nullptr);  // runs: nothing requested
  interrupt.request();
  CHECK_THROWS(ml.rail_receptance(2.0 * pi * 10.0, 30.0, &xi, 1, &w, nullptr));
}

TEST(interrupt_poll_runs_on_the_owner_and_stops_table_blocks) {
  auto exact = table2_ground();
  std::vector<Real> slowness;
  for (int m = 0; m < 200; ++m) slowness.push_back(1e-4 * std::pow(1.05, m));
  ground::TabulatedGroundUnderTrack table(exact, slowness, 1.0125, 2.0 * pi * 1.0, 2.0 * pi * 100.0);
  std::atomic<int> polls{0};
  const auto owner = std::this_thread::get_id();
  std::atomic<bool> foreign{false};
  // Stops at the first poll after 30 ms: the build of many blocks takes far longer.
  const auto start = std::chrono::steady_clock::now();
  Interrupt interrupt(
      [&] {
        ++polls;
        if (std::this_thread::get_id() != owner) foreign = true;
        return std::chrono::steady_clock::now() - start > std::chrono::milliseconds(30);
      },
      std::chrono::milliseconds(5));
  InterruptScope scope(&interrupt);
  // Pairs at many frequencies and slownesses: hundreds of blocks to build.
  std::vector<Real> beta, omega;
  for (int j = 0; j < 40; ++j)
    for (int m = 10; m < 190; m += 16) {
      omega.push_back(2.0 * pi * (2.0 + 2.0 * j) * (1.0 + 1e-3 * m));
      beta.push_back(slowness[m] * omega.back());
    }
  std::vector<Complex> out(beta.size());
  CHECK_THROWS(table.stiffness(beta.data(), omega.data(), beta.size(), out.data()));
  CHECK(polls.load() >= 1);
  CHECK(!foreign.load());
  // stopped in the rows' kappa-tables or among the blocks: never all of them
  CHECK(interrupt.done(WorkUnit::table_blocks) <= interrupt.planned(WorkUnit::table_blocks));
  CHECK(table.nodes_built() == 0);  // nothing half-built was published
}

TEST(interrupt_counts_the_blocks_of_a_table) {
  auto exact = table2_ground();
  std::vector<Real> slowness;
  for (int m = 0; m < 40; ++m) slowness.push_back(1e-3 * std::pow(1.05, m));
  ground::TabulatedGroundUnderTrack table(exact, slowness, 1.0125, 2.0 * pi * 1.0, 2.0 * pi * 100.0);
  Interrupt interrupt;
  InterruptScope scope(&interrupt);
  const Real omega[2] = {2.0 * pi * 10.0, 2.0 * pi * 10.5}, beta[2] = {slowness[20] * omega[0], slowness[20] * omega[1]};
  Complex out[2];
  table.stiffness(beta, omega, 2, out);
  CHECK(interrupt.planned(WorkUnit::table_blocks) > 0);
  CHECK(interrupt.done(WorkUnit::table_blocks) == interrupt.planned(WorkUnit::table_blocks));
  CHECK(table.nodes_built() == ground::TabulatedGroundUnderTrack::block * interrupt.done(WorkUnit::table_blocks));
}
