// parse / check / plan and their objects: hjc.Diagnostic, hjc.SpecFile (the
// syntax tree), hjc.Model (the checked spec), hjc.Plan (the GRA stages).
// Each function is the library call of the same name; errors raise
// hjc.DiagnosticError with the diagnostics rendered against the spec text.
#include "bindings.hpp"

#include "grammar/printer.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <pybind11/stl.h>

#include <filesystem>
#include <optional>

namespace hjc::py {

namespace {

/// A str that names an existing file, or ends in .stl, on one line is a path;
/// any other str is spec text; an os.PathLike is a path.
ParseResult parse_source(const pyb::handle& source, const std::optional<std::string>& name) {
  if (pyb::isinstance<pyb::str>(source)) {
    const std::string s = source.cast<std::string>();
    // A one-line str is a path or one line of text; with a NUL it can only
    // be a path C would cut short (std::filesystem, fopen): refused.
    if (s.find('\n') == std::string::npos) check_no_nul(s);
    std::error_code ec;
    const bool path = s.find('\n') == std::string::npos &&
                      (std::filesystem::is_regular_file(s, ec) || std::string_view(s).ends_with(".stl"));
    if (!path) return parse_string(s, name.value_or("<string>"));
    return parse_file(s);
  }
  return parse_file(fspath(source));
}

std::shared_ptr<ast::SpecFile> parse_py(const pyb::handle& source, const std::optional<std::string>& name) {
  ParseResult r = parse_source(source, name);
  if (!r.ok()) throw DiagnosticError(r.diagnostics, r.source);
  return std::make_shared<ast::SpecFile>(std::move(*r.file));
}

/// build_model with the diagnostics pointing into the file's text.
std::shared_ptr<Model> check_file(const ast::SpecFile& file) {
  try {
    return std::make_shared<Model>(build_model(file));
  } catch (const DiagnosticError& e) {
    if (e.source()) throw;
    throw DiagnosticError(e.diagnostics(), file.source);
  }
}

template <typename T>
std::string names(const std::vector<T>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + item.name;
  return out;
}

std::string plural(std::size_t n, const char* word) { return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s"); }

/// "file: system NAME, N-D (x, y), K predicates, M specs (a, b)" (hjc check's line).
template <typename States, typename Preds, typename Specs>
std::string summary(const std::string& file, const std::string& system, const States& states, const Preds& preds,
                    const Specs& specs) {
  std::string out = file + ": ";
  out += system.empty() ? "no system" : fmt::format("system {}, {}-D ({})", system, states.size(), names(states));
  out += ", " + plural(preds.size(), "predicate") + ", " + plural(specs.size(), "spec");
  if (!specs.empty()) out += " (" + names(specs) + ")";
  return out;
}

std::string source_name(const std::shared_ptr<const SourceFile>& s) { return s ? s->name() : std::string("<spec>"); }

nlohmann::json spec_file_json(const ast::SpecFile& f) {
  using nlohmann::json;
  json j;
  j["file"] = source_name(f.source);
  if (f.system) {
    json states = json::array();
    for (const auto& s : f.system->states)
      states.push_back({{"name", s.name},
                        {"lo", ast::to_source(s.lo)},
                        {"hi", ast::to_source(s.hi)},
                        {"nodes", s.nodes},
                        {"periodic", s.periodic}});
    j["system"] = {{"name", f.system->name}, {"states", states}};
  } else {
    j["system"] = nullptr;
  }
  auto defs = [](const std::vector<ast::Definition>& ds) {
    json a = json::array();
    for (const auto& d : ds) a.push_back({{"name", d.name}, {"value", ast::to_source(d.value)}});
    return a;
  };
  j["lets"] = defs(f.lets);
  j["preds"] = defs(f.preds);
  json specs = json::array();
  for (const auto& s : f.specs) specs.push_back({{"name", s.name}, {"formula", ast::to_source(s.formula)}});
  j["specs"] = specs;
  json solves = json::array();
  for (const auto& s : f.solves) solves.push_back(s.spec);
  j["solve_blocks"] = solves;
  return j;
}

nlohmann::json inputs_json(const std::vector<InputIR>& inputs) {
  using nlohmann::json;
  json a = json::array();
  for (const auto& in : inputs) {
    json i = {{"name", in.name}, {"size", in.size}, {"offset", in.offset}};
    if (in.set == InputIR::SetKind::box) {
      i["set"] = "box";
      i["lo"] = in.lo;
      i["hi"] = in.hi;
    } else {
      i["set"] = "ball";
      i["center"] = in.center;
      i["radius"] = in.radius;
    }
    a.push_back(i);
  }
  return a;
}

nlohmann::json model_json(const Model& m) {
  using nlohmann::json;
  json j;
  j["file"] = source_name(m.source);
  json states = json::array();
  for (const auto& s : m.system.states)
    states.push_back({{"name", s.name}, {"lo", s.lo}, {"hi", s.hi}, {"nodes", s.nodes}, {"periodic", s.periodic}});
  json dynamics = json::array();
  for (const auto& e : m.system.rhs) dynamics.push_back(to_string(e));
  j["system"] = {{"name", m.system.name},
                 {"states", states},
                 {"controls", inputs_json(m.system.controls)},
                 {"disturbances", inputs_json(m.system.disturbances)},
                 {"dynamics", dynamics},
                 {"time_varying", m.system.time_varying}};
  json preds = json::array();
  for (const auto& p : m.preds) preds.push_back({{"name", p.name}, {"body", to_string(p.body)}});
  j["predicates"] = preds;
  json specs = json::array();
  for (const auto& s : m.specs) specs.push_back({{"name", s.name}, {"formula", to_string(s.formula)}});
  j["specs"] = specs;
  json warnings = json::array();
  for (const auto& w : m.warnings) warnings.push_back(render(w, m.source.get()));
  j["warnings"] = warnings;
  return j;
}

std::vector<std::string> spec_names(const Model& m) {
  std::vector<std::string> out;
  for (const auto& s : m.specs) out.push_back(s.name);
  return out;
}

}  // namespace

/// hjc.check / hjc.plan / hjc.monitor take a Model, a SpecFile, or what parse() takes.
std::shared_ptr<Model> model_of(const pyb::handle& obj) {
  if (pyb::isinstance<Model>(obj)) return obj.cast<std::shared_ptr<Model>>();
  if (pyb::isinstance<ast::SpecFile>(obj)) return check_file(*obj.cast<std::shared_ptr<ast::SpecFile>>());
  return check_file(*parse_py(obj, std::nullopt));
}

void bind_front(pyb::module_& m) {
  pyb::class_<Diagnostic>(m, "Diagnostic", "One message about the spec text, with its place.")
      .def_property_readonly("severity", [](const Diagnostic& d) { return severity_name(d.severity); })
      .def_readonly("file", &Diagnostic::file)
      .def_property_readonly("line", [](const Diagnostic& d) { return d.span.line; }, "1-based; 0: no position")
      .def_property_readonly("column", [](const Diagnostic& d) { return d.span.column; }, "1-based, in bytes")
      .def_readonly("message", &Diagnostic::message)
      .def_property_readonly("notes",
                             [](const Diagnostic& d) {
                               pyb::list out;
                               for (const auto& n : d.notes)
                                 out.append(pyb::make_tuple(n.span.line, n.span.column, n.message));
                               return out;
                             },
                             "(line, column, message) of every note")
      .def("__str__", [](const Diagnostic& d) { return render(d, nullptr); })
      .def("__repr__", [](const Diagnostic& d) {
        return fmt::format("<hjc.Diagnostic {}:{}:{}: {}: {}>", d.file, d.span.line, d.span.column,
                           severity_name(d.severity), d.message);
      });

  pyb::class_<ast::SpecFile, std::shared_ptr<ast::SpecFile>>(m, "SpecFile",
                                                             "A parsed spec file (its syntax tree), from hjc.parse.")
      .def_property_readonly("name", [](const ast::SpecFile& f) { return source_name(f.source); })
      .def_property_readonly("text", [](const ast::SpecFile& f) { return f.source ? f.source->text() : ""; })
      .def_property_readonly("specs",
                             [](const ast::SpecFile& f) {
                               std::vector<std::string> out;
                               for (const auto& s : f.specs) out.push_back(s.name);
                               return out;
                             })
      .def("to_json", [](const ast::SpecFile& f) { return spec_file_json(f).dump(2); },
           "The file's system, lets, predicates and specs as JSON text (expressions as spec text).")
      .def("to_source", [](const ast::SpecFile& f) { return ast::to_source(f); },
           "Spec text that parses back to the same tree.")
      .def("dump", [](const ast::SpecFile& f) { return ast::dump(f); }, "The syntax tree (hjc check --emit ast).")
      .def("__repr__", [](const ast::SpecFile& f) {
        std::vector<ast::StateAxis> none;
        const auto& states = f.system ? f.system->states : none;
        return "<hjc.SpecFile " + summary(source_name(f.source), f.system ? f.system->name : "", states, f.preds,
                                          f.specs) + ">";
      });

  pyb::class_<Model, std::shared_ptr<Model>>(m, "Model", "A checked spec file (hjc.check): system, predicates, specs.")
      .def_property_readonly("name", [](const Model& md) { return source_name(md.source); })
      .def_property_readonly("system", [](const Model& md) { return md.system.name; })
      .def_property_readonly("axes",
                             [](const Model& md) {
                               std::vector<std::string> out;
                               for (const auto& s : md.system.states) out.push_back(s.name);
                               return out;
                             })
      .def_property_readonly("specs", &spec_names)
      .def_readonly("warnings", &Model::warnings)
      .def("to_json", [](const Model& md) { return model_json(md).dump(2); },
           "The system (grid, inputs, dynamics), predicates, specs (negation normal form) and warnings as JSON text.")
      .def("__str__", [](const Model& md) { return to_string(md); })
      .def("__repr__", [](const Model& md) {
        return "<hjc.Model " + summary(source_name(md.source), md.system.name, md.system.states, md.preds,
                                       md.specs) + ">";
      });

  pyb::class_<Plan, std::shared_ptr<Plan>>(m, "Plan", "The chain of GRA stages a spec's value is computed with.")
      .def_readonly("spec", &Plan::spec)
      .def_readonly("formula", &Plan::formula)
      .def_readonly("bound", &Plan::bound)
      .def_readonly("notes", &Plan::notes)
      .def_readonly("warnings", &Plan::warnings)
      .def_property_readonly("stages", [](const Plan& p) { return p.stages.size(); }, "The number of stages.")
      .def("to_json", [](const Plan& p) { return to_json(p).dump(2); },
           "The stable JSON form (docs/plan-json.md), as text.")
      .def("to_dot", [](const Plan& p) { return to_dot(p); }, "Graphviz DOT of the stage DAG.")
      .def("__str__", [](const Plan& p) { return to_text(p); })
      .def("__repr__", [](const Plan& p) { return to_text(p); });

  m.def("parse", &parse_py, pyb::arg("source"), pyb::kw_only(), pyb::arg("name") = pyb::none(),
        "Parses a spec file: `source` is a path (os.PathLike, or a one-line str naming a file or ending in .stl) "
        "or spec text (named `name` in diagnostics, default '<string>'). Raises hjc.DiagnosticError.");
  m.def(
      "check",
      [](const pyb::handle& source) {
        auto model = model_of(source);
        warn(model->warnings, model->source.get());
        return model;
      },
      pyb::arg("source"),
      "Checks a spec file (a SpecFile, a path or spec text) and returns its Model; warnings are issued as "
      "hjc.SpecWarning. Raises hjc.DiagnosticError.");
  m.def(
      "plan",
      [](const pyb::handle& source, const std::optional<std::string>& spec, const std::optional<std::string>& bound,
         bool simplify, const std::optional<int>& clock_samples) {
        auto model = model_of(source);
        PlanOptions options;
        options.clock_samples = clock_samples_of(clock_samples);
        if (bound) {
          if (*bound != "under") throw pyb::value_error("bound must be 'under' or None, not '" + *bound + "'");
          options.bound_under = true;
        }
        options.simplify = simplify;
        try {
          auto p = std::make_shared<Plan>(plan(*model, spec ? *spec : default_spec(*model), options));
          warn(p->warnings, model->source.get());
          return p;
        } catch (const DiagnosticError& e) {
          if (e.source()) throw;
          throw DiagnosticError(e.diagnostics(), model->source);
        }
      },
      pyb::arg("model"), pyb::arg("spec") = pyb::none(), pyb::kw_only(), pyb::arg("bound") = pyb::none(),
      pyb::arg("simplify") = true, pyb::arg("clock_samples") = pyb::none(),
      "Plans spec `spec` (default: the file's only spec) of a Model (or a SpecFile, path or spec text). "
      "bound='under' plans disjunctions outside the exact rules as a sound under-approximation. Raises "
      "hjc.DiagnosticError when the spec is not exactly decomposable (the message says why and what to do).");
}

}  // namespace hjc::py
