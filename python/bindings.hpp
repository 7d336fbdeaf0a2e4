// The parts of the Python module tribodem, one function per concept, each adding its
// classes and functions to the module (module.cpp calls them in order).
#pragma once
#include <memory>

#include <pybind11/pybind11.h>

#include "run/run.hpp"

namespace tribo::py {

namespace pyb = pybind11;

// A Run as Python holds it: `busy` while it steps with the GIL released, so that a call from
// another Python thread meanwhile is refused instead of racing it.
struct PyRun {
  std::unique_ptr<Run> run;
  bool busy = false;
  Run &get();  // the run, or a Python RuntimeError while busy
};

void bind_errors(pyb::module_ &m);    // tribodem.Error, with the file, line and key
void bind_scenario(pyb::module_ &m);  // Scenario, load_scenario, scenario_from_dict, check
void bind_run(pyb::module_ &m);       // Run: settle, advance, checkpoint, resume, finish
void bind_state(pyb::module_ &m);     // Run's particle arrays (numpy) and their setters

}  // namespace tribo::py
