// Plan printers (text, DOT, JSON) and the plan verifier.
#include "compiler/plan/plan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace hjc {

namespace {

std::string num(double v) { return fmt::format("{}", v); }

/// "[t0, t1]", or "[t0, inf) (solved to convergence)" for the part of an unbounded window.
std::string slice_text(const PlanStage& s) {
  if (s.recur && s.recur_horizon)
    return fmt::format("c in [0, {}], the clock (solved backward over {} s of time, H + T)", num(s.t1),
                       num(*s.recur_horizon + s.t1));
  if (s.recur) return fmt::format("c in [0, {}], the clock (solved backward in time to convergence)", num(s.t1));
  return s.converge ? fmt::format("[{}, inf) (solved to convergence)", num(s.t0))
                    : fmt::format("[{}, {}]", num(s.t0), num(s.t1));
}

std::string on_reach(const Plan& p, const PlanStage& s) {
  if (s.target.is_constant(-kInfinity)) return "no target on this slice";
  if (s.handover.empty()) return "success";
  if (s.memory_of) {
    std::vector<std::string> to;
    for (auto k : s.handover)
      to.push_back(fmt::format("{} (stage {})", memory_label(p.memories[*s.memory_of], p.stages[k].memory), k + 1));
    return fmt::format("the task claimed is achieved: memory state {}", fmt::join(to, " or "));
  }
  std::vector<std::string> ks;
  for (auto k : s.handover) ks.push_back(fmt::format("stage {}", k + 1));
  return fmt::format("hand over to {}", fmt::join(ks, ", "));
}

std::string memory_line(const Plan& p, const PlanStage& s) {
  if (!s.memory_of) return "";
  const MemoryInfo& mi = p.memories[*s.memory_of];
  const bool finished = std::any_of(mi.clauses.begin(), mi.clauses.end(),
                                    [&](std::uint32_t c) { return (c & s.memory) == c; });
  if (finished) return fmt::format("    memory  m = {} achieved: W, the G parts alone\n", memory_label(mi, s.memory));
  return fmt::format("    memory  m = {} achieved\n", memory_label(mi, s.memory));
}

/// The DOT label's word for a stage's exactness: "exact" (up to the
/// hand-over clock, where it has one) or "sound under-approximation".
std::string exactness_label(const PlanStage& s) {
  std::string w = s.exactness.substr(0, s.exactness.find(':'));
  if (s.rule.find("hand-over clock") != std::string::npos) w += " (up to the hand-over clock)";
  return w;
}

}  // namespace

std::string memory_label(const MemoryInfo& info, std::uint32_t m) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < info.tasks.size(); ++i)
    if (m & (1u << i)) names.push_back(info.tasks[i]);
  return fmt::format("{{{}}}", fmt::join(names, ", "));
}

std::string to_text(const Plan& p) {
  std::string out = fmt::format("plan for spec `{}` = {}\n", p.spec, p.formula);
  if (p.bound) out += "  UNDER-APPROXIMATION (--bound under): V here <= the value of the spec\n";
  for (auto& n : p.notes) out += fmt::format("  note: {}\n", n);
  if (!p.jump_times.empty()) out += fmt::format("  split at the jumps in t: {}\n", fmt::join(p.jump_times, ", "));
  const bool converging = std::any_of(p.stages.begin(), p.stages.end(), [](const PlanStage& s) { return s.converge; });
  if (p.unbounded_end && converging)
    out += "  unbounded windows: a stage on [t0, inf) is solved backward until V converges; a time-invariant "
           "problem's value there is that limit\n";
  for (const PlanStage& s : p.stages)
    if (s.recur)
      out += fmt::format(
          "  recurrence (stage {}): the state is extended by a clock c, the time since the last visit, on {} nodes in "
          "[0, {}] (--clock-samples {}); V(x, c) is solved backward in time {}, and a visit counts at the clock's "
          "nodes, so V is from below by what the controller gains between two (docs/recurrence.md)\n",
          s.id + 1, s.clock_steps + 1, num(s.t1), s.clock_steps,
          s.recur_horizon ? fmt::format("over H + T = {} s from where nothing is owed", num(*s.recur_horizon + s.t1))
                          : std::string("until V(x, 0) converges"));
  for (const MemoryInfo& mi : p.memories) {
    out += fmt::format("  memory of {} reach tasks in `{}` ({} value functions V_m, m = the set of tasks achieved):\n",
                       mi.tasks.size(), mi.formula, 1u << mi.tasks.size());
    for (std::size_t i = 0; i < mi.tasks.size(); ++i) out += fmt::format("    task {} = {}\n", mi.tasks[i], mi.formulas[i]);
    std::vector<std::string> cs;
    for (auto c : mi.clauses) cs.push_back(memory_label(mi, c));
    out += fmt::format("    done once m contains {}\n", fmt::join(cs, " or "));
    out += "    V_m's target at t = max over the tasks i not in m whose window holds t of min(p_i, V_{m+i}(x, t))\n";
    out += "    exact: the achieved sets worth keeping form a chain, so the max over when to claim a task commutes "
           "with the game's max-min (docs/memory.md)\n";
  }
  if (p.stages.empty()) {
    out += "no stages: a state formula, no game\n";
  } else {
    out += fmt::format("{} stage{}, in solve order (backward in time):\n", p.stages.size(),
                       p.stages.size() == 1 ? "" : "s");
  }
  for (auto& s : p.stages) {
    out += fmt::format("  stage {}  {}{}{}{}{}\n", s.id + 1, s.recur ? "" : "t in ", slice_text(s),
                       s.solve_once && !s.recur ? "  (relative time, solved once)" : "",
                       s.group ? fmt::format("  lockstep group {}", *s.group + 1) : "", s.bound ? "  BOUND" : "");
    out += memory_line(p, s);
    out += fmt::format("    rule    {}\n", s.rule);
    out += fmt::format("    result  {}\n", s.result);
    out += fmt::format("    why     {}\n", s.exactness);
    out += fmt::format("    for     {}\n", s.formula);
    out += fmt::format("    r = {}\n", to_string(s.target));
    out += fmt::format("    q = {}\n", to_string(s.constraint));
    out += fmt::format("    l = {}\n", to_string(s.terminal));
    out += fmt::format("    on reaching the target: {}\n", on_reach(p, s));
  }
  if (p.answer_stage && p.answer->op == Op::stage_value)
    out += fmt::format("answer: stage {} at t = 0: V(x, 0) = {}\n", *p.answer_stage + 1, to_string(p.answer));
  else
    out += fmt::format("answer: V(x, 0) = {}{}\n", to_string(p.answer),
                       p.answer_stage ? fmt::format("  (main stage {})", *p.answer_stage + 1) : std::string());
  if (!p.predicates.empty()) {
    out += "predicates:\n";
    for (auto& [n, d] : p.predicates) out += fmt::format("  {} = {}\n", n, d);
  }
  return out;
}

std::string to_dot(const Plan& p) {
  std::string out = fmt::format("digraph \"{}\" {{\n  rankdir=RL;\n  node [shape=box, fontname=\"monospace\"];\n", p.spec);
  auto esc = [](std::string s) {
    std::string o;
    for (char c : s) {
      if (c == '"' || c == '\\') o += '\\';
      o += c;
    }
    return o;
  };
  for (auto& s : p.stages)
    out += fmt::format("  s{} [label=\"stage {}  {}{}{}\\nr = {}\\nq = {}\\nl = {}\\n{}\\n{}\"{}];\n", s.id + 1,
                       s.id + 1, slice_text(s), s.bound ? "  BOUND" : "",
                       s.memory_of ? esc("  m = " + memory_label(p.memories[*s.memory_of], s.memory)) : std::string(),
                       esc(to_string(s.target)), esc(to_string(s.constraint)), esc(to_string(s.terminal)),
                       esc(s.rule), esc(exactness_label(s)),
                       s.bound ? ", style=dashed" : "");
  for (auto& s : p.stages) {
    for (auto k : s.reads) {
      const char* label = "target";
      if (s.downstream && *s.downstream == k) label = "terminal";
      else if (s.group && p.stages[k].group == s.group) label = "lockstep";
      out += fmt::format("  s{} -> s{} [label=\"{}\"];\n", k + 1, s.id + 1, label);
    }
  }
  out += fmt::format("  answer [shape=ellipse, label=\"V(x, 0) = {}\"];\n", esc(to_string(p.answer)));
  for (auto k : deps(p.answer).stages) out += fmt::format("  s{} -> answer;\n", k + 1);
  for (std::size_t g = 0; g < p.groups.size(); ++g) {
    out += fmt::format("  subgraph cluster_g{} {{ label=\"lockstep {}\"; style=dotted;", g + 1, g + 1);
    for (auto k : p.groups[g].stages) out += fmt::format(" s{};", k + 1);
    out += " }\n";
  }
  return out + "}\n";
}

nlohmann::json to_json(const Plan& p) {
  using nlohmann::json;
  auto opt = [](const std::optional<std::size_t>& k) -> json { return k ? json(*k + 1) : json(nullptr); };
  auto span = [](const SourceSpan& s) -> json {
    if (!s.valid()) return nullptr;
    return json{{"line", s.line}, {"column", s.column}, {"begin", s.begin}, {"end", s.end}};
  };
  auto names_of = [&](const MemoryInfo& mi, std::uint32_t m) {
    json a = json::array();
    for (std::size_t i = 0; i < mi.tasks.size(); ++i)
      if (m & (1u << i)) a.push_back(mi.tasks[i]);
    return a;
  };
  auto memory_json = [&](const PlanStage& s) -> json {
    if (!s.memory_of) return nullptr;
    return json{{"memory", *s.memory_of + 1}, {"achieved", names_of(p.memories[*s.memory_of], s.memory)}};
  };
  json memories = json::array();
  for (std::size_t i = 0; i < p.memories.size(); ++i) {
    const MemoryInfo& mi = p.memories[i];
    json tasks = json::array(), done = json::array();
    for (std::size_t t = 0; t < mi.tasks.size(); ++t) tasks.push_back(json{{"name", mi.tasks[t]}, {"formula", mi.formulas[t]}});
    for (auto c : mi.clauses) done.push_back(names_of(mi, c));
    memories.push_back(json{{"id", i + 1}, {"formula", mi.formula}, {"tasks", tasks}, {"done", done},
                            {"states", 1u << mi.tasks.size()}});
  }
  json stages = json::array();
  for (auto& s : p.stages) {
    json reads = json::array(), hand = json::array();
    for (auto k : s.reads) reads.push_back(k + 1);
    for (auto k : s.handover) hand.push_back(k + 1);
    stages.push_back(json{
        {"id", s.id + 1},
        {"t0", s.t0},
        {"t1", s.t1},
        {"target", to_string(s.target)},
        {"constraint", to_string(s.constraint)},
        {"terminal", to_string(s.terminal)},
        {"downstream", opt(s.downstream)},
        {"reads", reads},
        {"group", opt(s.group)},
        {"rule", s.rule},
        {"result", s.result},
        {"exactness", s.exactness},
        {"formula", s.formula},
        {"span", span(s.span)},
        {"on_reach", json{{"kind", s.handover.empty() ? "success" : "handover"}, {"stages", hand}}},
        {"bound", s.bound},
        {"solve_once", s.solve_once},
        {"converge", s.converge},
        {"recur", s.recur},
        {"recur_horizon", s.recur_horizon ? json(*s.recur_horizon) : json(nullptr)},
        {"memory", memory_json(s)},
    });
  }
  json groups = json::array();
  for (std::size_t g = 0; g < p.groups.size(); ++g) {
    json ks = json::array();
    for (auto k : p.groups[g].stages) ks.push_back(k + 1);
    groups.push_back(json{{"id", g + 1}, {"stages", ks}, {"t0", p.groups[g].t0}, {"t1", p.groups[g].t1}});
  }
  json preds = json::object();
  for (auto& [n, d] : p.predicates) preds[n] = d;
  return json{{"format", "hjc-plan"},
              {"version", 1},
              {"spec", p.spec},
              {"formula", p.formula},
              {"span", span(p.span)},
              {"bound", p.bound},
              {"clock_samples", p.clock_samples},
              {"notes", p.notes},
              {"jump_times", p.jump_times},
              {"stages", stages},
              {"groups", groups},
              {"memories", memories},
              {"answer", json{{"expr", to_string(p.answer)}, {"stage", opt(p.answer_stage)}}},
              {"predicates", preds}};
}

std::vector<std::string> verify(const Plan& p) {
  std::vector<std::string> errs;
  auto err = [&](std::string s) { errs.push_back(std::move(s)); };
  for (std::size_t i = 0; i < p.stages.size(); ++i) {
    const PlanStage& s = p.stages[i];
    if (s.id != i) err(fmt::format("stage {}: id {} != index", i + 1, s.id + 1));
    if (!(s.t0 < s.t1) || !std::isfinite(s.t0) || !std::isfinite(s.t1))
      err(fmt::format("stage {}: empty or infinite slice [{}, {}]", i + 1, s.t0, s.t1));
    auto check_refs = [&](const Expr& e, const char* what, bool lockstep_ok) {
      auto d = deps(e);
      if (d.control || d.disturbance) err(fmt::format("stage {}: {} mentions an input", i + 1, what));
      std::function<void(const Expr&)> walk = [&](const Expr& x) {
        if (x->op == Op::stage_value) {
          if (x->index == i && s.recur && x->at && *x->at == s.t0 && lockstep_ok) {
            // a recurrence's target reads its own V at clock 0 (the previous pass)
          } else if (x->index >= i) err(fmt::format("stage {}: {} reads stage {}, not solved before", i + 1, what, x->index + 1));
          else if (x->at) {
            if (*x->at != p.stages[x->index].t0)
              err(fmt::format("stage {}: {} reads stage {} at t = {}, not at its t0 = {}", i + 1, what, x->index + 1,
                              *x->at, p.stages[x->index].t0));
          } else {
            const PlanStage& k = p.stages[x->index];
            if (!lockstep_ok) err(fmt::format("stage {}: {} reads stage {} in lockstep", i + 1, what, x->index + 1));
            else if (!s.group || k.group != s.group || k.t0 != s.t0 || k.t1 != s.t1)
              err(fmt::format("stage {}: lockstep read of stage {} outside one group / slice", i + 1, x->index + 1));
          }
        }
        for (auto& a : x->args) walk(a);
      };
      walk(e);
    };
    check_refs(s.target, "r", true);
    check_refs(s.constraint, "q", false);
    check_refs(s.terminal, "l", false);
    if (s.recur && (!s.solve_once || s.group || s.converge || s.downstream))
      err(fmt::format("stage {}: a recurrence is solved once on its own, in relative time", i + 1));
    if (s.downstream && *s.downstream >= i) err(fmt::format("stage {}: downstream is not earlier", i + 1));
    if (s.memory_of && (*s.memory_of >= p.memories.size() ||
                        s.memory >> std::min<std::size_t>(p.memories[*s.memory_of].tasks.size(), 31) != 0))
      err(fmt::format("stage {}: memory state outside its memory", i + 1));
    if (s.downstream && p.stages[*s.downstream].t0 != s.t1 && !s.solve_once)
      err(fmt::format("stage {}: downstream stage {} does not start at t1 = {}", i + 1, *s.downstream + 1, s.t1));
  }
  for (std::size_t g = 0; g < p.groups.size(); ++g) {
    const auto& ks = p.groups[g].stages;
    for (std::size_t j = 1; j < ks.size(); ++j)
      if (ks[j] != ks[j - 1] + 1) err(fmt::format("group {}: stages are not consecutive in solve order", g + 1));
    for (auto k : ks) {
      if (k >= p.stages.size()) { err(fmt::format("group {}: no stage {}", g + 1, k + 1)); continue; }
      if (p.stages[k].t0 != p.groups[g].t0 || p.stages[k].t1 != p.groups[g].t1)
        err(fmt::format("group {}: stage {} is on another slice", g + 1, k + 1));
    }
  }
  auto d = deps(p.answer);
  if (d.control || d.disturbance || d.stage_lockstep) err("answer mentions inputs or lockstep values");
  for (auto k : d.stages)
    if (k >= p.stages.size()) err(fmt::format("answer reads missing stage {}", k + 1));
  return errs;
}

}  // namespace hjc
