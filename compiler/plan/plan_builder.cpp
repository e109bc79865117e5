// The plan under construction: stages, citations, breakpoints, pruning.
#include "compiler/plan/plan_builder.hpp"
#include "compiler/plan/reasons.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace hjc::planning {

std::string result_text(const Citation& c, const PlanStage& s) {
  std::string r = c.base.empty() ? std::string() : c.base + ", ";
  if (!s.downstream) return r + "Theorem 2 (GRA value, last slice)";
  if (c.jump)
    return r + fmt::format("Corollary 1 (Algorithm 1: split at the jump t = {}), downstream = stage {}", s.t1,
                           *s.downstream + 1);
  return r + fmt::format("Theorem 1, downstream = stage {}", *s.downstream + 1);
}

bool same_time(double a, double b) {
  return std::fabs(a - b) <= 1e-9 * std::max({1.0, std::fabs(a), std::fabs(b)});
}

double snap(double x, const std::vector<double>& bps) {
  for (double b : bps)
    if (same_time(x, b)) return b;
  return x;
}

bool covers(double a, double b, double t0, double t1) { return a <= t0 && t1 <= b && a < b; }

Expr avoid_active(const std::vector<GTerm>& gs, double t0, double t1) {
  std::vector<Expr> qs;
  for (auto& g : gs)
    if (covers(g.a, g.b, t0, t1)) qs.push_back(g.s);
  return min(qs);
}

PlanStage avoid_stage(const std::vector<GTerm>& gs, double t0, double t1, std::optional<std::size_t> w_next) {
  PlanStage s;
  s.t0 = t0;
  s.t1 = t1;
  s.constraint = avoid_active(gs, t0, t1);
  s.terminal = w_next ? Expr::stage_value(*w_next, t1) : Expr::inf();
  s.downstream = w_next;
  return s;
}

std::vector<double> chain_breakpoints(Builder& b, const std::vector<double>& ends, std::vector<Branch*> branches,
                                      std::vector<GTerm>& gs, double& B, double& E, Frame fr) {
  const auto bps = b.breakpoints(ends, std::max(B, E), fr);
  // window ends as breakpoints (so that the comparisons of the slices are exact)
  for (Branch* br : branches) {
    br->a = snap(br->a, bps);
    br->b = snap(br->b, bps);
  }
  for (auto& g : gs) {
    g.a = snap(g.a, bps);
    g.b = snap(g.b, bps);
  }
  B = snap(B, bps);
  E = snap(E, bps);
  return bps;
}

std::size_t Builder::add_stage(PlanStage s, Citation c, Frame fr) {
  s.id = plan.stages.size();
  s.solve_once = fr == Frame::nested;
  std::set<std::size_t> reads;
  for (const Expr* e : {&s.target, &s.constraint, &s.terminal})
    for (auto k : deps(*e).stages) reads.insert(k);
  s.reads.assign(reads.begin(), reads.end());
  for (auto k : s.reads)
    if (plan.stages[k].bound) s.bound = true;
  plan.stages.push_back(std::move(s));
  cites.push_back(std::move(c));
  return plan.stages.back().id;
}

std::vector<double> Builder::breakpoints(std::vector<double> ends, double end, Frame fr) {
  ends.push_back(0);
  if (fr == Frame::absolute)
    for (double j : jumps)
      if (j > 0 && j < end) {
        ends.push_back(j);
        used_jumps.insert(j);
      }
  std::sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end(), same_time), ends.end());
  return ends;
}

bool Builder::is_jump(double t, const std::vector<double>& ends) const {
  auto has = [t](const std::vector<double>& v) {
    return std::any_of(v.begin(), v.end(), [t](double x) { return same_time(x, t); });
  };
  return has(jumps) && !has(ends);
}

void Builder::rollback(Mark m) {
  plan.stages.resize(m.stages);
  cites.resize(m.stages);
  plan.groups.resize(m.groups);
  plan.memories.resize(m.memories);
  plan.notes.resize(m.notes);
  plan.clock_samples = m.clock_samples;
}

std::string exactness_text(const Citation& c, const PlanStage& s) {
  if (s.bound) return exact_because::bound;
  return std::string("exact: ") + (c.exact_because.empty() ? std::string(exact_because::gra) : c.exact_because);
}

void Builder::cite_all() {
  for (std::size_t i = 0; i < plan.stages.size(); ++i) {
    plan.stages[i].result = result_text(cites[i], plan.stages[i]);
    plan.stages[i].exactness = exactness_text(cites[i], plan.stages[i]);
  }
}

namespace {

/// Which stages the answer needs: those it reads, what they read, and the
/// whole lockstep group of each.
std::vector<bool> live_stages(const Plan& p, const Expr& answer) {
  std::vector<bool> live(p.stages.size(), false);
  for (auto k : deps(answer).stages) live[k] = true;
  for (std::size_t i = p.stages.size(); i-- > 0;) {
    if (!live[i]) continue;
    for (auto k : p.stages[i].reads) live[k] = true;
    if (p.stages[i].group)
      for (auto k : p.groups[*p.stages[i].group].stages) live[k] = true;
  }
  return live;
}

}  // namespace

Expr drop_unread_stages(Builder& b, const Expr& answer) {
  Plan& p = b.plan;
  const std::size_t n = p.stages.size();
  const std::vector<bool> live = live_stages(p, answer);
  if (std::all_of(live.begin(), live.end(), [](bool l) { return l; })) return answer;
  std::vector<std::size_t> to(n, 0);
  std::size_t next = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (live[i]) to[i] = next++;
  auto remap = [&](const Expr& e) {
    return map_stage_refs(e, [&](std::size_t k, std::optional<double> at) { return Expr::stage_value(to[k], at); });
  };
  auto remap_all = [&](std::vector<std::size_t> ks) {
    for (auto& k : ks) k = to[k];
    return ks;
  };
  std::vector<PlanStage> kept;
  std::vector<Citation> kept_cites;
  for (std::size_t i = 0; i < n; ++i) {
    if (!live[i]) continue;
    PlanStage s = p.stages[i];
    s.id = to[i];
    s.target = remap(s.target);
    s.constraint = remap(s.constraint);
    s.terminal = remap(s.terminal);
    if (s.downstream) s.downstream = to[*s.downstream];
    s.reads = remap_all(s.reads);
    s.handover = remap_all(s.handover);
    kept.push_back(std::move(s));
    kept_cites.push_back(b.cites[i]);
  }
  for (auto& g : p.groups) g.stages = remap_all(g.stages);
  p.stages = std::move(kept);
  b.cites = std::move(kept_cites);
  return remap(answer);
}

}  // namespace hjc::planning
