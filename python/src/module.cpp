// The extension module ratsim._ratsim; python/ratsim/__init__.py is the public face.
#include "common.h"
#include "common/errors.h"
#include "ratsim/scenarios/world_setup.h"
#include "ratsim/sim/frame_log.h"

PYBIND11_MODULE(_ratsim, m) {
  namespace py = pybind11;
  m.doc() = "ratsim's C++ core (use the package ratsim)";

  // ratsim.InputError(ValueError): the CLI's bad-input errors (exit code 2) with their one-line
  // messages. Leaked on purpose: translators may run until the interpreter ends.
  static PyObject* input_error =
      py::exception<ratsim::InputError>(m, "InputError", PyExc_ValueError).release().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ratsim::InputError& e) {
      PyErr_SetString(input_error, e.what());
    } catch (const ratsim::scenarios::ScenarioError& e) {
      PyErr_SetString(input_error, e.what());
    } catch (const ratsim::sim::FrameLogError& e) {
      PyErr_SetString(input_error, e.what());
    }
  });

  ratsim::python::BindScenario(m);
  ratsim::python::BindFrames(m);
  ratsim::python::BindSlam(m);
  ratsim::python::BindScore(m);
  ratsim::python::BindRun(m);
}
