// Bindings of the integrals across the track width and of the grounds under a track: thin,
// keyword arguments, GIL released around the C++ work (interruptible), numpy arrays in and out. Their base
// class GroundUnderTrack is bound in bind_track.cpp, so register_track() runs first.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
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

template <class T>
using Array = py::array_t<T, py::array::c_style | py::array::forcecast>;

// Kappa-tables as flat arrays (numpy in, numpy out): per table its row, panel count, scaled
// flag, evaluations and scalars (omega, tolerance, dense_end, relative_error, tail_error,
// tail_constant real and imaginary); all tables' edges (panels + 1 each), coefficients
// (panels x (degree + 1)) and error bounds (panels) one after the other.
using KappaTables = std::vector<std::pair<std::size_t, ComplianceTable::Content>>;
constexpr py::ssize_t kappa_table_scalars = 7;

py::dict kappa_tables_to_arrays(const KappaTables& tables) {
  const auto n = static_cast<py::ssize_t>(tables.size());
  py::ssize_t panels = 0;
  for (const auto& t : tables) panels += static_cast<py::ssize_t>(t.second.coefficients.size());
  Array<std::int64_t> rows(n), counts(n), evaluations(n);
  Array<bool> scaled(n);
  Array<Real> scalars({n, kappa_table_scalars}), edges(panels + n), errors(panels);
  Array<Complex> coefficients({panels, static_cast<py::ssize_t>(ComplianceTable::degree + 1)});
  Real* e = edges.mutable_data();
  Real* r = errors.mutable_data();
  Complex* c = coefficients.mutable_data();
  for (py::ssize_t q = 0; q < n; ++q) {
    const auto& [row, t] = tables[static_cast<std::size_t>(q)];
    rows.mutable_data()[q] = static_cast<std::int64_t>(row);
    counts.mutable_data()[q] = static_cast<std::int64_t>(t.coefficients.size());
    evaluations.mutable_data()[q] = static_cast<std::int64_t>(t.evaluations);
    scaled.mutable_data()[q] = t.scaled;
    const Real values[kappa_table_scalars] = {t.omega, t.tolerance, t.dense_end, t.relative_error, t.tail_error,
                                              t.tail_constant.real(), t.tail_constant.imag()};
    std::copy(values, values + kappa_table_scalars, scalars.mutable_data() + q * kappa_table_scalars);
    e = std::copy(t.edges.begin(), t.edges.end(), e);
    r = std::copy(t.error.begin(), t.error.end(), r);
    for (const auto& panel : t.coefficients) c = std::copy(panel.begin(), panel.end(), c);
  }
  py::dict out;
  out["rows"] = rows;
  out["panels"] = counts;
  out["scaled"] = scaled;
  out["evaluations"] = evaluations;
  out["scalars"] = scalars;
  out["edges"] = edges;
  out["coefficients"] = coefficients;
  out["errors"] = errors;
  return out;
}

KappaTables kappa_tables_from_arrays(const Array<std::int64_t>& rows, const Array<std::int64_t>& panels,
                                     const Array<bool>& scaled, const Array<std::int64_t>& evaluations,
                                     const Array<Real>& scalars, const Array<Real>& edges,
                                     const Array<Complex>& coefficients, const Array<Real>& errors) {
  const py::ssize_t n = rows.ndim() == 1 ? rows.shape(0) : -1;
  constexpr py::ssize_t width = ComplianceTable::degree + 1;
  bool valid = n >= 0 && panels.ndim() == 1 && panels.shape(0) == n && scaled.ndim() == 1 && scaled.shape(0) == n &&
               evaluations.ndim() == 1 && evaluations.shape(0) == n && scalars.ndim() == 2 &&
               scalars.shape(0) == n && scalars.shape(1) == kappa_table_scalars && edges.ndim() == 1 &&
               coefficients.ndim() == 2 && coefficients.shape(1) == width && errors.ndim() == 1 &&
               errors.shape(0) == coefficients.shape(0);
  py::ssize_t total = 0;
  for (py::ssize_t q = 0; valid && q < n; ++q) {
    valid = rows.data()[q] >= 0 && panels.data()[q] > 0 && evaluations.data()[q] >= 0;
    total += valid ? panels.data()[q] : 0;
  }
  if (!valid || total != coefficients.shape(0) || edges.shape(0) != total + n)
    throw std::invalid_argument("load_kappa_tables needs the arrays of kappa_tables(), of consistent sizes");
  KappaTables out(static_cast<std::size_t>(n));
  const Real* e = edges.data();
  const Real* r = errors.data();
  const Complex* c = coefficients.data();
  for (py::ssize_t q = 0; q < n; ++q) {
    auto& [row, t] = out[static_cast<std::size_t>(q)];
    const auto count = static_cast<std::size_t>(panels.data()[q]);
    const Real* s = scalars.data() + q * kappa_table_scalars;
    row = static_cast<std::size_t>(rows.data()[q]);
    t.omega = s[0];
    t.tolerance = s[1];
    t.dense_end = s[2];
    t.relative_error = s[3];
    t.tail_error = s[4];
    t.tail_constant = Complex(s[5], s[6]);
    t.scaled = scaled.data()[q];
    t.evaluations = static_cast<std::size_t>(evaluations.data()[q]);
    t.edges.assign(e, e + count + 1);
    t.error.assign(r, r + count);
    t.coefficients.resize(count);
    for (auto& panel : t.coefficients) {
      std::copy(c, c + width, panel.begin());
      c += width;
    }
    e += count + 1;
    r += count;
  }
  return out;
}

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
          "kappa_tables", [](const TabulatedGroundUnderTrack& g) { return kappa_tables_to_arrays(g.kappa_tables()); },
          "the kappa-tables of the rows with blocks still to build, for saving: a dict of arrays (rows, panels, "
          "scaled, evaluations, scalars, edges, coefficients, errors)")
      .def(
          "load_kappa_tables",
          [](TabulatedGroundUnderTrack& g, const Array<std::int64_t>& rows, const Array<std::int64_t>& panels,
             const Array<bool>& scaled, const Array<std::int64_t>& evaluations, const Array<Real>& scalars,
             const Array<Real>& edges, const Array<Complex>& coefficients, const Array<Real>& errors) {
            KappaTables tables =
                kappa_tables_from_arrays(rows, panels, scaled, evaluations, scalars, edges, coefficients, errors);
            py::gil_scoped_release release;
            g.load_kappa_tables(std::move(tables));
          },
          py::arg("rows"), py::arg("panels"), py::arg("scaled"), py::arg("evaluations"), py::arg("scalars"),
          py::arg("edges"), py::arg("coefficients"), py::arg("errors"),
          "kappa-tables saved by kappa_tables() (same ground, width, tolerance, grids), for the rows that have none")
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
