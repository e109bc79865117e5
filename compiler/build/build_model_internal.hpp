// The ModelBuilder behind build_model() (build_model.hpp), shared by the
// files that hold its parts: build_model.cpp (the driver, declarations, the
// system and its affine split), build_model_expressions.cpp,
// build_model_shapes.cpp (shapes and their signed distances) and
// build_model_formulas.cpp (negation normal form). Internal to compiler/.
#pragma once
#include "compiler/build/build_model.hpp"
#include "compiler/model/constant.hpp"
#include "grammar/messages.hpp"

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace hjc::model_building {

/// A shape (through sdf() it becomes a signed-distance expression).
struct Shape {
  enum class Kind { box, ball, halfspace, polygon, union_, intersect, complement };
  Kind kind = Kind::box;
  std::vector<Expr> a, b;  // box: lo, hi; ball: center; halfspace: normal
  Expr r;                  // ball: radius; halfspace: offset
  std::vector<std::vector<double>> vertices;
  std::vector<Shape> kids;
  SourceSpan span;
};

/// What an expression evaluates to while checking.
struct Val {
  enum class Kind { scalar, vector, shape };
  Kind kind = Kind::scalar;
  Expr s;
  std::vector<Expr> v;
  std::shared_ptr<Shape> shape;
  SourceSpan span;
};

struct InputRef {
  const InputIR* input = nullptr;
  bool control = true;
};

struct Fatal {};  // an error already recorded; unwind the current item

class ModelBuilder {
 public:
  explicit ModelBuilder(const ast::SpecFile& f) : f_(f) {}

  Model run();

 private:
  const ast::SpecFile& f_;
  const ConstantLookup constants_ = constants_of(f_);
  Model m_;
  std::vector<Diagnostic> diags_;
  std::map<std::string, std::size_t> states_;
  std::map<std::string, Val> consts_;           // constant params
  std::map<std::string, const ast::Param*> fns_;  // params that are functions of t
  std::map<std::string, Val> lets_;
  std::map<std::string, Expr> preds_;
  std::vector<std::map<std::string, Val>> locals_;  // arguments of parameter functions

  std::set<std::string, std::less<>> failed_;      // lets and preds whose error is recorded

  /// Runs f; false when it stopped at a recorded error.
  template <class F>
  bool try_item(F&& f) {
    try {
      f();
      return true;
    } catch (const Fatal&) {
      return false;
    }
  }

  void error(SourceSpan span, std::string msg, std::vector<Diagnostic::Note> notes = {}) {
    Diagnostic d;
    d.file = f_.source ? f_.source->name() : "";
    d.span = span;
    d.message = std::move(msg);
    d.notes = std::move(notes);
    diags_.push_back(std::move(d));
  }
  [[noreturn]] void fatal(SourceSpan span, std::string msg, std::vector<Diagnostic::Note> notes = {}) {
    error(span, std::move(msg), std::move(notes));
    throw Fatal{};
  }
  /// validate() reports every user error that is not the builder's own
  /// (affinity, shape dimensions): meeting one here is a bug of hjc.
  [[noreturn]] static void unreachable(const char* what) {
    throw std::logic_error(say<msg::internal_error_model_builder>(what));
  }

  std::size_t dims() const { return m_.system.dims(); }
  Expr x(std::size_t i) const { return Expr::state(i, m_.system.states[i].name); }
  static Val sv(Expr e, SourceSpan span) {
    Val v;
    v.kind = Val::Kind::scalar;
    v.s = std::move(e);
    v.span = span;
    return v;
  }

  // ---- declarations and the system (build_model.cpp)
  double constant(const ast::Expr& e) const;
  std::vector<double> constants(const ast::Expr& e, std::size_t n) const;
  void param(const ast::Param& p);
  void state(const ast::StateAxis& a);
  void input(const ast::Input& in);
  void dynamics(const ast::System& sys);
  bool affine(const Expr& e) const;
  Expr culprit(const Expr& e) const;

  // ---- expressions (build_model_expressions.cpp)
  Expr scalar(const Val& v, SourceSpan span);
  std::vector<Expr> vec(const Val& v, std::size_t n, SourceSpan span);
  const Val* local(const std::string& name) const;
  Val name(const ast::Expr& e);
  std::optional<InputRef> find_input(const std::string& n) const;
  Val input_val(const InputRef& r, std::optional<std::size_t> index, const ast::Expr& e);
  Val eval(const ast::Expr& e);
  Val index_val(const ast::Expr& e);
  Val binary_val(const ast::Expr& e);
  std::vector<const ast::Expr*> args_of(const ast::Expr& e, const std::vector<std::string>& names);
  Val shape_val(Shape s);
  Shape shape_of(const ast::Expr& e);
  Val call(const ast::Expr& e);
  Val function_call(const ast::Expr& e, const ast::Param& p);

  // ---- shapes (build_model_shapes.cpp)
  Val shape_call(const ast::Expr& e);
  void check_dims(std::size_t n, SourceSpan span);
  Expr sdf(const Shape& s);

  // ---- formulas (build_model_formulas.cpp)
  Interval interval(const ast::Interval& i);
  Formula formula(const ast::Formula& f, bool neg);
};

}  // namespace hjc::model_building
