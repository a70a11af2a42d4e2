// A formula read from a table (an error model's weighting functions), evaluated by muparser.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace hddcal {

/// An arithmetic expression over named variables, as the OWSG error-model tables write them
/// (`Sin(Inc) * Cos(AzM) / (BField * Cos(Dip))`). Names are case-insensitive; the functions
/// are muparser's (sin, cos, tan, asin, acos, atan, abs, sqrt, exp, ln, log10, min, max, …)
/// plus `sqr` (the spreadsheet's square root) and the constant `pi`; `^` is the power.
/// An empty text is the constant 0. Evaluation is not thread-safe: copy the formula per thread.
class Formula {
 public:
  /// Compiles `text` against `variables` (lower-case names, their order that of the values
  /// passed to evaluate). Throws ArgumentError naming the 1-based character where the text is
  /// wrong and why (an unknown name, a missing parenthesis).
  Formula(const std::string& text, std::vector<std::string> variables);
  Formula(const Formula& other);
  Formula& operator=(const Formula& other);
  Formula(Formula&&) noexcept;
  Formula& operator=(Formula&&) noexcept;
  ~Formula();

  /// The value at `values` (one per variable, in the order given at construction).
  double evaluate(std::span<const double> values) const;
  /// True when the formula reads `variable` (lower case).
  bool uses(const std::string& variable) const;
  bool is_zero_text() const { return text_.empty(); }
  const std::string& text() const { return text_; }

 private:
  struct Impl;
  std::string text_;
  std::vector<std::string> variables_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hddcal
