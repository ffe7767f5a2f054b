// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The Python classes of concrete agents: their boxes, and to_bytes / from_bytes / save / load for
// those whose C++ agent has them.
#pragma once

#include <memory>
#include <string>
#include <utility>

#include <pybind11/pybind11.h>

#include "access.hpp"
#include "contracts.hpp"

namespace lara::python {

namespace py = pybind11;

inline constexpr const char* kAgent = "the agent";

/// to_bytes, from_bytes, save and load of the agent class `cls` (boxes of type Box, whose get()
/// is the C++ agent). With `picklable`, also the __reduce_ex__ that lets pickle use the class's
/// own __getstate__ / __setstate__; without, lara.Agent's refusal to pickle stays.
template <class Box, class Cls>
void def_agent_io(Cls& cls, const char* to_bytes_doc, const char* from_bytes_doc, bool picklable = true) {
  cls.def("to_bytes", [](const Box& b) {
        std::string bytes;
        {
          ReadAccess access(b.access_lock(), kAgent);
          bytes = b.get().to_bytes();
        }
        return py::bytes(bytes);
      }, to_bytes_doc)
      .def("from_bytes", [](Box& b, const py::bytes& data) {
        const std::string bytes = data.cast<std::string>();
        WriteAccess access(b.access_lock(), kAgent);
        b.get().from_bytes(bytes);
      }, py::arg("data"), from_bytes_doc)
      .def("save", [](const Box& b, const std::string& path) {
        ReadAccess access(b.access_lock(), kAgent);
        b.get().save(path);
      }, py::arg("path"), "Write to_bytes() atomically to a file.")
      .def("load", [](Box& b, const std::string& path) {
        WriteAccess access(b.access_lock(), kAgent);
        b.get().load(path);
      }, py::arg("path"),
           "from_bytes() of a file; RuntimeError (agent unchanged) when it is missing, corrupt, of another kind "
           "or shape.");
  if (!picklable) return;
  // lara.Agent's __reduce_ex__ refuses to pickle; these classes pickle through their own
  // __getstate__ / __setstate__ (and so copy.copy and copy.deepcopy work too). Protocols >= 2
  // only, as for every pybind11 pickle (0 and 1 cannot allocate a pybind11 instance).
  cls.def("__reduce_ex__", [](py::object self, int protocol) {
    return py::module_::import("builtins").attr("object").attr("__reduce_ex__")(self, protocol);
  }, py::arg("protocol"));
}

/// The Python object of `agent` as the class of Box (a subclass of lara.Agent).
template <class Box>
py::object boxed(std::unique_ptr<Agent> agent, BoxSpace observations, BoxSpace actions) {
  auto box = std::make_unique<Box>();
  box->agent = std::move(agent);
  box->observations = std::move(observations);
  box->actions = std::move(actions);
  return py::cast(std::move(box));
}

}  // namespace lara::python
