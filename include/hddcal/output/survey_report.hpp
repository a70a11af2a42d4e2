// A survey run's files: the survey result (formats.md, "Survey result") and the interference
// estimate (`hddcal.interference.v1`).
#pragma once

#include <string>

#include "hddcal/io/sensor_log.hpp"
#include "hddcal/navigation/survey/survey_pipeline.hpp"

namespace hddcal {

/// The survey table's column names: the CSV's header and the keys of Python's survey dict both
/// take them from here, so a column is called the same everywhere.
namespace survey_column {
inline constexpr const char* kAzimuth = "azimuth_deg";          ///< magnetic, corrected (deg)
inline constexpr const char* kPitch = "pitch_deg";
inline constexpr const char* kRoll = "roll_deg";
inline constexpr const char* kInclination = "inclination_deg";  ///< drilling: 90° + pitch
inline constexpr const char* kGravity = "gtotal_mg";            ///< |g| measured (mg)
inline constexpr const char* kField = "btotal_nT";              ///< |B| measured (nT)
inline constexpr const char* kDip = "dip_deg";
inline constexpr const char* kGravityError = "dg_mg";           ///< |g| − the reference's
inline constexpr const char* kFieldError = "db_nT";             ///< |B| − the reference's
inline constexpr const char* kDipError = "ddip_deg";            ///< dip − the reference's
inline constexpr const char* kPass = "pass";
inline constexpr const char* kSigmaAzimuth = "sigma_azimuth_deg";
inline constexpr const char* kSigmaInclination = "sigma_inclination_deg";
inline constexpr const char* kSigmaToolface = "sigma_toolface_deg";
inline constexpr const char* kAzimuthUncorrected = "azimuth_uncorrected_deg";
inline constexpr const char* kAzimuthTrue = "azimuth_true_deg";  ///< corrected, turned by the declination
inline constexpr const char* kThermal = "thermal";
}  // namespace survey_column

/// The survey result of `run` over the rows of `log`: the log's identifying columns, then
/// azimuth_deg (magnetic, corrected), pitch_deg, roll_deg, inclination_deg (90° + pitch),
/// gtotal_mg, btotal_nT, dip_deg, azimuth_<mag>_deg per magnetometer, dg_mg, db_nT, ddip_deg,
/// pass, sigma_azimuth_deg, sigma_inclination_deg, sigma_toolface_deg (empty without a noise
/// σ); with an interference estimate also azimuth_uncorrected_deg, btotal_uncorrected_nT and
/// dip_uncorrected_deg; with a declination also azimuth_true_deg, with its σ sigma_azimuth_true_deg.
std::string survey_to_csv(const SensorLog& log, const SurveyRun& run);

/// The interference estimate as JSON: {"format": "hddcal.interference.v1", "mode", "terms"
/// (name, unit, value, sigma, prior_sigma, determined, why), "theta" (names, values,
/// covariance), "field_H_nT" and "field_map" per magnetometer, "noise", "stations_rejected",
/// "outliers", "notes"}.
std::string interference_to_json(const InterferenceEstimate& estimate);

}  // namespace hddcal
