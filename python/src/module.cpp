#include "bindings.hpp"

PYBIND11_MODULE(_lookahead, m) {
  m.doc() = "lookahead's C++ library; use the package `lookahead`, which wraps this module.";
  lookahead::python::bind_errors(m);
  lookahead::python::bind_worlds(m);
  lookahead::python::bind_mpc(m);
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
  lookahead::python::bind_dyna(m);
#endif
}
