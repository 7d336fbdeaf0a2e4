// The compiled part of the Python package tribodem (python/tribodem/__init__.py imports it).
#include "bindings.hpp"

PYBIND11_MODULE(_tribodem, m) {
  m.doc() = "tribodem's scenarios, runs and particle state (the package tribodem wraps it)";
  m.attr("__version__") = TRIBODEM_VERSION;
  tribo::py::bind_errors(m);
  tribo::py::bind_scenario(m);
  tribo::py::bind_run(m);
  tribo::py::bind_state(m);
}
