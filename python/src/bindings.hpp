#pragma once
// The areas of the extension module `lookahead._lookahead`, one file each;
// module.cpp calls them in order (errors first: later areas raise them).

#include <pybind11/pybind11.h>

namespace lookahead::python {

void bind_errors(pybind11::module_& m);
void bind_worlds(pybind11::module_& m);
void bind_mpc(pybind11::module_& m);
void bind_solvers(pybind11::module_& m);
void bind_dyna(pybind11::module_& m);
void bind_lab(pybind11::module_& m);

}  // namespace lookahead::python
