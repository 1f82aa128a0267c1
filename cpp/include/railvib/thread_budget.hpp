#pragma once
/// @file thread_budget.hpp
/// @brief How many threads a call's own parallel work may use: the caller's budget.
///
/// Some work the engine starts on its own, not at the caller's request: a k_G table builds
/// its missing blocks in parallel the first time an evaluation needs them. Left to itself it
/// would take every core (std::thread::hardware_concurrency), whatever the caller asked. That
/// is wrong when the caller has already shared the cores out: a prediction asked to run on
/// one thread, or one of several worker processes of a study, each given one core. Two such
/// processes building blocks at once then ran four threads on two cores, and a "one-thread"
/// baseline was in fact parallel for its table.
///
/// So the caller states its budget with a ThreadBudgetScope on the thread that calls the
/// engine (and on every thread it starts for the same call, as the bindings do for their
/// OpenMP loops); parallel work started from there uses at most thread_budget() threads.
/// Without a scope the budget is every core, as before. The numbers never depend on it: the
/// work is split into the same items whatever the thread count.

#include <cstddef>
#include <thread>

namespace railvib {

namespace detail {
inline std::size_t& thread_budget_slot() noexcept {
  thread_local std::size_t budget = 0;  // 0: no scope installed
  return budget;
}
}  // namespace detail

/// @brief The threads parallel work started on this thread may use (>= 1): the installed
/// budget, or every core without one.
inline std::size_t thread_budget() noexcept {
  const std::size_t installed = detail::thread_budget_slot();
  if (installed > 0) return installed;
  const unsigned cores = std::thread::hardware_concurrency();  // 0 when unknown
  return cores > 0 ? cores : 1;
}

/// @brief Sets the calling thread's budget for its lifetime (threads >= 1; 0 is taken as 1).
class ThreadBudgetScope {
 public:
  explicit ThreadBudgetScope(std::size_t threads) noexcept : previous_(detail::thread_budget_slot()) {
    detail::thread_budget_slot() = threads > 0 ? threads : 1;
  }
  ~ThreadBudgetScope() { detail::thread_budget_slot() = previous_; }
  ThreadBudgetScope(const ThreadBudgetScope&) = delete;
  ThreadBudgetScope& operator=(const ThreadBudgetScope&) = delete;

 private:
  std::size_t previous_;
};

}  // namespace railvib
