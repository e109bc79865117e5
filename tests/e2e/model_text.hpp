#pragma once
// Spec text to a model, and the diagnostic a plan of it throws: what the
// end-to-end tests that write their specs inline share.

#include "hjc/hjc.hpp"

#include <gtest/gtest.h>

#include <string>

namespace hjc::test {

/// The model of spec text, as if read from a file called `name`.
inline hjc::Model model_of(const std::string& text, const std::string& name = "spec.stl") {
  return hjc::build_model(hjc::parse_string(text, name).take());
}

/// The first diagnostic `plan` throws for `spec` of `text` (a test failure when it plans).
inline hjc::Diagnostic refusal(const std::string& text, const std::string& spec, const std::string& name = "spec.stl") {
  try {
    (void)hjc::plan(model_of(text, name), spec);
  } catch (const hjc::DiagnosticError& e) {
    return e.diagnostics().at(0);
  }
  ADD_FAILURE() << spec << " was planned";
  return {};
}

}  // namespace hjc::test
