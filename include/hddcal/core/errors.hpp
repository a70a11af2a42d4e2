// Typed errors of the hddcal library. The library never prints and never exits: it throws
// one of these, and the command-line tool turns it into one line on stderr.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hddcal {

/// Base of every error hddcal throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input data: a file that cannot be read or does not follow `formats.md`.
/// `line` and `column` are 1-based; 0 means "not applicable" (e.g. an unreadable path).
class InputError : public Error {
 public:
  InputError(std::string file, std::size_t line, std::size_t column, std::string what);
  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }
  std::size_t column() const noexcept { return column_; }
  /// The bare message, without the "file:line:column: " prefix of what().
  const std::string& message() const noexcept { return message_; }

 private:
  std::string file_;
  std::size_t line_;
  std::size_t column_;
  std::string message_;
};

/// The recording cannot determine a parameter of the model (a rotation missing, half a turn,
/// too few steps, a rank-deficient Fisher information). The message names what is missing.
class ObservabilityError : public Error {
 public:
  using Error::Error;
};

/// The numerical solver failed (no convergence, non-finite cost).
class SolverError : public Error {
 public:
  using Error::Error;
};

/// An invalid argument or option passed to the library (not a data problem).
class ArgumentError : public Error {
 public:
  using Error::Error;
};

/// Inputs each well-formed that contradict each other or their model far beyond their σ:
/// another unit's calibration, coil fixes in another frame or units than the path, a tracking
/// log that is not of its station. An answer would be confidently wrong, so there is none; the
/// message names the size of the disagreement and its likely cause.
class InconsistentError : public Error {
 public:
  using Error::Error;
};

/// The site's reference field and what the run measured disagree far beyond the reference's
/// σ (a wrong site or date, readings in other units, interference beyond what the run can
/// estimate): every true azimuth would be off by the difference.
class ReferenceMismatchError : public InconsistentError {
 public:
  using InconsistentError::InconsistentError;
};

/// Work stopped on request (the caller's stop flag, an interrupt) before any output was made.
class Interrupted : public Error {
 public:
  Interrupted() : Error("interrupted") {}
};

/// Longest piece of a value echoed in an error message (characters): a message fits a line.
inline constexpr std::size_t kMaxEchoedChars = 40;
/// `text` cut to `max` characters (whole UTF-8 characters) for an error message, with its
/// length where cut: "1/Cos(pi/2)*… (200000 characters)"; one line of text whatever it holds
/// (control characters as spaces, bytes that are no UTF-8 as '?').
std::string excerpt(std::string_view text, std::size_t max = kMaxEchoedChars);
/// Whether `text` is valid UTF-8 (a text read from a file that may be damaged).
bool is_valid_utf8(std::string_view text);

}  // namespace hddcal
