// cubist's Python module: numpy arrays in and out, the GIL released while it computes.
#include <chrono>
#include <cmath>
#include <memory>
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cubist/cubist.h>

#include "arrays.h"
#include "options.h"

namespace py = pybind11;
using namespace cubist;
using cubist::python::Controls;

namespace {

// As --stats writes them (cubist/iteration_fields.h); energy_change None at the first iteration.
py::dict record_dict(const IterationRecord& r) {
  py::dict d;
  for (const IterationField& field : iteration_fields()) {
    const double value = field.value(r);
    switch (field.kind) {
      case IterationField::Kind::integer:
        d[field.name] = static_cast<long long>(value);
        break;
      case IterationField::Kind::boolean:
        d[field.name] = value != 0.0;
        break;
      case IterationField::Kind::real:
        if (std::isfinite(value))
          d[field.name] = value;
        else
          d[field.name] = py::none();
        break;
    }
  }
  return d;
}

py::list history_list(const Stylizer& s) {
  py::list list;
  for (const IterationRecord& r : s.history()) list.append(record_dict(r));
  return list;
}

py::dict energy_dict(const EnergyTerms& e) {
  py::dict d;
  d["energy"] = e.total();
  d["arap"] = e.arap;
  d["l1"] = e.style_term;
  return d;
}

py::dict input_dict(const InputSummary& in) {
  py::dict d;
  d["vertices"] = in.vertices;
  d["faces"] = in.faces;
  d["merged"] = in.merged;
  d["collapsed_faces"] = in.collapsed_faces;
  d["pieces"] = in.pieces;
  d["non_manifold_edges"] = in.non_manifold_edges;
  d["refinement_levels"] = in.refinement_levels;
  d["solved_vertices"] = in.solved_vertices;
  return d;
}

py::dict stats_of(const MeshStylizer& m, const EnergyTerms& energy) {
  const Stylizer& s = m.solver();
  py::dict d = energy_dict(energy);
  d["iterations"] = s.iterations();
  d["converged"] = s.converged();
  d["stop_reason"] = to_string(s.stop_reason());
  d["seconds"] = s.elapsed_s();
  d["weights"] = to_string(s.weights().scheme);
  d["negative_weights"] = s.weights().negative;
  d["levels"] = static_cast<int>(s.levels().size());
  d["history"] = history_list(s);
  d["input"] = input_dict(m.summary());
  d["warnings"] = m.summary().warnings;
  return d;
}

// The library's whole pipeline, as `cubist stylize` runs it: welded and refined unless the
// keywords say otherwise.
std::unique_ptr<MeshStylizer> make_stylizer(const py::object& V_in, const py::object& F_in, const py::object& lam,
                                            const py::kwargs& keywords) {
  const Vertices V = python::vertices_from(V_in, "V");
  const Faces F = python::faces_from(F_in, "F", V.rows());
  Controls controls;
  const StylizeOptions options = python::options_from(lam, keywords, controls, V.rows());
  const VertexControls vertex_controls = python::vertex_controls(V, controls);
  py::gil_scoped_release release;
  return std::make_unique<MeshStylizer>(V, F, options, vertex_controls, controls.input);
}

// Steps until finished with the GIL released, taking it back between iterations often enough
// for Ctrl-C (or any signal Python handles) to raise at once: KeyboardInterrupt promptly, the
// solver's state intact.
void run_interruptibly(MeshStylizer& s) {
  py::gil_scoped_release release;
  auto last_check = std::chrono::steady_clock::now();
  while (!s.finished()) {
    s.step();
    if (std::chrono::steady_clock::now() - last_check < std::chrono::milliseconds(50)) continue;
    last_check = std::chrono::steady_clock::now();
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }
}

// "'a', 'b', 'c'" for the docstrings.
std::string quoted(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& name : names) list.append(list.empty() ? "'" : ", '").append(name).append("'");
  return list;
}

std::vector<std::string> style_name_strings() { return {style_names().begin(), style_names().end()}; }

// The choices each keyword takes, from the library's tables: the docstrings and cubist.CHOICES
// (which the stubs' Literal types are tested against) say the same.
py::dict choices_dict() {
  py::dict d;
  d["weights"] = choice_names(weights_choices());
  d["anchor"] = choice_names(anchor_choices());
  d["up"] = choice_names(up_axis_choices());
  d["style"] = style_name_strings();
  std::vector<std::string> formats;
  for (const MeshFormat format : file_formats()) formats.emplace_back(format_info(format).name);
  formats.emplace_back(format_info(MeshFormat::generated).name);
  d["format"] = formats;
  return d;
}

std::string options_doc() {
  return R"(
Keyword options (StylizeOptions): tolerance, max_iterations, energy_tolerance, time_budget
(seconds), warm_start, anderson (history, 0: off), coarse_levels (None: automatic), threads
(0: all cores), weights ()" + quoted(choice_names(weights_choices())) + "), anchor (" +
         quoted(choice_names(anchor_choices())) + "), up (" + quoted(choice_names(up_axis_choices())) +
         "), style (" + quoted(style_name_strings()) + R"( or (directions, distances)), axes (3x3
rotation), axis_weights (3 values), plain (the authors' iteration exactly). The input as
`cubist stylize` prepares a file: weld (True: vertices that share a position are one for the
solve, every copy given its solved position), weld_tolerance (of the bounding-box diagonal,
1e-6), refine ('auto': a mesh coarse for the solve runs on a midpoint refinement, 'off', or
0 .. 5 steps; plain: 'off'). Controls: lam as one value per vertex, pins (vertex indices),
pin_targets (#pins x 3, default the rest positions), orientations (#V x 3 x 3 rotations), all
per vertex of V.)";
}

}  // namespace

PYBIND11_MODULE(_cubist, m) {
  m.doc() = "Cubic stylization of triangle meshes (Liu and Jacobson 2019).";
  m.attr("__version__") = CUBIST_VERSION_STRING;
  m.attr("CHOICES") = choices_dict();
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<InternalError> internal_error(m, "InternalError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      input_error(e.what());
    } catch (const InternalError& e) {
      internal_error(e.what());
    }
  });

  py::class_<MeshFile, std::shared_ptr<MeshFile>>(
      m, "Mesh",
      "A mesh file as read, with everything write_mesh needs to write it back changed only where "
      "the positions changed.")
      .def_property_readonly(
          "V", [](const MeshFile& f) -> const Vertices& { return f.V; },
          py::return_value_policy::reference_internal, "#V x 3 positions (float64, read-only view)")
      .def_property_readonly(
          "F", [](const MeshFile& f) -> const Faces& { return f.F; },
          py::return_value_policy::reference_internal,
          "#F x 3 triangles (int32, the polygons fan-triangulated; read-only view)")
      .def_readonly("path", &MeshFile::path)
      .def_property_readonly("format", [](const MeshFile& f) { return format_info(f.format).name; })
      .def_property_readonly("polygon_count", &MeshFile::polygon_count)
      .def("__repr__", [](const MeshFile& f) {
        return "<cubist.Mesh '" + f.path + "': " + std::to_string(f.V.rows()) + " vertices, " +
               std::to_string(f.F.rows()) + " triangles>";
      });

  m.def(
      "read_mesh",
      [](const py::object& path_in) {
        const std::string path = python::path_from(path_in, "path");
        py::gil_scoped_release release;
        return std::make_shared<MeshFile>(read_mesh(path));
      },
      py::arg("path"),
      "Reads an OBJ, OFF, PLY, STL or glTF file; raises cubist.InputError naming the file and line.");
  m.def(
      "write_mesh",
      [](const py::object& path_in, const MeshFile& source, const py::object& U_in) {
        const std::string path = python::path_from(path_in, "path");
        const Vertices U = python::vertices_from(U_in, "U");
        if (U.rows() != source.V.rows())
          throw InputError("U: " + std::to_string(U.rows()) + " rows for the mesh's " +
                           std::to_string(source.V.rows()) + " vertices");
        py::gil_scoped_release release;
        write_mesh(path, source, U);
      },
      py::arg("path"), py::arg("mesh"), py::arg("U"),
      "Writes `mesh` with positions U in the format of path's extension, whole or not at all.");
  m.def(
      "write_mesh",
      [](const py::object& path_in, const py::object& V_in, const py::object& F_in) {
        const std::string path = python::path_from(path_in, "path");
        const Vertices V = python::vertices_from(V_in, "V");
        const Faces F = python::faces_from(F_in, "F", V.rows());
        py::gil_scoped_release release;
        write_mesh(path, make_mesh_file(V, F), V);
      },
      py::arg("path"), py::arg("V"), py::arg("F"), "Writes vertices V and triangles F.");

  m.def(
      "weld",
      [](const py::object& V_in, const py::object& F_in, const py::object& tolerance_in) {
        const Vertices V = python::vertices_from(V_in, "V");
        const Faces F = python::faces_from(F_in, "F", V.rows());
        const double fraction = python::real_from(tolerance_in, "tolerance");
        InputOptions checked;
        checked.weld_fraction = fraction;
        checked.validate();
        Weld w;
        {
          py::gil_scoped_release release;
          w = weld_vertices(V, F, weld_tolerance(V, F, fraction));
        }
        Eigen::VectorXi of_input = Eigen::Map<const Eigen::VectorXi>(w.of_input.data(), std::ssize(w.of_input));
        return py::make_tuple(std::move(w.V), std::move(w.F), std::move(of_input));
      },
      py::arg("V"), py::arg("F"), py::arg("tolerance") = kDefaultWeldFraction,
      "Welds vertices closer than tolerance times the bounding-box diagonal: returns (W, G, index), the "
      "welded vertices and faces (faces that collapse left out) and, per vertex of V, its welded vertex, so "
      "that W[index] puts every copy back. stylize() does this itself unless weld=False.");

  m.def(
      "euler_axes", [](double rx, double ry, double rz) { return euler_degrees(rx, ry, rz); }, py::arg("rx"),
      py::arg("ry"), py::arg("rz"),
      "The style's axes turned by Euler angles in degrees, R = Rz Ry Rx, exactly as `cubist stylize "
      "--orientation RX RY RZ` turns them (pass as axes=).");

  m.def(
      "sample_mesh",
      [](const std::string& name, int detail) {
        TriangleMesh mesh = sample_mesh(name, detail);
        return py::make_tuple(std::move(mesh.V), std::move(mesh.F));
      },
      py::arg("name"), py::arg("detail") = 3,
      "(V, F) of one of cubist's generated meshes: 'sphere', 'torus', 'blob', 'bumpy', 'grid'.");

  m.def(
      "evaluate_energy",
      [](const py::object& V_in, const py::object& F_in, const py::object& U_in, const py::object& lam_in) {
        const Vertices V = python::vertices_from(V_in, "V"), U = python::vertices_from(U_in, "U");
        const Faces F = python::faces_from(F_in, "F", V.rows());
        const double lam = python::real_from(lam_in, "lam");
        if (U.rows() != V.rows())
          throw InputError("U: " + std::to_string(U.rows()) + " rows for the " + std::to_string(V.rows()) + " vertices");
        EnergyEvaluation e;
        {
          py::gil_scoped_release release;
          const Frame frame = normalising_frame(V, F);
          e = evaluate_energy(frame.to_normalised(V), F, frame.to_normalised(U), lam);
        }
        py::dict d;
        d["energy"] = e.energy();
        d["arap"] = e.arap;
        d["l1"] = e.style_term;
        d["cubeness"] = e.cubeness;
        return d;
      },
      py::arg("V"), py::arg("F"), py::arg("U"), py::arg("lam") = 0.2,
      "The energy of deformed positions U of rest mesh (V, F), rotations refitted tightly, in the "
      "normalised frame the solver uses (as `cubist energy`).");

  static const std::string stylize_doc =
      std::string("Stylizes (V, F) to the end: returns (U, stats), U the #V x 3 new positions.") +
      options_doc();
  static const std::string init_doc = std::string("Precomputes for rest mesh (V, F).") + options_doc();
  m.def(
      "stylize",
      [](const py::object& V, const py::object& F, const py::object& lam, const py::kwargs& keywords) {
        std::unique_ptr<MeshStylizer> s = make_stylizer(V, F, lam, keywords);
        run_interruptibly(*s);
        Vertices U;
        EnergyTerms energy;
        {
          py::gil_scoped_release release;
          U = s->positions();
          energy = s->energy();
        }
        return py::make_tuple(std::move(U), stats_of(*s, energy));
      },
      py::arg("V"), py::arg("F"), py::arg("lam") = 0.2, stylize_doc.c_str());

  py::class_<MeshStylizer>(
      m, "Stylizer",
      "The solver, one iteration at a time: the precomputation and the warm start are kept between "
      "calls, and lambda, pins and orientations may change between them.")
      .def(py::init(&make_stylizer), py::arg("V"), py::arg("F"), py::arg("lam") = 0.2, init_doc.c_str())
      .def(
          "step",
          [](MeshStylizer& s) {
            IterationRecord r;
            {
              py::gil_scoped_release release;
              r = s.step();
            }
            return record_dict(r);
          },
          "One local-global iteration; returns its record.")
      .def("run", &run_interruptibly, "Steps until finished; Ctrl-C raises KeyboardInterrupt between iterations.")
      .def(
          "set_lambda",
          [](MeshStylizer& s, const py::object& lam) {
            if (py::isinstance<py::float_>(lam) || py::isinstance<py::int_>(lam))
              s.set_lambda(python::real_from(lam, "lam"));
            else
              s.set_lambda(python::values_from(lam, "lam", s.summary().vertices));
          },
          py::arg("lam"), "Changes lambda (one value, or one per vertex) for the following iterations.")
      .def(
          "set_pins",
          [](MeshStylizer& s, const py::object& vertices, const py::object& targets) {
            s.set_pins(python::indices_from(vertices, "vertices", s.summary().vertices),
                       python::vertices_from(targets, "targets"));
          },
          py::arg("vertices"), py::arg("targets"),
          "Pins vertices at targets (#pins x 3, the input's frame); refactors the Laplacian.")
      .def(
          "set_pin_targets",
          [](MeshStylizer& s, const py::object& targets) { s.set_pin_targets(python::vertices_from(targets, "targets")); },
          py::arg("targets"))
      .def(
          "set_orientations",
          [](MeshStylizer& s, const py::object& axes) {
            s.set_vertex_axes(python::matrices_from(axes, "orientations"));
          },
          py::arg("axes"),
          "One rotation of the cube's axes per vertex (#V x 3 x 3); an empty array: global axes.")
      .def(
          "energy",
          [](const MeshStylizer& s) {
            EnergyTerms e;
            {
              py::gil_scoped_release release;
              e = s.energy();
            }
            return energy_dict(e);
          },
          "The energy of the current positions, rotations refitted tightly.")
      .def_property_readonly("positions", &MeshStylizer::positions,
                             "#V x 3 current positions, input frame, placed; every copy of a welded vertex at its "
                             "solved position.")
      .def_property_readonly("normalised_positions", &MeshStylizer::normalised_positions)
      .def_property_readonly(
          "history", [](const MeshStylizer& s) { return history_list(s.solver()); }, "One dict per iteration.")
      .def_property_readonly("iterations", [](const MeshStylizer& s) { return s.solver().iterations(); })
      .def_property_readonly("converged", [](const MeshStylizer& s) { return s.solver().converged(); })
      .def_property_readonly("finished", &MeshStylizer::finished)
      .def_property_readonly("stop_reason", [](const MeshStylizer& s) { return to_string(s.solver().stop_reason()); })
      .def_property_readonly("pinned", &MeshStylizer::pinned, "The pinned input vertices (a welded pin's first copy).")
      .def_property_readonly(
          "input", [](const MeshStylizer& s) { return input_dict(s.summary()); },
          "What the pipeline made of the input: merged vertices, pieces, refinement.")
      .def_property_readonly(
          "warnings", [](const MeshStylizer& s) { return s.summary().warnings; },
          "What looks odd about the input, one line each.")
      .def_property_readonly(
          "rotations", [](const MeshStylizer& s) { return python::array_of(s.rotations()); },
          "#V x 3 x 3 rotations of the last local step.");
}
