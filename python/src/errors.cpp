// Python bindings: the library's typed errors as Python exceptions.
#include "convert.hpp"

namespace hddcal::python {

void register_errors(py::module_& m) {
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<ArgumentError> argument(m, "ArgumentError", error.ptr());
  static py::exception<SolverError> solver(m, "SolverError", error.ptr());
  static py::exception<ObservabilityError> observability(m, "ObservabilityError", error.ptr());
  static py::exception<InputError> input(m, "InputError", error.ptr());
  static py::exception<InconsistentError> inconsistent(m, "InconsistentError", error.ptr());
  error.doc() = "Base of every error hddcal raises.";
  argument.doc() = "An invalid argument or option (not a data problem).";
  solver.doc() = "The numerical solver failed (no convergence, non-finite cost).";
  observability.doc() = "The recording cannot determine a parameter; the message names it.";
  inconsistent.doc() = "The inputs contradict each other or their model beyond their sigma; no answer is given.";
  input.doc() = "Bad input data. Attributes: file, line, column (1-based; 0 = not applicable), message.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object exc = py::handle(input.ptr())(e.what());
      exc.attr("file") = e.file(), exc.attr("line") = e.line(), exc.attr("column") = e.column();
      exc.attr("message") = e.message();
      PyErr_SetObject(input.ptr(), exc.ptr());
    } catch (const ObservabilityError& e) {
      observability(e.what());
    } catch (const InconsistentError& e) {
      inconsistent(e.what());
    } catch (const SolverError& e) {
      solver(e.what());
    } catch (const ArgumentError& e) {
      argument(e.what());
    } catch (const Error& e) {
      error(e.what());
    }
  });
}

}  // namespace hddcal::python
