// Bindings of the track, its ground and the moving-load integrals: thin, keyword arguments,
// GIL released around the C++ work (interruptible: Ctrl-C stops it), numpy arrays in and out.
#include <atomic>
#include <exception>
#include <memory>
#include <optional>
#include <tuple>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "interruptible.hpp"
#include "railvib/thread_budget.hpp"
#include "numpy_pairs.hpp"
#include "railvib/ground/ground_under_track.hpp"
#include "railvib/ground/winkler_foundation.hpp"
#include "railvib/moving_load/moving_load_fft.hpp"
#include "railvib/track/track_ground_coupling.hpp"

namespace py = pybind11;
using railvib::Complex;
using railvib::Real;
using railvib::ground::GroundUnderTrack;
using railvib::ground::WinklerFoundation;
using namespace railvib::track;
using namespace railvib::moving_load;

namespace {

using railvib::bindings::length_of;
using railvib::bindings::RealArray;
using ComplexArray = py::array_t<Complex, py::array::c_style | py::array::forcecast>;

// out[i] from call(beta, omega, n, out) over equally long 1D arrays, GIL released.
template <class Call>
py::array_t<Complex> pairwise(const RealArray& beta, const RealArray& omega, Call call) {
  return railvib::bindings::pairwise(beta, "beta", omega, "omega", call);
}

// nodes: [{"beams": [(EI, m, eta), ...], "mass": m}, ...]; springs: [(k, eta, m), ...]
TrackStack make_stack(const std::vector<py::dict>& nodes, const std::vector<std::tuple<Real, Real, Real>>& springs) {
  std::vector<StackNode> n;
  for (const auto& d : nodes) {
    StackNode node;
    for (const auto& b : d["beams"].cast<std::vector<std::tuple<Real, Real, Real>>>())
      node.beams.push_back(EulerBeam{std::get<0>(b), std::get<1>(b), std::get<2>(b)});
    node.mass = d["mass"].cast<Real>();
    n.push_back(std::move(node));
  }
  std::vector<StackSpring> s;
  for (const auto& t : springs) s.push_back(StackSpring{std::get<0>(t), std::get<1>(t), std::get<2>(t)});
  return TrackStack(std::move(n), std::move(s));
}

IntegrationOptions options_from(Real tolerance, std::optional<Real> step, std::optional<std::size_t> size,
                                std::size_t max_size, bool two_level = true) {
  IntegrationOptions o;
  o.tolerance = tolerance;
  o.max_size = max_size;
  o.two_level = two_level;
  if (step.has_value() != size.has_value()) throw std::invalid_argument("grid needs both step and size");
  if (step) o.grid = WavenumberGrid{*step, *size};
  return o;
}

// One report per load frequency, as arrays.
struct Reports {
  std::vector<Real> step, range, scale, step_error, range_error, outer_step, reach;
  std::vector<std::size_t> size, outer_size;
  std::vector<char> converged;  // not vector<bool>: threads write neighbouring elements
  explicit Reports(std::size_t n)
      : step(n), range(n), scale(n), step_error(n), range_error(n), outer_step(n), reach(n), size(n), outer_size(n),
        converged(n) {}
  void set(std::size_t i, const IntegrationReport& r) {
    step[i] = r.grid.step;
    size[i] = r.grid.size;
    range[i] = std::max(r.grid.range(), r.outer.range());  // the two-level rule's outer part reaches further
    outer_step[i] = r.outer.step;
    outer_size[i] = r.outer.size;
    reach[i] = r.reach;
    scale[i] = r.scale;
    step_error[i] = r.step_error;
    range_error[i] = r.range_error;
    converged[i] = r.converged;
  }
  py::dict to_dict() const {
    py::dict d;
    d["step"] = py::array_t<Real>(step.size(), step.data());
    d["size"] = py::array_t<std::size_t>(size.size(), size.data());
    d["range"] = py::array_t<Real>(range.size(), range.data());
    d["scale"] = py::array_t<Real>(scale.size(), scale.data());
    d["step_error"] = py::array_t<Real>(step_error.size(), step_error.data());
    d["range_error"] = py::array_t<Real>(range_error.size(), range_error.data());
    d["outer_step"] = py::array_t<Real>(outer_step.size(), outer_step.data());
    d["outer_size"] = py::array_t<std::size_t>(outer_size.size(), outer_size.data());
    d["reach"] = py::array_t<Real>(reach.size(), reach.data());
    d["converged"] = py::cast(std::vector<bool>(converged.begin(), converged.end()));
    return d;
  }
};

// Receptances at points for each load frequency: values and errors (n_Omega, n_xi). With
// threads > 1 (and OpenMP) the frequencies run in parallel: the engine's calls are const and
// allocate their own scratch, but the ground's methods must then be safe to call concurrently.
template <class Call>
py::tuple at_points(const RealArray& Omega, const RealArray& xi, int threads, Call call) {
  const std::size_t nw = length_of(Omega, "Omega"), nx = length_of(xi, "xi");
  if (threads < 1) throw std::invalid_argument("threads must be >= 1");
  py::array_t<Complex> values({nw, nx});
  py::array_t<Real> errors({nw, nx});
  Reports reports(nw);
  const Real* w = Omega.data();
  const Real* x = xi.data();
  Complex* v = values.mutable_data();
  Real* e = errors.mutable_data();
  railvib::bindings::interruptible([&] {
    std::exception_ptr failure;
    std::atomic<bool> failed{false};
    railvib::Interrupt* const interrupt = railvib::current_interrupt();
    railvib::count_work(railvib::WorkUnit::load_frequencies, nw, 0);
    const auto count = static_cast<std::ptrdiff_t>(nw);
#pragma omp parallel for num_threads(threads) schedule(dynamic) if (threads > 1)
    for (std::ptrdiff_t i = 0; i < count; ++i) {
      if (failed.load(std::memory_order_relaxed)) continue;  // an OpenMP loop cannot break: skip the rest
      railvib::InterruptScope scope(interrupt);                // the OpenMP threads see the caller's
      railvib::ThreadBudgetScope budget(static_cast<std::size_t>(threads));  // a table build shares the call's threads
      try {
        const auto k = static_cast<std::size_t>(i);
        reports.set(k, call(w[k], x, nx, v + k * nx, e + k * nx));
        railvib::count_work(railvib::WorkUnit::load_frequencies, 0, 1);
      } catch (...) {
#pragma omp critical(railvib_failure)
        if (!failure) failure = std::current_exception();
        failed.store(true, std::memory_order_relaxed);
      }
    }
    if (failure) std::rethrow_exception(failure);
  });
  return py::make_tuple(values, errors, reports.to_dict());
}

py::tuple line_out(const ResponseLine& line) {
  Reports r(1);
  r.set(0, line.report);
  return py::make_tuple(py::array_t<Real>(line.xi.size(), line.xi.data()),
                        py::array_t<Complex>(line.values.size(), line.values.data()),
                        py::array_t<Real>(line.errors.size(), line.errors.data()), r.to_dict());
}

}  // namespace

void register_track(py::module_& m) {
  py::class_<GroundUnderTrack, std::shared_ptr<GroundUnderTrack>>(m, "GroundUnderTrack")
      .def(
          "stiffness",
          [](const GroundUnderTrack& g, const RealArray& beta, const RealArray& omega) {
            return pairwise(beta, omega, [&](const Real* b, const Real* w, std::size_t n, Complex* o) {
              g.stiffness(b, w, n, o);
            });
          },
          py::arg("beta"), py::arg("omega"), "k_G(beta [rad/m], omega [rad/s]) [N/m^2], elementwise")
      .def(
          "displacement",
          [](const GroundUnderTrack& g, const RealArray& beta, const RealArray& omega, Real y) {
            return pairwise(beta, omega, [&](const Real* b, const Real* w, std::size_t n, Complex* o) {
              g.displacement(b, w, n, y, o);
            });
          },
          py::arg("beta"), py::arg("omega"), py::arg("y"), "H(beta, y, omega) per unit line force, elementwise");

  py::class_<WinklerFoundation, GroundUnderTrack, std::shared_ptr<WinklerFoundation>>(m, "WinklerFoundation")
      .def(py::init<Real, Real>(), py::arg("stiffness"), py::arg("damping"),
           "stiffness [N/m^2] > 0, damping [N s/m^2] >= 0: k_G = stiffness + i omega damping");

  py::class_<MovingLoad>(m, "TrackGround")
      .def(py::init([](const std::vector<py::dict>& nodes, const std::vector<std::tuple<Real, Real, Real>>& springs,
                       std::shared_ptr<GroundUnderTrack> ground) {
             return MovingLoad(std::make_shared<TrackGroundCoupling>(make_stack(nodes, springs), std::move(ground)));
           }),
           py::arg("nodes"), py::arg("springs"), py::arg("ground"),
           "nodes: [{'beams': [(EI, m, eta)], 'mass': m}] from the rail down; springs: [(k, eta, m)] between them")
      .def(
          "condense",
          [](const MovingLoad& ml, const RealArray& beta, const RealArray& omega) {
            const std::size_t n = length_of(beta, "beta");
            if (length_of(omega, "omega") != n) throw std::invalid_argument("beta and omega must be equally long");
            py::array_t<Complex> kr(n), tg(n);
            const Real* b = beta.data();
            const Real* w = omega.data();
            Complex* k = kr.mutable_data();
            Complex* t = tg.mutable_data();
            railvib::bindings::interruptible([&] { ml.coupling().condense(b, w, n, k, t); });
            return py::make_tuple(kr, tg);
          },
          py::arg("beta"), py::arg("omega"), "(K_R [N/m^2], T_G [-]) at pairs (beta [rad/m], omega [rad/s])")
      .def(
          "condense_on",
          [](const MovingLoad& ml, const RealArray& beta, const RealArray& omega, const ComplexArray& ground_stiffness) {
            const std::size_t n = length_of(beta, "beta");
            if (length_of(omega, "omega") != n || length_of(ground_stiffness, "ground_stiffness") != n)
              throw std::invalid_argument("beta, omega and ground_stiffness must be equally long");
            py::array_t<Complex> kr(n), tg(n);
            const Real* b = beta.data();
            const Real* w = omega.data();
            const Complex* g = ground_stiffness.data();
            Complex* k = kr.mutable_data();
            Complex* t = tg.mutable_data();
            {
              py::gil_scoped_release release;
              for (std::size_t i = 0; i < n; ++i) {
                const auto c = ml.coupling().track().condense(b[i], w[i], g[i]);
                k[i] = c.rail_stiffness;
                t[i] = c.ground_force;
              }
            }
            return py::make_tuple(kr, tg);
          },
          py::arg("beta"), py::arg("omega"), py::arg("ground_stiffness"),
          "(K_R [N/m^2], T_G [-]) at pairs (beta, omega) on a given k_G [N/m^2] (no ground call)")
      .def(
          "ground_displacement",
          [](const MovingLoad& ml, const RealArray& beta, const RealArray& omega, Real y) {
            return pairwise(beta, omega, [&](const Real* b, const Real* w, std::size_t n, Complex* o) {
              ml.coupling().ground_displacement(b, w, n, y, o);
            });
          },
          py::arg("beta"), py::arg("omega"), py::arg("y"), "U = T_G H [m^2/N] at pairs (beta, omega), offset y [m]")
      .def(
          "assemble",
          [](const MovingLoad& ml, Real beta, Real omega, Complex ground_stiffness) {
            const Eigen::MatrixXcd A = ml.coupling().track().assemble(beta, omega, ground_stiffness);
            py::array_t<Complex> out({A.rows(), A.cols()});
            auto r = out.mutable_unchecked<2>();
            for (Eigen::Index i = 0; i < A.rows(); ++i)
              for (Eigen::Index j = 0; j < A.cols(); ++j) r(i, j) = A(i, j);
            return out;
          },
          py::arg("beta"), py::arg("omega"), py::arg("ground_stiffness"),
          "the uncondensed n x n dynamic stiffness [N/m^2] with k_G on the last diagonal")
      .def("characteristic_wavenumber", &MovingLoad::characteristic_wavenumber, py::arg("Omega"), py::arg("speed"))
      .def(
          "rail_receptance",
          [](const MovingLoad& ml, const RealArray& Omega, Real speed, const RealArray& xi, Real tolerance,
             std::optional<Real> step, std::optional<std::size_t> size, std::size_t max_size, int threads,
             bool two_level) {
            const IntegrationOptions o = options_from(tolerance, step, size, max_size, two_level);
            return at_points(Omega, xi, threads, [&](Real w, const Real* x, std::size_t n, Complex* v, Real* e) {
              return ml.rail_receptance(w, speed, x, n, v, e, o);
            });
          },
          py::arg("Omega"), py::arg("speed"), py::arg("xi"), py::arg("tolerance"), py::arg("step") = py::none(),
          py::arg("size") = py::none(), py::arg("max_size") = std::size_t(1) << 22, py::arg("threads") = 1,
          py::arg("two_level") = true,
          "w_R(xi) [m/N] for load angular frequencies Omega [rad/s] at speed [m/s]: (values, errors, report)")
      .def(
          "ground_receptance",
          [](const MovingLoad& ml, const RealArray& Omega, Real speed, const RealArray& xi, Real y, Real tolerance,
             std::optional<Real> step, std::optional<std::size_t> size, std::size_t max_size, int threads,
             bool two_level) {
            const IntegrationOptions o = options_from(tolerance, step, size, max_size, two_level);
            return at_points(Omega, xi, threads, [&](Real w, const Real* x, std::size_t n, Complex* v, Real* e) {
              return ml.ground_receptance(w, speed, y, x, n, v, e, o);
            });
          },
          py::arg("Omega"), py::arg("speed"), py::arg("xi"), py::arg("y"), py::arg("tolerance"),
          py::arg("step") = py::none(), py::arg("size") = py::none(), py::arg("max_size") = std::size_t(1) << 22,
          py::arg("threads") = 1, py::arg("two_level") = true,
          "w_G(xi, y) [m/N]: (values, errors, report)")
      .def(
          "rail_line",
          [](const MovingLoad& ml, Real Omega, Real speed, Real half_length, Real max_spacing, Real tolerance,
             std::optional<Real> step, std::optional<std::size_t> size, std::size_t max_size) {
            const IntegrationOptions o = options_from(tolerance, step, size, max_size);
            const ResponseLine line = railvib::bindings::interruptible(
                [&] { return ml.rail_line(Omega, speed, half_length, max_spacing, o); });
            return line_out(line);
          },
          py::arg("Omega"), py::arg("speed"), py::arg("half_length"), py::arg("max_spacing"), py::arg("tolerance"),
          py::arg("step") = py::none(), py::arg("size") = py::none(), py::arg("max_size") = std::size_t(1) << 22,
          "w_R on the FFT grid, |xi| <= half_length: (xi, values, errors, report)")
      .def(
          "ground_line",
          [](const MovingLoad& ml, Real Omega, Real speed, Real y, Real half_length, Real max_spacing, Real tolerance,
             std::optional<Real> step, std::optional<std::size_t> size, std::size_t max_size) {
            const IntegrationOptions o = options_from(tolerance, step, size, max_size);
            const ResponseLine line = railvib::bindings::interruptible(
                [&] { return ml.ground_line(Omega, speed, y, half_length, max_spacing, o); });
            return line_out(line);
          },
          py::arg("Omega"), py::arg("speed"), py::arg("y"), py::arg("half_length"), py::arg("max_spacing"),
          py::arg("tolerance"), py::arg("step") = py::none(), py::arg("size") = py::none(),
          py::arg("max_size") = std::size_t(1) << 22, "w_G(., y) on the FFT grid: (xi, values, errors, report)");
}
