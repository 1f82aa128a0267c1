// Bindings of the thin-layer method: a model per frequency, G by modal superposition.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "railvib/ground/thin_layer_method.hpp"

namespace py = pybind11;
using railvib::Complex;
using railvib::Real;
using namespace railvib::ground;

namespace {

using RealArray = py::array_t<Real, py::array::c_style | py::array::forcecast>;

ThinLayerModel make_model(const LayeredGround& ground, Real omega, int element_order, Real sublayers_per_wavelength,
                          Real max_wavenumber, Real evanescent_reach, Real halfspace_buffer, Real pml_depth,
                          Real pml_stretch, int max_sublayers, Real pml_reach, Real pml_density) {
  SublayerRule rule;
  rule.element_order = element_order;
  rule.sublayers_per_wavelength = sublayers_per_wavelength;
  rule.max_wavenumber = max_wavenumber;
  rule.evanescent_reach = evanescent_reach;
  rule.halfspace_buffer = halfspace_buffer;
  rule.pml_depth = pml_depth;
  rule.pml_stretch = pml_stretch;
  rule.max_sublayers = max_sublayers;
  rule.pml_reach = pml_reach;
  rule.pml_density = pml_density;
  py::gil_scoped_release release;
  return ThinLayerModel(ground, omega, rule);
}

}  // namespace

void register_thin_layer(py::module_& m) {
  const SublayerRule defaults;
  py::class_<ThinLayerModel>(m, "ThinLayerModel")
      .def(py::init(&make_model), py::arg("ground"), py::arg("omega"), py::arg("element_order") = defaults.element_order,
           py::arg("sublayers_per_wavelength") = defaults.sublayers_per_wavelength,
           py::arg("max_wavenumber") = defaults.max_wavenumber,
           py::arg("evanescent_reach") = defaults.evanescent_reach,
           py::arg("halfspace_buffer") = defaults.halfspace_buffer, py::arg("pml_depth") = defaults.pml_depth,
           py::arg("pml_stretch") = defaults.pml_stretch,
           py::arg("max_sublayers") = defaults.max_sublayers, py::arg("pml_reach") = defaults.pml_reach,
           py::arg("pml_density") = defaults.pml_density,
           "Thin-layer model of a _core.LayeredGround at omega [rad/s]; the modes are computed here")
      .def(
          "surface_compliance",
          [](const ThinLayerModel& model, const RealArray& kappa) {
            if (kappa.ndim() != 1) throw std::invalid_argument("kappa must be a 1D array");
            const auto n = kappa.shape(0);
            py::array_t<Complex> out(n);
            const Real* k = kappa.data();
            Complex* o = out.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) o[i] = model.surface_compliance(k[i]);
            }
            return out;
          },
          py::arg("kappa"), "G(kappa [rad/m]) [m^3/N] by modal superposition, elementwise")
      .def("surface_flexibility", &ThinLayerModel::surface_flexibility, py::arg("kappa"),
           "2x2 surface flexibility, dofs (u_x / i, u_z) [m^3/N]")
      .def("dynamic_stiffness", &ThinLayerModel::dynamic_stiffness, py::arg("kappa"),
           "assembled A kappa^2 + B kappa + G - omega^2 M, dofs (U_0..U_n-1, W_0..W_n-1)")
      .def_property_readonly("omega", &ThinLayerModel::omega)
      .def_property_readonly("nodes", &ThinLayerModel::nodes)
      .def_property_readonly("modal_error", &ThinLayerModel::modal_error)
      .def_property_readonly("squared_wavenumbers", &ThinLayerModel::squared_wavenumbers)
      .def_property_readonly("modal_wavenumbers", &ThinLayerModel::modal_wavenumbers)
      .def_property_readonly("surface_residues", &ThinLayerModel::surface_residues)
      .def_property_readonly("pml_fraction", &ThinLayerModel::pml_fraction)
      .def_property_readonly("surface_share", &ThinLayerModel::surface_share)
      .def_property_readonly("sublayer_thicknesses",
                             [](const ThinLayerModel& model) {
                               Eigen::VectorXcd h(model.sublayers().size());
                               for (std::size_t i = 0; i < model.sublayers().size(); ++i) h(i) = model.sublayers()[i].thickness;
                               return h;
                             })
      .def_property_readonly("sublayer_top_depths",
                             [](const ThinLayerModel& model) {
                               Eigen::VectorXd z(model.sublayers().size());
                               for (std::size_t i = 0; i < model.sublayers().size(); ++i) z(i) = model.sublayers()[i].top_depth;
                               return z;
                             })
      .def_property_readonly("sublayer_in_pml", [](const ThinLayerModel& model) {
        std::vector<bool> flags;
        for (const auto& s : model.sublayers()) flags.push_back(s.pml);
        return flags;
      });
}
