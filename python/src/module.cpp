// The eostab Python extension `eostab._eostab` (docs/python.md): one
// bind_<area>() per area of the library, in the order the areas depend on
// each other. The package eostab/__init__.py re-exports it; eostab/_eostab.pyi
// is its typed stub (tests/python/test_stub.py keeps the two equal).
#include "common.hpp"
#include "eostab/version.hpp"

PYBIND11_MODULE(_eostab, m) {
  m.doc() = "eostab: line-of-sight stabilization control of airborne EO gimbals (the C++ engine).";
  m.attr("__version__") = eostab::version();
  eostab::python::bind_errors(m);
  eostab::python::bind_io(m);
  eostab::python::bind_sim(m);
  eostab::python::bind_analysis(m);
  eostab::python::bind_core(m);
  eostab::python::bind_report(m);
  eostab::python::bind_ident(m);
  eostab::python::bind_freq(m);
  eostab::python::bind_tune(m);
  eostab::python::bind_pareto(m);
}
