#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/interrupt.hpp>

#include "bindings.hpp"

namespace py = pybind11;

namespace lookahead::python {

void bind_errors(py::module_& m) {
  // Every lookahead::Error is misuse (a bad argument, option, map or file), so
  // its Python face is a ValueError: `except ValueError` catches it, and
  // `except lookahead.Error` catches only ours. The message is what() unchanged.
  py::register_exception<Error>(m, "Error", PyExc_ValueError);
  // A long call stopped by Ctrl-C (interrupt.hpp) ends as KeyboardInterrupt.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    }
  });
}

}  // namespace lookahead::python
