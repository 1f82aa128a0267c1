#pragma once
/// @file tabulated_ground_under_track.hpp
/// @brief k_G(beta, omega) of a layered ground under a track, tabulated (as H = 1/k_G) for
/// moving loads.
///
/// Why. A moving-load line samples the ground at omega = Omega - beta c: every wavenumber has
/// its own frequency, so LayeredGroundUnderTrack, whose cost is one kappa-table of G per
/// distinct |omega| (a few ms), pays that for each of the thousands of samples of every line
/// (~10 s a line). But k_G does not depend on the speed or on Omega: one table over
/// (beta, omega) serves every line, every load frequency and every speed.
///
/// The grid. The centreline displacement H = H(beta, 0, omega) = 1/k_G (even in beta;
/// conjugate in omega) is stored at the slownesses s_m = beta / omega (m = 0..M, given by the
/// caller, increasing) of the rows omega_j = omega_min r_w^j (j = 0..J), node (m, j) at
/// beta = s_m omega_j; it is interpolated by 4x4-point Lagrange polynomials in (ln s,
/// ln omega), and k_G = 1 / H_interpolated.
///
/// Why H and not k_G. H is the integral of G across the width: bounded, and smooth on the
/// scale the damping sets. k_G = 1/H has near-poles where H passes close to zero (the
/// strip's displacement cancels between radiated waves: at beta = 0.287 rad/m, |k_G| goes
/// from 2e10 to 8e10 N/m^2 between 47.5 and 47.6 Hz on the Table 2 ground), and interpolating
/// k_G there was up to 120 % off (38 % of rows between 40 and 200 Hz had errors > 1e-3).
/// Interpolating H keeps the error small against the neighbourhood's |H|; where |H| is
/// small, k_G is huge and in series with a ballast or pad spring hardly matters.
///
/// Why slowness. The features of H are the ground's waves smeared across the track width:
/// ridges at the slownesses of its guided modes, branch points and Rayleigh waves, each
/// about eta/2 wide in ln s with hysteretic damping eta, all inside a band [1/c_fast,
/// 1/c_slow] of slownesses, and moving with omega only as the modes disperse (a dispersive
/// mode is down to about eta/2 wide in ln omega: 5 % at 37 Hz for the Table 2 ground).
/// Outside that band H is smooth in ln s: far below it beta is far under every wavenumber
/// of the ground (H = H(0) + O(beta^2)), far above it the ground is quasi-static and H varies
/// on the scales of the track width and the layers. So the caller (python/railvib/
/// ground/under_track.py) puts fine nodes across the band and coarse ones outside; on a grid in
/// (beta, omega) the band sweeps across beta with omega and every beta needs fine nodes.
/// And the samples of a moving-load line, (beta, Omega - beta c), crowd into few slownesses
/// (s -> 1/c as |beta| grows), so they share nodes: a Mk 3 prediction at 60 m/s builds 182k
/// nodes, where the (beta, omega) grid with the same ratios built 336k.
///
/// Lazy blocks. The nodes are built in blocks of `block` consecutive slownesses of one row
/// when an interpolation stencil first reads them, and kept. A row's kappa-table (one per
/// omega_j, ~1-2 ms, as much as ~4 blocks) is kept until all its blocks exist, so that the
/// lines' many small requests on one row pay for it once. Callers on several threads (a
/// moving-load call's OpenMP threads) build the blocks they need at the same time, each block,
/// kappa-table and tail once (ensure_blocks), and a lone caller spreads a large build over
/// its thread budget.
///
/// What is not interpolated goes to the exact ground: s > s_M, |omega| < omega_min or >
/// omega_max, and every batch of two pairs or more that all share one omega (a stationary
/// load, a fixed-point spectrum: the exact ground is then cheap). Off the centreline (y != 0) H is
/// always exact. Below s_0 (beta = 0 among them: the probe every moving-load line makes at
/// beta = 0, omega = Omega) H is read at s_0: H is even in beta, H(beta) = H(0) + O((beta /
/// k)^2) with k >= omega / c_fast the smallest wavenumber of the ground, so the node at s_0
/// stands for every smaller slowness to (s_0 c_fast)^2 (the caller puts s_0 = 1.6e-9 s/m:
/// 1e-11 for c_fast up to 2 km/s); that pair otherwise cost a kappa-table (1-2 ms).
///
/// Accuracy. The interpolation error is not bounded a priori; interpolation_error() measures
/// it against the exact ground at probe points midway between nodes, and the tests assert it.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "railvib/detail/lagrange_interpolation.hpp"
#include "railvib/ground/ground_under_track.hpp"
#include "railvib/ground/layered_ground_under_track.hpp"
#include "railvib/interrupt.hpp"
#include "railvib/thread_budget.hpp"
#include "railvib/types.hpp"

namespace railvib::ground {

class TabulatedGroundUnderTrack final : public GroundUnderTrack {
 public:
  /// @param exact the ground evaluated exactly (shared, thread-safe)
  /// @param slowness the nodes s_m = beta / omega [s/m], increasing, > 0, at least 4
  /// @param omega_ratio r_w > 1 of the geometric rows
  /// @param omega_min, omega_max omega range of the table [rad/s], 0 < min < max
  /// @throws std::invalid_argument naming the offending parameter
  TabulatedGroundUnderTrack(std::shared_ptr<const LayeredGroundUnderTrack> exact, std::vector<Real> slowness,
                            Real omega_ratio, Real omega_min, Real omega_max)
      : exact_(std::move(exact)), slowness_(std::move(slowness)), omega_min_(omega_min), omega_max_(omega_max) {
    if (!exact_) throw std::invalid_argument("exact ground must not be null");
    if (slowness_.size() < 4) throw std::invalid_argument("slowness needs at least 4 nodes");
    for (std::size_t m = 0; m < slowness_.size(); ++m)
      if (!(std::isfinite(slowness_[m]) && slowness_[m] > 0.0 && (m == 0 || slowness_[m] > slowness_[m - 1] * (1.0 + 1e-12))))
        throw std::invalid_argument("slowness nodes [s/m] must be finite, > 0 and increasing");
    if (!(std::isfinite(omega_ratio) && omega_ratio > 1.0001 && omega_ratio < 2.0))
      throw std::invalid_argument("omega_ratio must be in (1.0001, 2), got " + std::to_string(omega_ratio));
    if (!(omega_min > 0.0 && std::isfinite(omega_max) && omega_max > omega_min * std::pow(omega_ratio, 3)))
      throw std::invalid_argument("omega range must satisfy 0 < min and max > min omega_ratio^3");
    log_slowness_.resize(slowness_.size());
    for (std::size_t m = 0; m < slowness_.size(); ++m) log_slowness_[m] = std::log(slowness_[m]);
    log_omega_ratio_ = std::log(omega_ratio);
    const int J = static_cast<int>(std::ceil(std::log(omega_max_ / omega_min_) / log_omega_ratio_));
    omegas_.resize(J + 1);
    for (int j = 0; j <= J; ++j) omegas_[j] = omega_min_ * std::exp(j * log_omega_ratio_);
    omega_max_ = omegas_.back();
    log_omega_min_ = std::log(omega_min_);
    slowness_denominators_.resize(4 * (slowness_.size() - 3));
    for (std::size_t m = 0; m + 3 < slowness_.size(); ++m)
      for (std::size_t a = 0; a < 4; ++a) {
        Real d = 1.0;
        for (std::size_t b = 0; b < 4; ++b)
          if (b != a) d *= log_slowness_[m + a] - log_slowness_[m + b];
        slowness_denominators_[4 * m + a] = 1.0 / d;
      }
    blocks_per_row_ = (slowness_.size() + block - 1) / block;
    blocks_.resize(omegas_.size() * blocks_per_row_);
    ready_ = std::make_unique<std::atomic<bool>[]>(blocks_.size());
    for (std::size_t k = 0; k < blocks_.size(); ++k) ready_[k].store(false, std::memory_order_relaxed);
    claimed_.assign(blocks_.size(), 0);
    integrals_.resize(omegas_.size());
    row_claimed_.assign(omegas_.size(), 0);
    tails_.resize(omegas_.size());
  }

  /// Slowness nodes per lazily built block. A stencil reads 4 consecutive slownesses, and the
  /// rest of their block is built with them: a Mk 3 prediction at 60 m/s on a new ground built
  /// 194k nodes in blocks of 16, 179k in blocks of 8 and 170k in blocks of 4, where the
  /// bookkeeping of the 42k blocks cost more than the nodes it saved.
  static constexpr std::size_t block = 8;

  const LayeredGroundUnderTrack& exact() const { return *exact_; }
  std::size_t slowness_nodes() const { return slowness_.size(); }
  std::size_t frequency_nodes() const { return omegas_.size(); }
  /// Nodes built so far (each one strip integral; plus one kappa-table per row touched).
  std::size_t nodes_built() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::size_t count = 0;
    for (const auto& b : blocks_) count += b.size();
    return count;
  }

  /// The most threads that have built this table's items at once so far (0: none built): at
  /// most the thread_budget() of the calls that built them (the callers' own threads counted).
  std::size_t build_threads() const { return build_threads_.load(std::memory_order_relaxed); }

  /// Number of blocks (rows x blocks per row); block index = row * blocks_per_row + k.
  std::size_t block_count() const { return blocks_.size(); }

  /// @brief The blocks built so far, for saving: their indices and `block` values each (the
  /// last block of a row, shorter, padded with zeros).
  std::pair<std::vector<std::size_t>, std::vector<Complex>> built_blocks() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::pair<std::vector<std::size_t>, std::vector<Complex>> out;
    for (std::size_t index = 0; index < blocks_.size(); ++index) {
      if (!ready_[index].load(std::memory_order_acquire)) continue;
      out.first.push_back(index);
      out.second.insert(out.second.end(), blocks_[index].begin(), blocks_[index].end());
      out.second.resize(out.first.size() * block, Complex(0.0));
    }
    return out;
  }

  /// @brief Blocks saved by built_blocks() of a table with the same ground, half-width,
  /// tolerance and grids (the caller's responsibility: railvib.ground.table_cache keys files
  /// by all of them); blocks already built, or being built by another thread, are kept.
  /// values: `block` per index.
  /// @throws std::invalid_argument for an index out of range or a non-finite value
  void load_blocks(const std::size_t* index, std::size_t n, const Complex* values) {
    for (std::size_t q = 0; q < n; ++q) {
      if (index[q] >= blocks_.size())
        throw std::invalid_argument("block index " + std::to_string(index[q]) + " out of range (" +
                                    std::to_string(blocks_.size()) + " blocks)");
      for (std::size_t m = 0; m < block; ++m)
        if (!std::isfinite(values[q * block + m].real()) || !std::isfinite(values[q * block + m].imag()))
          throw std::invalid_argument("block values must be finite");
    }
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t q = 0; q < n; ++q) {
      const std::size_t i = index[q];
      if (ready_[i].load(std::memory_order_relaxed) || claimed_[i]) continue;
      const std::size_t first = (i % blocks_per_row_) * block, last = std::min(first + block, slowness_.size());
      blocks_[i].assign(values + q * block, values + q * block + (last - first));
      ready_[i].store(true, std::memory_order_release);
    }
  }

  /// @brief The kappa-tables the table holds, for saving: those of the rows with blocks still
  /// to build (a row's is kept until the row is complete), as (row, content) pairs. Another
  /// process extending those rows (a study's other workers, a later run at another speed) loads
  /// them (load_kappa_tables) instead of building each again.
  std::vector<std::pair<std::size_t, ComplianceTable::Content>> kappa_tables() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::pair<std::size_t, ComplianceTable::Content>> out;
    for (std::size_t j = 0; j < integrals_.size(); ++j)
      if (integrals_[j]) out.emplace_back(j, integrals_[j]->table().content());
    return out;
  }

  /// @brief Kappa-tables saved by kappa_tables() of a table with the same ground, half-width,
  /// tolerance and grids (the caller's responsibility, as for load_blocks): installed for the
  /// rows that have none, are not complete and are not having theirs built; the others are left
  /// as they are. A block built from a loaded kappa-table is the block built from a computed one,
  /// bit for bit (the same coefficients, the same arithmetic).
  /// @throws std::invalid_argument for a row out of range or a content that is not that row's
  /// kappa-table (its omega and tolerance; ComplianceTable(Content))
  void load_kappa_tables(std::vector<std::pair<std::size_t, ComplianceTable::Content>> tables) {
    std::vector<std::pair<std::size_t, std::unique_ptr<StripLoadIntegrals>>> made;  // checked outside the lock
    made.reserve(tables.size());
    for (auto& [row, content] : tables) {
      if (row >= omegas_.size())
        throw std::invalid_argument("kappa-table row " + std::to_string(row) + " out of range (" +
                                    std::to_string(omegas_.size()) + " rows)");
      made.emplace_back(row, std::make_unique<StripLoadIntegrals>(
                                 exact_->integrals(omegas_[row], ComplianceTable(std::move(content)))));
    }
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [row, integrals] : made) {
      bool complete = true;
      for (std::size_t k = 0; k < blocks_per_row_ && complete; ++k)
        complete = ready_[row * blocks_per_row_ + k].load(std::memory_order_relaxed);
      if (integrals_[row] || row_claimed_[row] || complete) continue;
      integrals_[row] = std::move(integrals);
    }
  }

  /// k_G(beta, omega) = 1/H [N/m^2] for n pairs (0 where H is infinite, as the exact ground).
  void stiffness(const Real* beta, const Real* omega, std::size_t n, Complex* out) const override {
    centreline(beta, omega, n, out);
    for (std::size_t i = 0; i < n; ++i)
      out[i] = std::isinf(out[i].real()) ? Complex(0.0) : out[i] == 0.0 ? Complex(std::numeric_limits<Real>::infinity(), 0.0)
                                                                          : 1.0 / out[i];
  }

  /// H(beta, y, omega) [m^2/N]: interpolated on the centreline, exact off it.
  void displacement(const Real* beta, const Real* omega, std::size_t n, Real y, Complex* out) const override {
    if (y != 0.0) {
      exact_->displacement(beta, omega, n, y, out);
      return;
    }
    centreline(beta, omega, n, out);
  }

  /// @brief The largest interpolation error of H at `probes` points midway between nodes in
  /// both directions, relative to the largest |H| of the 16 nodes around each (the local
  /// scale: H may pass near zero between them), spread over the rows with omega_j in
  /// [omega_low, omega_high] [rad/s] (builds the blocks they read). Costs about one
  /// kappa-table per probe.
  Real interpolation_error(Real omega_low, Real omega_high, std::size_t probes) const {
    std::vector<Real> b, w;
    const Real j_low = std::log(std::max(omega_low, omega_min_) / omega_min_) / log_omega_ratio_;
    const Real j_high = std::log(std::min(omega_high, omega_max_) / omega_min_) / log_omega_ratio_;
    for (std::size_t p = 0; p < probes; ++p) {
      // deterministic, spread over the range: golden-ratio sequence in both indices
      const Real fj = std::fmod(0.5 + 0.6180339887498949 * p, 1.0), fm = std::fmod(0.5 + 0.7548776662466927 * p, 1.0);
      const int j = std::clamp(static_cast<int>(j_low + fj * (j_high - j_low)), 1, static_cast<int>(omegas_.size()) - 3);
      const int m = std::clamp(static_cast<int>(1 + fm * (slowness_.size() - 4)), 1, static_cast<int>(slowness_.size()) - 3);
      w.push_back(omega_min_ * std::exp((j + 0.5) * log_omega_ratio_));
      b.push_back(std::exp(0.5 * (log_slowness_[m] + log_slowness_[m + 1])) * w.back());
    }
    std::vector<Complex> exact(b.size());
    exact_->displacement(b.data(), w.data(), b.size(), 0.0, exact.data());
    std::vector<Stencil> stencils;
    for (std::size_t p = 0; p < b.size(); ++p) stencils.push_back(stencil(b[p], w[p]));
    ensure_blocks(stencils);
    Real worst = 0.0;
    for (std::size_t p = 0; p < b.size(); ++p) {
      Real scale = 0.0;
      const Complex h = interpolate(stencils[p], w[p] < 0.0, &scale);
      worst = std::max(worst, std::abs(h - exact[p]) / scale);
    }
    return worst;
  }

 private:
  bool tabulated(Real beta, Real omega) const {
    const Real w = std::abs(omega);
    if (!(w >= omega_min_ && w <= omega_max_)) return false;
    return std::abs(beta) / w <= slowness_.back();  // below s_0: read at s_0 (file comment)
  }


  /// Where a pair reads the table: the first of its 4 x 4 nodes (slowness m0, row j0) and
  /// the Lagrange weights in ln s and in the row index.
  struct Stencil {
    int m0, j0;
    Real slowness_weight[4], row_weight[4];
  };

  /// A batch of pairs at one frequency goes to the exact ground (one kappa-table serves them
  /// all: a stationary load, a fixed-point spectrum, and every batch of a stationary line, so
  /// that one line never mixes exact and interpolated values) from this size on; a lone pair
  /// (the probe every moving-load line makes at beta = 0) is interpolated where tabulated: a
  /// kappa-table costs 1-2 ms, an interpolation ~0.1 us.
  static constexpr std::size_t exact_batch = 2;

  /// The stencil of a tabulated pair (beta >= 0 or not; |omega| in the table's range).
  Stencil stencil(Real beta, Real omega) const {
    Stencil st;
    const Real log_w = std::log(std::abs(omega));
    const Real v = (log_w - log_omega_min_) / log_omega_ratio_;  // the row index, fractional
    const Real log_s = std::max(std::log(std::abs(beta)) - log_w, log_slowness_.front());  // s >= s_0
    st.j0 = stencil_base(v, static_cast<int>(omegas_.size()));
    st.m0 = slowness_base(log_s);
    // rows at integer v: w_a = prod_{b != a} (v - j0 - b) / (a - b), denominators -6, 2, -2, 6
    const Real t = v - st.j0, t0 = t, t1 = t - 1.0, t2 = t - 2.0, t3 = t - 3.0;
    st.row_weight[0] = -t1 * t2 * t3 / 6.0;
    st.row_weight[1] = t0 * t2 * t3 / 2.0;
    st.row_weight[2] = -t0 * t1 * t3 / 2.0;
    st.row_weight[3] = t0 * t1 * t2 / 6.0;
    const Real* xs = &log_slowness_[static_cast<std::size_t>(st.m0)];
    const Real* inverse = &slowness_denominators_[4 * static_cast<std::size_t>(st.m0)];
    const Real d0 = log_s - xs[0], d1 = log_s - xs[1], d2 = log_s - xs[2], d3 = log_s - xs[3];
    st.slowness_weight[0] = d1 * d2 * d3 * inverse[0];
    st.slowness_weight[1] = d0 * d2 * d3 * inverse[1];
    st.slowness_weight[2] = d0 * d1 * d3 * inverse[2];
    st.slowness_weight[3] = d0 * d1 * d2 * inverse[3];
    return st;
  }

  /// H(beta, 0, omega) for n pairs: interpolated where tabulated, else (and for a batch of
  /// exact_batch pairs or more at one frequency) exact.
  void centreline(const Real* beta, const Real* omega, std::size_t n, Complex* out) const {
    if (n == 0) return;
    if (n >= exact_batch && std::all_of(omega, omega + n, [&](Real w) { return w == omega[0]; })) {
      exact_->displacement(beta, omega, n, 0.0, out);
      return;
    }
    std::vector<std::size_t> exact_pairs, tabulated_pairs;
    std::vector<Stencil> stencils;
    tabulated_pairs.reserve(n);
    stencils.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(beta[i]) || !std::isfinite(omega[i]))
        throw std::invalid_argument("beta and omega must be finite");
      if (!tabulated(beta[i], omega[i])) {
        exact_pairs.push_back(i);
        continue;
      }
      tabulated_pairs.push_back(i);
      stencils.push_back(stencil(beta[i], omega[i]));
    }
    ensure_blocks(stencils);
    for (std::size_t t = 0; t < stencils.size(); ++t) {
      const std::size_t i = tabulated_pairs[t];
      out[i] = interpolate(stencils[t], omega[i] < 0.0);
    }
    if (!exact_pairs.empty()) {
      std::vector<Real> b(exact_pairs.size()), w(exact_pairs.size());
      std::vector<Complex> h(exact_pairs.size());
      for (std::size_t e = 0; e < exact_pairs.size(); ++e) {
        b[e] = beta[exact_pairs[e]];
        w[e] = omega[exact_pairs[e]];
      }
      exact_->displacement(b.data(), w.data(), b.size(), 0.0, h.data());
      for (std::size_t e = 0; e < exact_pairs.size(); ++e) out[exact_pairs[e]] = h[e];
    }
  }

  /// Builds every block the stencils will read.
  ///
  /// Concurrency. The callers (a moving-load call's OpenMP threads, each with its own load
  /// frequencies) ask for small, mostly different sets of blocks, many times each (a Mk 3
  /// prediction: ~650 builds of ~20 blocks and at most one new row each). So the table does
  /// not build under one lock: every item of a build -- a block, a row's kappa-table, a
  /// (row, octave) tail -- is absent, claimed by one thread (being built) or present. A
  /// caller claims the absent blocks it needs, then the absent kappa-tables and tails they
  /// need, builds what it claimed (outside the lock, on its share of the threads: a Job) and
  /// then, for what others claimed, takes items of their Jobs while any are left, else waits;
  /// threads that need different items build them at the same time, and none is built twice.
  /// The lock (mutex_) guards only this bookkeeping and the installing of finished items; the
  /// work never runs under it.
  ///
  /// No deadlock: a thread waits only for items claimed by others, and only after building
  /// every item of the same stage that it claimed itself; building a kappa-table waits for
  /// nothing, a tail only for its row's kappa-table (present before the tail is claimed),
  /// a block only for its row's kappa-table and tail; helping runs such items only. A waiting
  /// thread wakes when an item is installed or released or a Job starts, and at least every
  /// 10 ms to check the interrupt (it may be the caller's only thread that polls).
  ///
  /// Interrupts. Every item checks the interrupt before it starts (and each strip integral
  /// inside it). A stop releases the thread's unfinished claims (waiting threads then claim
  /// those items themselves, or stop too; an item it was helping with goes back to the Job's
  /// owner); its blocks are published only once all of them
  /// are built, so an interrupted build leaves the table's blocks as they were (kappa-tables
  /// and tails finished before the stop are kept, as they would be anyway).
  void ensure_blocks(const std::vector<Stencil>& stencils) const {
    std::vector<std::size_t> wanted;  // j * blocks_per_row_ + k
    for (const Stencil& st : stencils) {
      const std::size_t k0 = static_cast<std::size_t>(st.m0) / block, k1 = static_cast<std::size_t>(st.m0 + 3) / block;
      for (int j = st.j0; j < st.j0 + 4; ++j)
        for (std::size_t k = k0; k <= k1; ++k) {
          const std::size_t index = static_cast<std::size_t>(j) * blocks_per_row_ + k;
          if (!ready_[index].load(std::memory_order_acquire)) wanted.push_back(index);  // usually none
        }
    }
    if (wanted.empty()) return;
    std::sort(wanted.begin(), wanted.end());
    wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      std::vector<std::size_t> mine;  // claimed now by this thread
      std::size_t waiting = 0;        // claimed by others: kept in `wanted`
      for (std::size_t index : wanted) {
        if (ready_[index].load(std::memory_order_relaxed)) continue;  // written under the lock
        if (claimed_[index]) {
          wanted[waiting++] = index;
          continue;
        }
        claimed_[index] = 1;
        mine.push_back(index);
      }
      wanted.resize(waiting);
      if (!mine.empty()) {
        lock.unlock();
        build_claimed(mine);  // publishes them, or releases the claims and throws
        lock.lock();
      } else if (wanted.empty()) {
        return;
      } else {
        wait_for_others(lock);
      }
    }
  }

  /// Waits for items claimed by others: helps build them if their builder has items left
  /// (a Job), else sleeps until an item is installed or released (or 10 ms pass); then
  /// checks the interrupt without the lock (the owner's poll may take a caller's own lock,
  /// e.g. Python's). Returns with the lock held, for the caller to look again.
  void wait_for_others(std::unique_lock<std::mutex>& lock) const {
    for (const std::shared_ptr<Job>& job : jobs_)
      if (job->left()) {
        const std::shared_ptr<Job> helped = job;  // kept alive while this thread takes from it
        lock.unlock();
        run_items(*helped, false);
        lock.lock();
        return;
      }
    changed_.wait_for(lock, std::chrono::milliseconds(10));
    lock.unlock();
    check_interrupt();
    lock.lock();
  }

  /// Builds and publishes the blocks `mine` (sorted, claimed by this thread), with the
  /// kappa-tables and tails they need; on an exception releases the claims and rethrows.
  void build_claimed(const std::vector<std::size_t>& mine) const {
    Interrupt* const interrupt = current_interrupt();  // the blocks count there, whoever builds them
    count_work(WorkUnit::table_blocks, mine.size(), 0);
    try {
      std::vector<std::size_t> rows;  // of the blocks (sorted, as `mine`)
      for (std::size_t index : mine)
        if (rows.empty() || rows.back() != index / blocks_per_row_) rows.push_back(index / blocks_per_row_);
      // 1. The rows' kappa-tables, kept until the row is complete, so that the lines' many
      // small requests on one row pay for it once.
      obtain(
          rows, [&](std::size_t j) { return integrals_[j] != nullptr; },
          [&](std::size_t j) { return row_claimed_[j] ? false : (row_claimed_[j] = 1, true); },
          [&](std::size_t j) { row_claimed_[j] = 0; },
          [&](std::size_t j) {
            auto made = std::make_unique<StripLoadIntegrals>(exact_->integrals(omegas_[j]));
            std::lock_guard<std::mutex> guard(mutex_);
            integrals_[j] = std::move(made);
            row_claimed_[j] = 0;
          });
      // Present now, and kept while this thread holds claims on blocks of the row.
      std::vector<const StripLoadIntegrals*> table(mine.size());
      {
        std::lock_guard<std::mutex> guard(mutex_);
        for (std::size_t q = 0; q < mine.size(); ++q) table[q] = integrals_[mine[q] / blocks_per_row_].get();
      }
      // 2. The far part of a block's strip integrals is shared (StripLoadIntegrals::tail_beyond):
      // one tail per row and octave of the block's largest wavenumber (below the row's
      // dense_end() all in one), kept with the row's kappa-table, so that a node's value does not
      // depend on which blocks happened to be built together, nor by which thread.
      std::vector<std::pair<std::size_t, int>> octave(mine.size());  // (row, octave) of each block
      for (std::size_t q = 0; q < mine.size(); ++q) {
        const std::size_t j = mine[q] / blocks_per_row_;
        const std::size_t last = std::min((mine[q] % blocks_per_row_ + 1) * block, slowness_.size());
        const Real beta_max = std::max(slowness_[last - 1] * omegas_[j], table[q]->table().dense_end());
        octave[q] = {j, static_cast<int>(std::ceil(std::log2(beta_max)))};
      }
      std::vector<std::pair<std::size_t, int>> tails = octave;
      std::sort(tails.begin(), tails.end());
      tails.erase(std::unique(tails.begin(), tails.end()), tails.end());
      const Real centre = 0.0;
      obtain(
          tails,
          [&](const std::pair<std::size_t, int>& t) {
            const auto it = tails_[t.first].find(t.second);
            return it != tails_[t.first].end() && it->second != nullptr;
          },
          [&](const std::pair<std::size_t, int>& t) { return tails_[t.first].emplace(t.second, nullptr).second; },
          [&](const std::pair<std::size_t, int>& t) { tails_[t.first].erase(t.second); },
          [&](const std::pair<std::size_t, int>& t) {
            const StripLoadIntegrals* row = nullptr;
            {
              std::lock_guard<std::mutex> guard(mutex_);
              row = integrals_[t.first].get();
            }
            auto made = std::make_unique<StripLoadIntegrals::Tail>(row->tail_beyond(std::ldexp(1.0, t.second), &centre, 1));
            std::lock_guard<std::mutex> guard(mutex_);
            tails_[t.first][t.second] = std::move(made);
          });
      std::vector<const StripLoadIntegrals::Tail*> tail(mine.size());
      {
        std::lock_guard<std::mutex> guard(mutex_);
        for (std::size_t q = 0; q < mine.size(); ++q) tail[q] = tails_[octave[q].first].at(octave[q].second).get();
      }
      // 3. The blocks, published together once all are built.
      std::vector<std::vector<Complex>> built(mine.size());
      in_parallel(mine.size(), [&](std::size_t q) {
        const std::size_t j = mine[q] / blocks_per_row_, first = (mine[q] % blocks_per_row_) * block;
        const std::size_t last = std::min(first + block, slowness_.size());
        std::vector<Real> beta(last - first);
        for (std::size_t m = first; m < last; ++m) beta[m - first] = slowness_[m] * omegas_[j];
        built[q].resize(last - first);
        table[q]->evaluate_with(*tail[q], beta.data(), beta.size(), &centre, 1, built[q].data());
        if (interrupt) interrupt->count(WorkUnit::table_blocks, 0, 1);
      });
      {
        std::lock_guard<std::mutex> guard(mutex_);
        for (std::size_t q = 0; q < mine.size(); ++q) {
          blocks_[mine[q]] = std::move(built[q]);
          ready_[mine[q]].store(true, std::memory_order_release);  // after the data: readers check it first
          claimed_[mine[q]] = 0;
        }
        // A row complete: its kappa-table is no longer needed (no thread holds a claim on the
        // row, so none is using it).
        for (std::size_t j : rows) {
          bool complete = true;
          for (std::size_t k = 0; k < blocks_per_row_ && complete; ++k)
            complete = ready_[j * blocks_per_row_ + k].load(std::memory_order_relaxed);
          if (complete) {
            integrals_[j].reset();
            tails_[j].clear();
          }
        }
      }
      changed_.notify_all();
    } catch (...) {
      {
        std::lock_guard<std::mutex> guard(mutex_);
        for (std::size_t index : mine) claimed_[index] = 0;
      }
      changed_.notify_all();
      throw;
    }
  }

  /// Makes the items `keys` present: claims the absent ones (claim, under the lock: true if
  /// this thread got the item), builds those (make: builds outside the lock and installs under
  /// it, so that present() holds after), then waits for the ones claimed by others; an item
  /// whose claimer stopped is claimed again. On an exception the claims of items not made are
  /// released (release, under the lock) and it is rethrown.
  template <class Key, class Present, class Claim, class Release, class Make>
  void obtain(std::vector<Key> keys, const Present& present, const Claim& claim, const Release& release,
              const Make& make) const {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      std::vector<Key> mine;
      std::size_t waiting = 0;
      for (const Key& key : keys) {
        if (present(key)) continue;
        if (claim(key))
          mine.push_back(key);
        else
          keys[waiting++] = key;
      }
      keys.resize(waiting);
      if (mine.empty()) {
        if (keys.empty()) return;
        wait_for_others(lock);
        continue;
      }
      lock.unlock();
      std::unique_ptr<std::atomic<bool>[]> made(new std::atomic<bool>[mine.size()]);
      for (std::size_t q = 0; q < mine.size(); ++q) made[q].store(false, std::memory_order_relaxed);
      try {
        in_parallel(mine.size(), [&](std::size_t q) {
          make(mine[q]);
          made[q].store(true, std::memory_order_relaxed);
        });
      } catch (...) {
        {
          std::lock_guard<std::mutex> guard(mutex_);
          for (std::size_t q = 0; q < mine.size(); ++q)
            if (!made[q].load(std::memory_order_relaxed)) release(mine[q]);
        }
        changed_.notify_all();
        throw;
      }
      changed_.notify_all();
      lock.lock();
    }
  }

  /// Items of one thread's build (kappa-tables, tails or blocks), taken one at a time by its
  /// own threads and by threads of other callers that wait for them (wait_for_others).
  struct Job {
    Job(std::size_t n, std::function<void(std::size_t)> t) : count(n), task(std::move(t)) {}
    bool left() const { return !failed.load(std::memory_order_relaxed) && next.load(std::memory_order_relaxed) < count; }
    const std::size_t count;
    const std::function<void(std::size_t)> task;  // reads the owner's frame: only while it waits in in_parallel
    std::mutex mutex;                              // guards the rest; next and failed are also peeked at without it
    std::condition_variable settled;               // an item finished or handed back
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::size_t running = 0;                       // items taken and not finished
    std::vector<std::size_t> handed_back;          // taken by another caller's thread that was stopped
    std::exception_ptr failure;                    // the owner's first
  };

  /// Takes and runs items of `job` until none is left or it failed. Every item checks the
  /// interrupt of the running thread first. owner: a thread of the job's own caller, whose
  /// exception fails the job; another caller's thread (helping while it waits) hands the item
  /// back on an exception (its own caller stopped) and rethrows it to its caller.
  void run_items(Job& job, bool owner) const {
    const std::size_t now = building_.fetch_add(1, std::memory_order_relaxed) + 1;
    for (std::size_t seen = build_threads_.load(std::memory_order_relaxed);
         now > seen && !build_threads_.compare_exchange_weak(seen, now, std::memory_order_relaxed);) {
    }
    struct Leave {
      std::atomic<std::size_t>& building;
      ~Leave() { building.fetch_sub(1, std::memory_order_relaxed); }
    } leave{building_};
    for (;;) {
      std::size_t k;
      {
        std::lock_guard<std::mutex> guard(job.mutex);
        if (job.failed.load(std::memory_order_relaxed) || job.next.load(std::memory_order_relaxed) >= job.count) return;
        k = job.next.fetch_add(1, std::memory_order_relaxed);
        ++job.running;
      }
      try {
        check_interrupt();
        job.task(k);
      } catch (...) {
        std::lock_guard<std::mutex> guard(job.mutex);
        --job.running;
        if (owner) {
          if (!job.failure) job.failure = std::current_exception();
          job.failed.store(true, std::memory_order_relaxed);
          job.settled.notify_all();
          return;
        }
        job.handed_back.push_back(k);
        job.settled.notify_all();
        throw;
      }
      std::lock_guard<std::mutex> guard(job.mutex);
      --job.running;
      job.settled.notify_all();
    }
  }

  /// Runs task(0 .. count-1) as a Job: on this thread, on helpers of its own and on waiting
  /// threads of other callers, each taking the next item (items differ in cost: the rows'
  /// kappa-tables grow with omega). Its own threads: the caller's budget (thread_budget.hpp:
  /// every core unless the caller shared them out) less the threads already building this
  /// table (the OpenMP threads of one call share its budget), at least this one. The helpers
  /// inherit the caller's Interrupt; a stop ends the work within one item per thread, and the
  /// first exception of the caller's threads (Interrupted among them) is rethrown here once
  /// every item taken has finished (the items read this frame).
  template <class Task>
  void in_parallel(std::size_t count, const Task& task) const {
    if (count == 0) return;
    Interrupt* const interrupt = current_interrupt();
    const std::size_t budget = thread_budget(), busy = building_.load(std::memory_order_relaxed);
    const std::size_t workers = std::min(count, budget > busy ? budget - busy : std::size_t{1});
    const auto job = std::make_shared<Job>(count, std::function<void(std::size_t)>(std::cref(task)));
    {
      std::lock_guard<std::mutex> guard(mutex_);
      jobs_.push_back(job);
    }
    changed_.notify_all();  // threads waiting for this caller's items may help
    std::vector<std::thread> threads;
    for (std::size_t t = 1; t < workers; ++t)
      threads.emplace_back([&] {
        InterruptScope scope(interrupt);
        run_items(*job, true);
      });
    run_items(*job, true);
    for (auto& thread : threads) thread.join();
    {
      std::unique_lock<std::mutex> guard(job->mutex);
      for (;;) {
        if (!job->handed_back.empty() && !job->failed.load(std::memory_order_relaxed)) {
          const std::size_t k = job->handed_back.back();  // a helper's caller stopped: done here
          job->handed_back.pop_back();
          guard.unlock();
          try {
            check_interrupt();
            task(k);
          } catch (...) {
            guard.lock();
            if (!job->failure) job->failure = std::current_exception();
            job->failed.store(true, std::memory_order_relaxed);
            continue;
          }
          guard.lock();
          continue;
        }
        if (job->running == 0) break;
        job->settled.wait(guard);
      }
    }
    {
      std::lock_guard<std::mutex> guard(mutex_);
      jobs_.erase(std::find(jobs_.begin(), jobs_.end(), job));
    }
    if (job->failure) std::rethrow_exception(job->failure);
  }

  /// First node of the 4-point stencil around fractional index u on nodes 0..count-1.
  static int stencil_base(Real u, int count) {
    return std::clamp(static_cast<int>(std::floor(u)) - 1, 0, count - 4);
  }

  /// First of the 4 slowness nodes around ln s (two below, two above where possible).
  int slowness_base(Real log_s) const {
    return static_cast<int>(railvib::detail::stencil_start(log_slowness_.data(), log_slowness_.size(), log_s, 4));
  }

  /// Bicubic interpolation of H in (ln s, ln |omega|), s = beta/|omega|, on a stencil whose
  /// blocks exist (conjugated for omega < 0). scale, if not null, receives the largest |H| of
  /// the 16 nodes read.
  Complex interpolate(const Stencil& st, bool negative, Real* scale = nullptr) const {
    Complex sum = 0.0;
    const std::size_t m0 = static_cast<std::size_t>(st.m0);
    for (int a = 0; a < 4; ++a) {
      const std::size_t row = static_cast<std::size_t>(st.j0 + a) * blocks_per_row_;
      Complex along = 0.0;
      for (std::size_t c = 0; c < 4; ++c) {
        const std::size_t m = m0 + c, k = m / block;
        const Complex node = blocks_[row + k][m - k * block];
        along += st.slowness_weight[c] * node;
        if (scale) *scale = std::max(*scale, std::abs(node));
      }
      sum += st.row_weight[a] * along;
    }
    return negative ? std::conj(sum) : sum;
  }

  std::shared_ptr<const LayeredGroundUnderTrack> exact_;
  std::vector<Real> slowness_, log_slowness_;
  std::vector<Real> slowness_denominators_;  // 1 / prod_{b != a} (ln s_{m+a} - ln s_{m+b}), 4 per stencil start m
  Real log_omega_min_ = 0.0;
  Real log_omega_ratio_ = 0.0, omega_min_, omega_max_;
  std::vector<Real> omegas_;
  std::size_t blocks_per_row_ = 0;
  // The items of a build, each absent, claimed (being built by one thread) or present
  // (ensure_blocks). Guarded by mutex_, except that ready_ is also read without it.
  mutable std::vector<std::vector<Complex>> blocks_;  // row j, block k at j * blocks_per_row_ + k
  std::unique_ptr<std::atomic<bool>[]> ready_;        // block published (set under the lock, after the data)
  mutable std::vector<unsigned char> claimed_;        // block being built
  mutable std::vector<std::unique_ptr<StripLoadIntegrals>> integrals_;  // kappa-tables of incomplete rows
  mutable std::vector<unsigned char> row_claimed_;                      // kappa-table being built
  // their shared tails by octave; a null tail is being built
  mutable std::vector<std::map<int, std::unique_ptr<StripLoadIntegrals::Tail>>> tails_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;           // an item installed, or a claim released
  mutable std::vector<std::shared_ptr<Job>> jobs_;   // builds under way, that waiting threads may help
  mutable std::atomic<std::size_t> building_{0};      // threads running items now
  mutable std::atomic<std::size_t> build_threads_{0};
};

}  // namespace railvib::ground
