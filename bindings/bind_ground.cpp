// Bindings of the layered-ground engine: thin, keyword arguments, GIL released.
#include <optional>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "numpy_pairs.hpp"
#include "railvib/ground/batched_compliance.hpp"
#include "railvib/ground/layered_ground.hpp"

namespace py = pybind11;
using railvib::Complex;
using railvib::Real;
using namespace railvib::ground;

namespace {

using railvib::bindings::RealArray;

Material material_from(const py::dict& d) {
  return Material{d["young_modulus"].cast<Real>(), d["poisson_ratio"].cast<Real>(), d["density"].cast<Real>(),
                  d["loss_factor"].cast<Real>()};
}

LayeredGround make_ground(const std::vector<py::dict>& layers, const std::optional<py::dict>& halfspace) {
  std::vector<Layer> stack;
  for (const auto& d : layers) stack.push_back(Layer{material_from(d), d["thickness"].cast<Real>()});
  std::optional<Material> below;
  if (halfspace) below = material_from(*halfspace);
  return LayeredGround(std::move(stack), below);
}

}  // namespace

void register_ground(py::module_& m) {
  py::class_<LayeredGround>(m, "LayeredGround")
      .def(py::init(&make_ground), py::arg("layers"), py::arg("halfspace"),
           "layers: list of dicts (thickness, young_modulus, poisson_ratio, density, loss_factor);"
           " halfspace: dict without thickness, or None for a rigid base")
      .def(
          "surface_compliance",
          [](const LayeredGround& g, const RealArray& kappa, const RealArray& omega) {
            return railvib::bindings::pairwise(kappa, "kappa", omega, "omega", [&](const Real* k, const Real* w, std::size_t n, Complex* o) {
              // Runs of equal omega (a kappa-table at one frequency) are evaluated as one batch;
              // runs shorter than a lane pack, where the batch would mostly compute padding,
              // by the scalar path.
              std::size_t i = 0;
              while (i < n) {
                std::size_t end = i + 1;
                while (end < n && w[end] == w[i]) ++end;
                if (end - i >= static_cast<std::size_t>(railvib::detail::lanes)) {
                  BatchedCompliance(g, w[i]).evaluate(k + i, end - i, o + i);
                } else {
                  const LayeredGround::AtFrequency at = g.at_frequency(w[i]);
                  for (std::size_t j = i; j < end; ++j) o[j] = at.surface_compliance(k[j]);
                }
                i = end;
              }
            });
          },
          py::arg("kappa"), py::arg("omega"),
          "G(kappa [rad/m], omega [rad/s]) [m^3/N], elementwise; +inf at kappa = omega = 0 over a half-space")
      .def(
          "surface_stiffness",
          [](const LayeredGround& g, Real kappa, Real omega) {
            const auto K = g.surface_stiffness(kappa, omega);
            py::array_t<Complex> out({2, 2});
            auto r = out.mutable_unchecked<2>();
            for (int i = 0; i < 2; ++i)
              for (int j = 0; j < 2; ++j) r(i, j) = K(i, j);
            return out;
          },
          py::arg("kappa"), py::arg("omega"),
          "2x2 surface dynamic stiffness, dofs (u_x / i, u_z) [N/m^3]");
}
