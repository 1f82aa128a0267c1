// railvib._core: the private compiled engine. One register_<area>() per binding file.
#include <pybind11/pybind11.h>

namespace py = pybind11;

void register_ground(py::module_& m);
void register_dispersion(py::module_& m);
void register_track(py::module_& m);
void register_strip_load(py::module_& m);
void register_thin_layer(py::module_& m);
void register_vehicle(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "railvib's compiled engine (private: use the railvib package)";
  register_ground(m);
  register_dispersion(m);
  register_track(m);
  register_strip_load(m);
  register_thin_layer(m);
  register_vehicle(m);
}
