// The particles of a Run as numpy arrays, one row per particle in storage order (the order
// of `ids`; in one process that is the internal numbering, fixed for the whole run).
//
// Each array is a read-only view of the simulation's own storage, not a copy: its base object
// is the Run, which it keeps alive. It is valid until the run next steps (advance, settle,
// finish, checkpoint, a setter): a step may move or reallocate the storage. Keep a value
// past that with numpy.array(run.positions) (a copy).
#include <cstdint>
#include <vector>

#include <fmt/format.h>
#include <pybind11/numpy.h>

#include "bindings.hpp"

namespace tribo::py {
namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 rows are read as 3 doubles");

const Particles &particles(PyRun &r, std::size_t &n) {
  const Simulation &sim = r.get().simulation();
  n = sim.owned();
  return sim.particles();
}

template <typename T>
pyb::array view(const pyb::object &self, const T *data, std::vector<pyb::ssize_t> shape, std::vector<pyb::ssize_t> strides) {
  pyb::array a(pyb::dtype::of<T>(), std::move(shape), std::move(strides), data, self);
  a.attr("setflags")(pyb::arg("write") = false);
  return a;
}

template <typename T>
pyb::array column(const pyb::object &self, const std::vector<T> Particles::*field) {
  std::size_t n = 0;
  const Particles &p = particles(self.cast<PyRun &>(), n);
  return view(self, (p.*field).data(), {static_cast<pyb::ssize_t>(n)}, {static_cast<pyb::ssize_t>(sizeof(T))});
}

pyb::array rows(const pyb::object &self, const std::vector<Vec3> Particles::*field) {
  std::size_t n = 0;
  const Particles &p = particles(self.cast<PyRun &>(), n);
  return view(self, reinterpret_cast<const double *>((p.*field).data()), {static_cast<pyb::ssize_t>(n), 3},
              {static_cast<pyb::ssize_t>(sizeof(Vec3)), static_cast<pyb::ssize_t>(sizeof(double))});
}

// `a` as n values (or n rows of 3), or an Error naming what it should be.
template <typename Array>
void check_shape(const Array &a, std::size_t n, int columns, const char *what) {
  const bool ok = columns == 0 ? a.ndim() == 1 && a.shape(0) == static_cast<pyb::ssize_t>(n)
                               : a.ndim() == 2 && a.shape(0) == static_cast<pyb::ssize_t>(n) && a.shape(1) == columns;
  if (!ok)
    throw Error(fmt::format("{}: want an array of shape ({}{}), one row per particle", what, n, columns ? ", 3" : ","));
}

using Doubles = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>;

void set_charges(PyRun &r, const Doubles &q) {
  Simulation &sim = r.get().simulation();
  check_shape(q, sim.owned(), 0, "set_charges");
  sim.set_charges(q.data());
}

void set_velocities(PyRun &r, const Doubles &v) {
  Simulation &sim = r.get().simulation();
  check_shape(v, sim.owned(), 3, "set_velocities");
  std::vector<Vec3> rows(sim.owned());
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = {v.at(i, 0), v.at(i, 1), v.at(i, 2)};
  sim.set_velocities(rows.data());
}

}  // namespace

void bind_state(pyb::module_ &m) {
  auto run = pyb::reinterpret_borrow<pyb::class_<PyRun>>(m.attr("Run"));
  const char *lifetime = " (read-only view, valid until the run next steps; numpy.array() copies it)";
  run.def_property_readonly("positions", [](const pyb::object &s) { return rows(s, &Particles::x); },
                            (std::string("(n, 3) float64, m") + lifetime).c_str())
      .def_property_readonly("velocities", [](const pyb::object &s) { return rows(s, &Particles::v); },
                             (std::string("(n, 3) float64, m/s") + lifetime).c_str())
      .def_property_readonly("angular_velocities", [](const pyb::object &s) { return rows(s, &Particles::w); },
                             (std::string("(n, 3) float64, rad/s") + lifetime).c_str())
      .def_property_readonly("radii", [](const pyb::object &s) { return column(s, &Particles::radius); },
                             (std::string("(n,) float64, m") + lifetime).c_str())
      .def_property_readonly("masses", [](const pyb::object &s) { return column(s, &Particles::mass); },
                             (std::string("(n,) float64, kg") + lifetime).c_str())
      .def_property_readonly("charges", [](const pyb::object &s) { return column(s, &Particles::charge); },
                             (std::string("(n,) float64, C") + lifetime).c_str())
      .def_property_readonly("species", [](const pyb::object &s) { return column(s, &Particles::species); },
                             (std::string("(n,) int32, the species' index in the scenario") + lifetime).c_str())
      .def_property_readonly("ids", [](const pyb::object &s) { return column(s, &Particles::label); },
                             (std::string("(n,) int64, the ids the output files show") + lifetime).c_str())
      .def_property_readonly("particles", [](PyRun &r) { return r.get().simulation().owned(); }, "particle count")
      .def("set_charges", &set_charges, pyb::arg("charges"),
           "Sets every particle's charge (C), in the arrays' order; the charge accounts take the change.")
      .def("set_velocities", &set_velocities, pyb::arg("velocities"),
           "Sets every particle's velocity (m/s), an (n, 3) array in the arrays' order.");
}

}  // namespace tribo::py
