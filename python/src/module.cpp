// The module `dynroute._dynroute`: its exceptions and the parts bound in the other files.
#include "graph.hpp"

namespace dynroute::python {
namespace {

// The Python exception types, made once at import.
struct ErrorTypes {
  PyObject* error = nullptr;
  PyObject* invalid_argument = nullptr;
  PyObject* unknown_id = nullptr;
  PyObject* parse_error = nullptr;
};
ErrorTypes error_types;

PyObject* new_error_type(py::module_& m, const char* name, const char* doc, py::tuple bases) {
  const std::string qualified = std::string("dynroute.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;
}

// Raises `type(message)` with the given attributes set on the exception.
void raise_with(PyObject* type, const char* message,
                std::initializer_list<std::pair<const char*, py::object>> attributes) {
  py::object exception = py::reinterpret_borrow<py::object>(type)(message);
  for (const auto& [name, value] : attributes) exception.attr(name) = value;
  PyErr_SetObject(type, exception.ptr());
}

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const ParseError& e) {
    raise_with(error_types.parse_error, e.what(),
               {{"source", py::str(e.source())}, {"line", py::int_(e.line())}});
  } catch (const UnknownId& e) {
    raise_with(error_types.unknown_id, e.what(),
               {{"kind", py::str(e.kind())}, {"id", py::str(e.id())}});
  } catch (const InvalidArgument& e) {
    PyErr_SetString(error_types.invalid_argument, e.what());
  } catch (const Error& e) {
    PyErr_SetString(error_types.error, e.what());
  }
}

}  // namespace

void bind_errors(py::module_& m) {
  const py::handle runtime_error(PyExc_RuntimeError);
  const py::handle value_error(PyExc_ValueError);
  error_types.error = new_error_type(m, "Error",
                                     "Base of every error dynroute raises (a RuntimeError).\n\n"
                                     ">>> issubclass(dynroute.ParseError, dynroute.Error)\n"
                                     "True\n",
                                     py::make_tuple(runtime_error));
  const py::handle error(error_types.error);
  error_types.invalid_argument = new_error_type(
      m, "InvalidArgument",
      "A value the function cannot accept (an id out of range, a negative weight, k = 0, ...). "
      "Also a ValueError.\n\n"
      ">>> dynroute.grid(2, 2).out_arcs(4)\n"
      "Traceback (most recent call last):\n"
      "dynroute.InvalidArgument: out_arcs: node 4 is out of range [0, 4)\n",
      py::make_tuple(error, value_error));
  error_types.unknown_id = new_error_type(
      m, "UnknownId",
      "A name (SUMO edge id, ...) the network does not hold; `kind` and `id` say which.\n\n"
      ">>> try:\n"
      "...     dynroute.read_sumo_net('tiny.net.xml').node('E9')\n"
      "... except dynroute.UnknownId as e:\n"
      "...     print(e.kind, e.id, '|', e)\n"
      "edge E9 | unknown edge id 'E9'\n",
      py::make_tuple(py::handle(error_types.invalid_argument)));
  error_types.parse_error = new_error_type(
      m, "ParseError",
      "A file that cannot be read or breaks its format; `source` is the file, `line` the 1-based "
      "line (0 if the problem is the whole file).\n\n"
      ">>> try:\n"
      "...     dynroute.read_dimacs('tiny.net.xml')\n"
      "... except dynroute.ParseError as e:\n"
      "...     print(e.source, e.line)\n"
      "tiny.net.xml 1\n",
      py::make_tuple(error));
  py::register_exception_translator(&translate);
}

}  // namespace dynroute::python

PYBIND11_MODULE(_dynroute, m) {
  m.doc() =
      "dynroute's C++ core: graphs and SUMO nets, shortest paths, k shortest paths and "
      "alternatives. Import the package `dynroute`, which re-exports these names.";
  m.attr("__version__") = DYNROUTE_PYTHON_VERSION;
  dynroute::python::bind_errors(m);
  dynroute::python::bind_graph(m);
  dynroute::python::bind_search(m);
  dynroute::python::bind_road(m);
  dynroute::python::bind_traffic(m);
  dynroute::python::bind_travel_time(m);
#if defined(DYNROUTE_PYTHON_SUMO)
  dynroute::python::bind_sumo(m);
  dynroute::python::bind_decision(m);
#endif
}
