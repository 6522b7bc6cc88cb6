#pragma once
// The areas of the extension module `lookahead._lookahead`, one file each;
// module.cpp calls them in order (errors first: later areas raise them).

#include <pybind11/pybind11.h>

namespace lookahead {
class Environment;
}

namespace lookahead::python {

void bind_errors(pybind11::module_& m);
void bind_worlds(pybind11::module_& m);
void bind_mpc(pybind11::module_& m);
void bind_solvers(pybind11::module_& m);
void bind_dyna(pybind11::module_& m);
void bind_lab(pybind11::module_& m);
void bind_search(pybind11::module_& m);
void bind_muzero(pybind11::module_& m);

/// The C++ world (with its time limit) of a `_lookahead.World`; TypeError
/// for anything else. Valid while the World lives.
const Environment& world_environment(pybind11::handle world);

}  // namespace lookahead::python
