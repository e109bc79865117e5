// validate(): the system block: state bounds and nodes, parameters, input
// sets, and the dynamics (every state exactly once).
#include "compiler/build/validate_internal.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace hjc::validation {

void Validator::system(const ast::System& sys) {
  if (sys.states.empty()) error(sys.name_span, say<msg::system_has_no_states>(sys.name));
  Context bound = constant_context("as a bound");
  for (const auto& a : sys.states) {
    auto lo = require_constant(a.lo, bound);
    auto hi = require_constant(a.hi, bound);
    if (lo && hi && !(*lo < *hi)) {
      error(a.span, say<msg::empty_range_state_needs>(a.name, *lo, *hi));
    }
    // a periodic axis of 3 nodes passed here and was refused by the solver's grid without a position
    std::int64_t min_nodes = a.periodic ? 4 : 2;
    if (a.nodes < min_nodes) {
      error(a.nodes_span, say<msg::state_needs_least_nodes>(a.name, min_nodes,
                                      a.periodic ? say<msg::on_periodic_axis>() : "", a.nodes));
    }
  }
  for (const auto& p : sys.params) {
    if (!p.params.empty()) {
      bool ok = p.params.size() == 1 && p.params[0] == "t";
      if (!ok) {
        error(p.param_spans.empty() ? p.name_span : p.param_spans[0],
              say<msg::parameter_function_time_only>(p.name));
        continue;
      }
      Context fn{"in a parameter function", false, true, false, false, true};
      fn.piecewise = true;
      scalar_operand(p.value, fn, "as a parameter's value");
    } else {
      Context c = constant_context("as a parameter's value");
      c.before = p.span.begin;
      // Constant params may use earlier ones (and pi); reject forward references.
      forward_param_refs(p.value, p.span.begin);
      require_constant(p.value, c);
    }
  }
  for (const auto& in : sys.inputs) input(in);
  // Dynamics: every state exactly once.
  std::map<std::string, const ast::Equation*, std::less<>> seen;
  Context dyn{"in the dynamics", false, true, true, true, true};
  for (const auto& eq : sys.dynamics) {
    auto it = symbols_.find(eq.state);
    if (it == symbols_.end() || it->second.kind != SymbolKind::state) {
      error(eq.state_span, say<msg::not_state_system>(eq.state, sys.name,
                                       it == symbols_.end() ? suggestion(eq.state) : ""));
    } else if (auto prev = seen.find(eq.state); prev != seen.end()) {
      auto& d = error(eq.state_span, say<msg::second_equation_state_each>(eq.state));
      d.notes.push_back({prev->second->span, say<msg::first_equation>()});
    } else {
      seen.emplace(eq.state, &eq);
    }
    Type t = check(eq.rhs, dyn);
    if (t.kind == Type::Kind::vector || t.kind == Type::Kind::points || t.kind == Type::Kind::shape) {
      error(eq.rhs.span, say<msg::right_hand_side_must>(eq.state));
    }
  }
  for (const auto& a : sys.states) {
    if (!seen.count(a.name) && symbols_.count(a.name) && symbols_.at(a.name).kind == SymbolKind::state) {
      error(a.name_span, say<msg::no_dynamics_state_add>(a.name, a.name));
    }
  }
}

/// Parameter functions may call one another, and use 'let's, in any order,
/// and a 'let' may call a parameter function: a cycle among them (`param
/// f(t) = g(t)`, `param g(t) = f(t)`, or a piece of f's piecewise calling
/// f) would make the model builder inline forever. Each cycle is reported
/// once, at the reference that leaves its first parameter function (source
/// order), with a note at every further step. Iterative, so that a long
/// chain of definitions cannot overflow the stack either.
void Validator::definition_cycles() {
  struct Node {
    const Symbol* symbol;
    std::vector<std::pair<std::size_t, SourceSpan>> refs;  // (node, where it is used)
  };
  std::vector<Node> nodes;
  std::map<std::string, std::size_t, std::less<>> at;
  for (const auto& [n, s] : symbols_)
    if (s.kind == SymbolKind::function_param || (s.kind == SymbolKind::let && s.value != nullptr)) {
      at.emplace(n, nodes.size());
      nodes.push_back({&s, {}});
    }
  if (std::none_of(nodes.begin(), nodes.end(),
                   [](const Node& n) { return n.symbol->kind == SymbolKind::function_param; }))
    return;
  for (auto& node : nodes) {
    // a let may use only earlier lets (a later one is an error of its own), a function any
    const bool from_let = node.symbol->kind == SymbolKind::let;
    std::vector<const Expr*> todo{node.symbol->value};
    while (!todo.empty()) {
      const Expr* e = todo.back();
      todo.pop_back();
      if (e->kind == Expr::Kind::name || e->kind == Expr::Kind::call) {
        if (auto it = at.find(e->name); it != at.end()) {
          const Symbol& to = *nodes[it->second].symbol;
          const bool call = e->kind == Expr::Kind::call;
          if ((call && to.kind == SymbolKind::function_param) ||
              (!call && to.kind == SymbolKind::let && (!from_let || to.order < node.symbol->order)))
            node.refs.emplace_back(it->second, call ? e->name_span : e->span);
        }
      }
      for (const auto& a : e->args) todo.push_back(&a);
      for (const auto& p : e->pieces) {
        todo.push_back(&p.value);
        todo.push_back(&p.lo);
        todo.push_back(&p.hi);
      }
    }
    std::sort(node.refs.begin(), node.refs.end(),  // in source order
              [](const auto& a, const auto& b) { return a.second.begin < b.second.begin; });
  }
  // depth-first from every node in source order; a reference to a node on
  // the path closes a cycle
  std::vector<std::size_t> order(nodes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return nodes[a].symbol->order < nodes[b].symbol->order; });
  enum : char { unseen, on_path, done };
  std::vector<char> state(nodes.size(), unseen);
  std::set<std::size_t> reported;  // cycles by their first parameter function
  for (std::size_t root : order) {
    if (state[root] != unseen) continue;
    std::vector<std::pair<std::size_t, std::size_t>> path{{root, 0}};  // (node, next reference)
    state[root] = on_path;
    while (!path.empty()) {
      auto& [v, next] = path.back();
      if (next == nodes[v].refs.size()) {
        state[v] = done;
        path.pop_back();
        continue;
      }
      const auto [to, where] = nodes[v].refs[next++];
      if (state[to] == unseen) {
        state[to] = on_path;
        path.emplace_back(to, 0);
        continue;
      }
      if (state[to] != on_path) continue;
      // the cycle: the path from `to` on, each step with the reference it took
      std::vector<std::pair<std::size_t, SourceSpan>> steps;
      std::size_t k = 0;
      while (path[k].first != to) ++k;
      for (; k + 1 < path.size(); ++k)
        steps.emplace_back(path[k].first, nodes[path[k].first].refs[path[k].second - 1].second);
      steps.emplace_back(v, where);
      // start at its first parameter function in source order
      std::size_t first = steps.size();
      for (std::size_t i = 0; i < steps.size(); ++i)
        if (nodes[steps[i].first].symbol->kind == SymbolKind::function_param &&
            (first == steps.size() || nodes[steps[i].first].symbol->order < nodes[steps[first].first].symbol->order))
          first = i;
      if (first == steps.size() || !reported.insert(steps[first].first).second) continue;
      std::rotate(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(first), steps.end());
      std::string chain;
      for (const auto& s : steps) chain += nodes[s.first].symbol->name + " -> ";
      chain += nodes[steps.front().first].symbol->name;
      auto& d = error(steps.front().second, say<msg::function_calls_itself>(nodes[steps.front().first].symbol->name,
                                                                             chain));
      for (std::size_t i = 1; i < steps.size(); ++i)
        d.notes.push_back({steps[i].second, say<msg::refers_to_here>(nodes[steps[i].first].symbol->name,
                                                                      nodes[steps[(i + 1) % steps.size()].first].symbol->name)});
    }
  }
}

void Validator::forward_param_refs(const Expr& e, std::size_t at) {
  if (e.kind == Expr::Kind::name) {
    auto it = symbols_.find(e.name);
    if (it != symbols_.end() && it->second.kind == SymbolKind::constant_param && it->second.order >= at) {
      before_definition(error(e.span, say<msg::parameter_used_before_definition>(e.name)), it->second.span);
    }
  }
  for (const auto& a : e.args) forward_param_refs(a, at);
}

void Validator::set_bound(const Expr& e, const ast::Input& in, const char* what) {
  Context c = constant_context("in a set");
  Type t = check(e, c);
  if (t.kind == Type::Kind::error) return;
  std::int64_t n = in.size.value_or(0);
  if (t.kind == Type::Kind::vector) {
    if (n == 0 && t.size != 1) {
      error(e.span, say<msg::scalar_input_vector_set>(in.name, what, t.size));
    } else if (n > 0 && static_cast<std::int64_t>(t.size) != n) {
      error(e.span, say<msg::vector_input_set_size>(in.name, n, what,
                                t.size, t.size == 1 ? "" : "s"));
    }
    for (const auto& a : e.args) {
      if (!constant(a)) error(a.span, say<msg::expected_constant_set>());
    }
    return;
  }
  if (t.kind != Type::Kind::scalar) {
    error(e.span, say<msg::expected_number_vector_set>(what));
    return;
  }
  if (!constant(e)) error(e.span, say<msg::expected_constant_set_numbers>());
}

std::vector<double> Validator::components(const Expr& e, std::size_t n) const {
  std::vector<double> v;
  if (e.kind == Expr::Kind::vector) {
    for (const auto& a : e.args) v.push_back(constant(a).value_or(std::nan("")));
  } else {
    v.assign(std::max<std::size_t>(n, 1), constant(e).value_or(std::nan("")));
  }
  return v;
}

void Validator::input(const ast::Input& in) {
  if (in.size && *in.size < 1) {
    error(in.size_span, say<msg::needs_size_least_1>(in.name, *in.size));
    return;
  }
  std::size_t n = static_cast<std::size_t>(in.size.value_or(1));
  const auto& s = in.set;
  switch (s.kind) {
    case ast::InputSet::Kind::interval:
      if (in.size && *in.size != 1) {
        error(s.span, say<msg::interval_set_of_vector>(in.name, *in.size));
        return;
      }
      [[fallthrough]];
    case ast::InputSet::Kind::box: {
      std::size_t before = out_.size();
      set_bound(s.lo, in, "lower bound");
      set_bound(s.hi, in, "upper bound");
      if (out_.size() != before) return;
      auto lo = components(s.lo, n), hi = components(s.hi, n);
      for (std::size_t i = 0; i < std::min(lo.size(), hi.size()); ++i) {
        if (lo[i] > hi[i]) {
          error(s.span, say<msg::empty_set_lower_bound>(in.name, lo[i], hi[i]));
          return;
        }
      }
      return;
    }
    case ast::InputSet::Kind::ball: {
      std::size_t before = out_.size();
      set_bound(s.center, in, "center");
      Context c = constant_context("as a radius");
      auto r = require_constant(s.radius, c);
      if (out_.size() != before) return;
      if (r && *r < 0) error(s.radius.span, say<msg::ball_radius_negative>(*r));
      return;
    }
  }
}

}  // namespace hjc::validation
