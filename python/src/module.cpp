#include <string>

#include <lookahead/dynamics/cpu.hpp>

#include "bindings.hpp"

PYBIND11_MODULE(_lookahead, m) {
  // A SIMD build (LOOKAHEAD_NATIVE) on a CPU without its instructions: an
  // ImportError that says so, before the bindings run any of them.
  if (const std::string missing = lookahead::missing_cpu_features(); !missing.empty())
    throw pybind11::import_error(std::string("lookahead was built for ") + lookahead::simd_build() +
                                 " (LOOKAHEAD_NATIVE) but this CPU lacks " + missing +
                                 "; rebuild with -DLOOKAHEAD_NATIVE=OFF");
  m.attr("simd_build") = lookahead::simd_build();
  m.doc() = "lookahead's C++ library; use the package `lookahead`, which wraps this module.";
  lookahead::python::bind_errors(m);
  lookahead::python::bind_worlds(m);
  lookahead::python::bind_mpc(m);
  lookahead::python::bind_solvers(m);
#ifdef LOOKAHEAD_HAVE_RL_TABULAR
  lookahead::python::bind_dyna(m);
#endif
#ifdef LOOKAHEAD_HAVE_RL_SEARCH
  lookahead::python::bind_search(m);
#endif
#ifdef LOOKAHEAD_HAVE_RL_MUZERO
  lookahead::python::bind_muzero(m);
#endif
#ifdef LOOKAHEAD_HAVE_LAB
  lookahead::python::bind_lab(m);
#endif
}
