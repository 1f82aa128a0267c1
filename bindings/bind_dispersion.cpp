// Bindings of the dispersion analysis: thin, keyword arguments, GIL released.
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "railvib/ground/dispersion.hpp"

namespace py = pybind11;
using railvib::Real;
using namespace railvib::ground;

namespace {
using RealArray = py::array_t<Real, py::array::c_style | py::array::forcecast>;
}  // namespace

void register_dispersion(py::module_& m) {
  m.def(
      "dispersion_curves",
      [](const LayeredGround& ground, const RealArray& omega, int n_modes, Real tolerance) {
        if (omega.ndim() != 1) throw std::invalid_argument("omega must be a 1D array");
        const std::vector<Real> w(omega.data(), omega.data() + omega.shape(0));
        DispersionCurves curves;
        {
          py::gil_scoped_release release;
          curves = dispersion_curves(ground, w, n_modes, tolerance);
        }
        const auto n = static_cast<py::ssize_t>(w.size());
        py::array_t<Real> velocity({n, static_cast<py::ssize_t>(n_modes)});
        auto v = velocity.mutable_unchecked<2>();
        for (py::ssize_t i = 0; i < n; ++i)
          for (int j = 0; j < n_modes; ++j) v(i, j) = curves.phase_velocity(i, j);
        py::array_t<int> count(n);
        std::copy(curves.mode_count.begin(), curves.mode_count.end(), count.mutable_data());
        py::array_t<Real> cut_on(n_modes);
        std::copy(curves.cut_on.begin(), curves.cut_on.end(), cut_on.mutable_data());
        return py::make_tuple(velocity, count, cut_on, curves.evaluations);
      },
      py::arg("ground"), py::arg("omega"), py::arg("n_modes"), py::arg("tolerance"),
      "(phase_velocity (n, n_modes) [m/s] NaN where absent, mode_count (n,), cut_on (n_modes,) [rad/s],"
      " evaluations) of the undamped ground at omega [rad/s]");
  m.def(
      "dispersion_secular",
      [](const LayeredGround& ground, Real kappa, Real omega) {
        const SecularFunction secular(ground);
        if (!(omega > 0.0) || !std::isfinite(omega)) throw std::invalid_argument("omega must be finite and > 0");
        if (!(kappa >= secular.trapped_wavenumber_bound(omega)) || !std::isfinite(kappa))
          throw std::invalid_argument("wavenumber must be finite and >= omega / c_S of the half-space (trapped range)");
        const SecularValue v = secular(kappa, omega);
        return py::make_tuple(v.count, v.sign, v.log_abs);
      },
      py::arg("ground"), py::arg("kappa"), py::arg("omega"),
      "(count, sign, log_abs): the number of modes at kappa below omega and det of the sublayered global stiffness");
}
