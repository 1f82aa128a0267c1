// Bindings of the integrals across the track width and of the grounds under a track: thin,
// keyword arguments, GIL released around the C++ work (interruptible), numpy arrays in and out. Their base
// class GroundUnderTrack is bound in bind_track.cpp, so register_track() runs first.
#include <cstdint>
#include <memory>
#include <string>

#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "numpy_pairs.hpp"
#include "railvib/ground/ground_under_track.hpp"
#include "railvib/ground/layered_ground_under_track.hpp"
#include "railvib/ground/tabulated_ground_under_track.hpp"
#include "railvib/ground/strip_load_integrals.hpp"

namespace py = pybind11;
using railvib::Complex;
using railvib::Real;
using namespace railvib::ground;

namespace {

using railvib::bindings::length_of;
using railvib::bindings::pairwise;
using railvib::bindings::RealArray;

}  // namespace

void register_strip_load(py::module_& m) {
  py::class_<LayeredGroundUnderTrack, GroundUnderTrack, std::shared_ptr<LayeredGroundUnderTrack>>(
      m, "LayeredGroundUnderTrack")
      .def(py::init<LayeredGround, Real, Real>(), py::arg("ground"), py::arg("half_width"), py::arg("tolerance"),
           "a LayeredGround under a track of contact half-width b [m]; tolerance: relative accuracy of H")
      .def(
          "displacement_with_error",
          [](const LayeredGroundUnderTrack& g, const RealArray& beta, const RealArray& omega, Real y) {
            const std::size_t n = length_of(beta, "beta");
            if (length_of(omega, "omega") != n) throw std::invalid_argument("beta and omega must be equally long");
            py::array_t<Complex> out(static_cast<py::ssize_t>(n));
            py::array_t<Real> error(static_cast<py::ssize_t>(n));
            const Real* b = beta.data();
            const Real* w = omega.data();
            Complex* o = out.mutable_data();
            Real* e = error.mutable_data();
            railvib::bindings::interruptible([&] { g.displacement(b, w, n, y, o, e); });
            return py::make_tuple(out, error);
          },
          py::arg("beta"), py::arg("omega"), py::arg("y"), "(H [m^2/N], error bound [m^2/N]) at pairs");

  py::class_<TabulatedGroundUnderTrack, GroundUnderTrack, std::shared_ptr<TabulatedGroundUnderTrack>>(
      m, "TabulatedGroundUnderTrack")
      .def(py::init<std::shared_ptr<const LayeredGroundUnderTrack>, std::vector<Real>, Real, Real, Real>(),
           py::arg("exact"), py::arg("slowness"), py::arg("omega_ratio"), py::arg("omega_min"), py::arg("omega_max"),
           "H = 1/k_G tabulated on slowness nodes s = beta/omega [s/m] x geometric omega rows [rad/s], for moving loads")
      .def_property_readonly("slowness_nodes", &TabulatedGroundUnderTrack::slowness_nodes)
      .def_property_readonly("frequency_nodes", &TabulatedGroundUnderTrack::frequency_nodes)
      .def_property_readonly("nodes_built", &TabulatedGroundUnderTrack::nodes_built)
      .def_property_readonly("block_count", &TabulatedGroundUnderTrack::block_count)
      .def_property_readonly_static("block_size", [](py::object) { return TabulatedGroundUnderTrack::block; })
      .def(
          "built_blocks",
          [](const TabulatedGroundUnderTrack& g) {
            auto [index, values] = g.built_blocks();
            const auto n = static_cast<py::ssize_t>(index.size());
            const auto width = static_cast<py::ssize_t>(TabulatedGroundUnderTrack::block);
            py::array_t<std::int64_t> i(n);
            py::array_t<Complex> v({n, width});
            std::copy(index.begin(), index.end(), i.mutable_data());
            std::copy(values.begin(), values.end(), v.mutable_data());
            return py::make_tuple(i, v);
          },
          "(block indices (n,), values (n, block_size)) of the nodes built so far, for saving")
      .def(
          "load_blocks",
          [](TabulatedGroundUnderTrack& g, const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& index,
             const py::array_t<Complex, py::array::c_style | py::array::forcecast>& values) {
            const auto width = static_cast<py::ssize_t>(TabulatedGroundUnderTrack::block);
            if (index.ndim() != 1 || values.ndim() != 2 || values.shape(0) != index.shape(0) || values.shape(1) != width)
              throw std::invalid_argument("load_blocks needs indices (n,) and values (n, block_size)");
            std::vector<std::size_t> i(static_cast<std::size_t>(index.shape(0)));
            for (std::size_t q = 0; q < i.size(); ++q) {
              if (index.data()[q] < 0) throw std::invalid_argument("block indices must be >= 0");
              i[q] = static_cast<std::size_t>(index.data()[q]);
            }
            py::gil_scoped_release release;
            g.load_blocks(i.data(), i.size(), values.data());
          },
          py::arg("index"), py::arg("values"), "blocks saved by built_blocks() (same ground, width, tolerance, grids)")
      .def(
          "interpolation_error",
          [](const TabulatedGroundUnderTrack& g, Real omega_low, Real omega_high, std::size_t probes) {
            return railvib::bindings::interruptible([&] { return g.interpolation_error(omega_low, omega_high, probes); });
          },
          py::arg("omega_low"), py::arg("omega_high"), py::arg("probes"),
          "largest relative error of the interpolated k_G at probe points midway between nodes");

  py::class_<StripLoadIntegrals>(m, "StripLoadIntegrals")
      .def(py::init<LayeredGround, Real, Real, Real>(), py::arg("ground"), py::arg("omega"), py::arg("half_width"),
           py::arg("tolerance"), "H(beta, y, omega) at one omega [rad/s], track contact half-width b [m]")
      .def(
          "evaluate",
          [](const StripLoadIntegrals& s, const RealArray& beta, const RealArray& offsets) {
            const std::size_t nb = length_of(beta, "beta"), ny = length_of(offsets, "offsets");
            py::array_t<Complex> H({static_cast<py::ssize_t>(nb), static_cast<py::ssize_t>(ny)});
            py::array_t<Real> error(static_cast<py::ssize_t>(nb));
            py::array_t<std::size_t> panels(static_cast<py::ssize_t>(nb));
            py::array_t<bool> converged(static_cast<py::ssize_t>(nb));
            const Real* b = beta.data();
            const Real* y = offsets.data();
            Complex* h = H.mutable_data();
            Real* e = error.mutable_data();
            std::size_t* p = panels.mutable_data();
            bool* c = converged.mutable_data();
            railvib::bindings::interruptible([&] {
              std::vector<StripLoadReport> reports(nb);
              s.evaluate_many(b, nb, y, ny, h, reports.data());
              for (std::size_t i = 0; i < nb; ++i) {
                e[i] = reports[i].error;
                p[i] = reports[i].panels;
                c[i] = reports[i].converged;
              }
            });
            return py::make_tuple(H, error, panels, converged);
          },
          py::arg("beta"), py::arg("offsets"),
          "(H (n_beta, n_offsets) [m^2/N], error bound (n_beta,) [m^2/N], panels, converged)")
      .def("is_singular", &StripLoadIntegrals::is_singular, py::arg("beta"))
      .def_property_readonly("table_panels", [](const StripLoadIntegrals& s) { return s.table().panel_count(); })
      .def_property_readonly("table_evaluations", [](const StripLoadIntegrals& s) { return s.table().evaluations(); })
      .def_property_readonly("table_relative_error", [](const StripLoadIntegrals& s) { return s.table().relative_error(); })
      .def_property_readonly("table_end", [](const StripLoadIntegrals& s) { return s.table().end(); })
      .def_property_readonly("table_edges", [](const StripLoadIntegrals& s) { return s.table().edges(); });
}
