// Physical plausibility of readings, shared by every reader: each reading within what its
// sensor can show at rest in the Earth's fields, and each triad's median magnitude within the
// range of its unit (a file in g, m/s², µT or G is caught by the median).
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <string>

#include "hddcal/core/recording.hpp"

namespace hddcal {

/// Limits of the readers (units as the readings: mg, nT).
struct ReadOptions {
  /// Median |acc| must lie in this range (mg); 1 g = 1000 mg.
  double min_gravity_mg = 500.0, max_gravity_mg = 2000.0;
  /// Median |mag| must lie in this range (nT); the Earth's field is 22,000–67,000 nT.
  double min_field_nT = 5000.0, max_field_nT = 200000.0;
  /// Every single accelerometer reading of a static unit: |a| within this range (mg). A
  /// MEMS accelerometer at rest reads 1 g plus its offset (tens of mg); 0.2–4 g leaves room
  /// for a bump, never for a wrong unit or a corrupt value.
  double min_acc_reading_mg = 200.0, max_acc_reading_mg = 4000.0;
  /// Every single magnetometer reading: |m| at most this (nT). The Earth's field, offsets of
  /// several µT and the housing's magnetisation stay far below 0.5 mT.
  double max_mag_reading_nT = 500000.0;
  /// Every coil-field reading (half-difference): |b| at most this (nT); a 2000 A·m² coil at
  /// 0.5 m gives ~3·10⁶ nT.
  double max_coil_reading_nT = 1.0e7;
  /// A coil's moment (A·m²): more than 0 and at most this. An excitation coil of a drill
  /// head has ~10³ A·m²; 10⁶ would need a magnet the size of a house.
  double max_coil_moment_Am2 = 1.0e6;
  /// Polled while a file is read (every megabyte, every few thousand rows): when it becomes
  /// true the reader throws Interrupted. The CLI points it at its SIGINT/SIGTERM flag.
  const std::atomic<bool>* stop = nullptr;
  /// Throws ArgumentError for a range not finite, not positive or inverted.
  void validate() const;
};

/// Why `reading` (of a triad of `kind`; `coil`: a coil-field half-difference, nT) is no value its
/// sensor can give within `options`' limits, as "5000 mg is outside the 200 to 4000 mg of an
/// accelerometer at rest" (|reading| first); empty when it is plausible. The one per-reading check:
/// the readers add the file, line and column, procedure/coverage.hpp's check_readings the step.
std::string implausible_reading(const Eigen::Vector3d& reading, TriadKind kind, bool coil,
                                const ReadOptions& options = {});

/// Why `median`, the median magnitude of a triad's `what` ("readings", "samples"; mg or nT), is
/// outside its unit's range in `options`, as "accelerometer 'acc' samples have a median magnitude
/// of 1, expected 500 to 2000 mg; it looks like g"; empty when it is within. The readers add
/// the file, line and column of the triad's first reading.
std::string implausible_median(double median, const Triad& triad, const char* what, const ReadOptions& options = {});

/// The unit a magnitude outside its sensor's range looks like, as "; it looks like g" (an
/// accelerometer's 0.5–2, or m/s² for 5–20) or µT (a magnetometer's 10–100, or G for
/// 0.1–1); empty when none fits.
std::string unit_hint(TriadKind kind, double magnitude);

/// Reference values checked as the readings are: a total field (nT) or gravity (mg) given by
/// a user must be finite and within the readers' median range (`options`), else
/// ArgumentError: "`what` 48.332 nT is outside 5000 to 200000 nT; it looks like µT".
void check_reference_field(double field_nT, const std::string& what, const ReadOptions& options = {});
void check_reference_gravity(double gravity_mg, const std::string& what, const ReadOptions& options = {});
/// A field's total above which its dip is never within ±π/2 degrees (nT): the weakest fields,
/// 25 000–42 000 nT, lie along the magnetic equator, where the dip is near 0.
inline constexpr double kMinFieldOfSteepDip_nT = 45000.0;
/// A dip (deg, positive down) given by a user: within ±90°, and not a value of ±π/2 or less
/// with a total field beyond kMinFieldOfSteepDip_nT (radians); else ArgumentError naming `what`.
void check_reference_dip(double dip_deg, double field_nT, const std::string& what);
/// A coil moment given by a user (A·m², N): finite, its magnitude within (0, max]; else
/// ArgumentError naming `what`.
void check_coil_moment(const Eigen::Vector3d& moment_Am2, const std::string& what, const ReadOptions& options = {});

}  // namespace hddcal
