// tribo::Error as the Python exception tribodem.Error (a RuntimeError), with where in the
// input it comes from: e.file, e.line, e.column (None when unknown), e.key ("" when none)
// and e.message (without the place); str(e) is the whole message, as the command line says it.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "core/error.hpp"

namespace tribo::py {
namespace {

pyb::object or_none(int n) { return n > 0 ? pyb::object(pyb::int_(n)) : pyb::object(pyb::none()); }

void raise(const pyb::handle &type, const Error &e) {
  pyb::object err = type(e.what());
  const SourcePlace &p = e.place();
  err.attr("message") = e.message();
  err.attr("file") = p.file.empty() ? pyb::object(pyb::none()) : pyb::object(pyb::str(p.file));
  err.attr("line") = or_none(p.line);
  err.attr("column") = or_none(p.column);
  err.attr("key") = e.key();
  PyErr_SetObject(type.ptr(), err.ptr());
}

}  // namespace

void bind_errors(pyb::module_ &m) {
  static pyb::exception<Error> type(m, "Error", PyExc_RuntimeError);
  type.doc() = "An input or run error of tribodem, with the file, line, column and key it concerns.";
  pyb::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error &e) {
      raise(type, e);
    }
  });
}

}  // namespace tribo::py
