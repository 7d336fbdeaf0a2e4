// tribodem.Run: a run into a run folder, the same object the command line drives (run/run.hpp),
// so the module and `tribodem run` write the same files. The steps run with the GIL released;
// a callback, if given, is called with the GIL held every `every` steps.
#include <algorithm>
#include <csignal>
#include <cstdint>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"

namespace tribo::py {

Run &PyRun::get() {
  if (busy) throw std::runtime_error("the run is advancing in another thread: one call at a time");
  return *run;
}

namespace {

RunOptions options(const std::filesystem::path &out, bool overwrite, int threads, bool quiet, bool progress,
                   std::int64_t checkpoint_at_step) {
  if (threads < 0) throw Error(fmt::format("threads = {}: give 1 or more, or 0 for the default", threads));
  RunOptions o;
  o.out = out;
  o.overwrite = overwrite;
  o.threads = threads;
  o.quiet = quiet;
  o.progress = progress;
  o.checkpoint_at_step = checkpoint_at_step;
  return o;
}

// fn(run) with the GIL released and the run marked busy.
template <typename Fn>
auto unlocked(PyRun &r, Fn &&fn) {
  Run &run = r.get();
  r.busy = true;
  struct Done {
    PyRun &r;
    ~Done() { r.busy = false; }
  } done{r};
  pyb::gil_scoped_release release;
  return fn(run);
}

// A Ctrl-C while stepping stops the run as SIGINT stops `tribodem run` (a checkpoint written);
// Python then sees KeyboardInterrupt.
void raise_if_interrupted(const Run &run) {
  if (run.over() && run.exit_code() == 128 + SIGINT) {
    PyErr_SetString(PyExc_KeyboardInterrupt, "the run stopped at Ctrl-C, with a checkpoint to resume from");
    throw pyb::error_already_set();
  }
}

// `steps` more steps (at most to the end), in stretches of `every` with callback(self) after each;
// a callback that returns False ends the advance there. True while steps are left.
bool advance_steps(const pyb::object &self, std::int64_t steps, const std::optional<pyb::function> &callback,
                   std::int64_t every) {
  PyRun &r = self.cast<PyRun &>();
  if (every < 0) throw Error(fmt::format("every = {}: give 1 or more steps", every));
  const std::int64_t stretch = callback && every > 0 ? every : std::max<std::int64_t>(steps, 0);
  std::int64_t left = std::max<std::int64_t>(steps, 0);
  bool more = true;
  do {
    const std::int64_t n = std::min(stretch, left);
    more = unlocked(r, [n](Run &run) { return run.advance(n); });
    left -= n;
    raise_if_interrupted(*r.run);
    if (callback) {
      const pyb::object answer = (*callback)(self);
      if (!answer.is_none() && !answer.cast<bool>()) break;
    }
    if (PyErr_CheckSignals() != 0) throw pyb::error_already_set();
  } while (more && left > 0);
  return more;
}

std::int64_t steps_for(const Run &run, std::optional<std::int64_t> steps, std::optional<double> time,
                       std::optional<double> until) {
  const int given = steps.has_value() + time.has_value() + until.has_value();
  if (given > 1) throw Error("advance: give one of steps, time and until");
  if (steps) return *steps;
  if (time) return run.steps_to(run.simulation().time() + *time);
  if (until) return run.steps_to(*until);
  return run.total_steps();  // to the end
}

const char *kAdvanceDoc =
    "Advances by `steps` steps, by `time` seconds or until the simulated time `until` (s) (none: to the end),\n"
    "never past the run's end, writing the outputs and checkpoints due. With `callback`, calls\n"
    "callback(run) every `every` steps (default: once, at the end); a callback returning False stops\n"
    "the advance there. Settles first if settle() was not called. Returns True while steps are left.\n"
    "The GIL is released while stepping.";

}  // namespace

void bind_run(pyb::module_ &m) {
  pyb::class_<PyRun>(m, "Run", "A run into a run folder, as `tribodem run` makes it.")
      .def(pyb::init([](const Scenario &sc, const std::filesystem::path &out, bool overwrite, int threads, bool quiet,
                        bool progress, std::int64_t checkpoint_at_step) {
             const RunOptions o = options(out, overwrite, threads, quiet, progress, checkpoint_at_step);
             pyb::gil_scoped_release release;
             return PyRun{std::make_unique<Run>(sc, o)};
           }),
           pyb::arg("scenario"), pyb::arg("out"), pyb::kw_only(), pyb::arg("overwrite") = false, pyb::arg("threads") = 0,
           pyb::arg("quiet") = true, pyb::arg("progress") = false, pyb::arg("checkpoint_at_step") = -1,
           "A new run of `scenario` into the folder `out` (made; it must be empty unless overwrite).")
      .def_static("resume", [](const std::filesystem::path &dir, int threads, bool quiet, bool progress,
                               std::int64_t checkpoint_at_step) {
             const RunOptions o = options(dir, false, threads, quiet, progress, checkpoint_at_step);
             pyb::gil_scoped_release release;
             return PyRun{Run::resume(dir, o)};
           },
           pyb::arg("folder"), pyb::kw_only(), pyb::arg("threads") = 0, pyb::arg("quiet") = true,
           pyb::arg("progress") = false, pyb::arg("checkpoint_at_step") = -1,
           "Continues the run in `folder` from its checkpoint: the same files as an uninterrupted run.")
      .def("settle", [](PyRun &r) { return unlocked(r, [](Run &run) { return run.settle(); }); },
           "Lets the bed settle (placement.settle). False when a signal stopped it.")
      .def("advance", [](const pyb::object &self, std::optional<std::int64_t> steps, std::optional<double> time,
                         std::optional<double> until, std::optional<pyb::function> callback, std::int64_t every) {
             return advance_steps(self, steps_for(self.cast<PyRun &>().get(), steps, time, until), callback, every);
           },
           pyb::arg("steps") = pyb::none(), pyb::kw_only(), pyb::arg("time") = pyb::none(),
           pyb::arg("until") = pyb::none(), pyb::arg("callback") = pyb::none(), pyb::arg("every") = 0, kAdvanceDoc)
      .def("checkpoint", [](PyRun &r) { unlocked(r, [](Run &run) { run.checkpoint(); }); },
           "Writes a checkpoint now (Run.resume continues from it); the run goes on.")
      .def("finish", [](PyRun &r) { return unlocked(r, [](Run &run) { return run.finish(); }); },
           "The steps left, then the end (run.json \"completed\"). Returns the exit code, as the command line's.")
      .def_property_readonly("over", [](PyRun &r) { return r.get().over(); })
      .def_property_readonly("exit_code", [](PyRun &r) -> std::optional<int> {
        const Run &run = r.get();
        return run.over() ? std::optional<int>(run.exit_code()) : std::nullopt;
      })
      .def_property_readonly("folder", [](PyRun &r) { return r.get().folder(); }, "the run folder")
      .def_property_readonly("time", [](PyRun &r) { return r.get().simulation().time(); }, "simulated time (s)")
      .def_property_readonly("dt", [](PyRun &r) { return r.get().simulation().dt(); }, "time step (s)")
      .def_property_readonly("step", [](PyRun &r) { return r.get().simulation().steps_done(); }, "steps done")
      .def_property_readonly("total_steps", [](PyRun &r) { return r.get().total_steps(); })
      .def_property_readonly("scenario", [](PyRun &r) { return r.get().scenario(); }, "a copy of the run's scenario");
}

}  // namespace tribo::py
