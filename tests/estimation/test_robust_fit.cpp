// The robust-fit driver's options: what a calibration hands it (one noise group per triad, the
// given σ kept, the rest started at the kind's typical noise) and what it refuses before any
// solve, over a few cases each, near the edges too (0 and the smallest σ).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "estimation/robust_fit.hpp"
#include "hddcal/core/errors.hpp"

namespace hddcal {
namespace {

TEST(RobustFit, CalibrationOptionsBecomeOneGroupPerTriad) {
  Recording rec;
  rec.triads = {{"acc", TriadKind::Accelerometer}, {"mag1", TriadKind::Magnetometer}, {"mag2", TriadKind::Magnetometer}};
  MlOptions ml;
  ml.acc_sigma_mg = 0.3;  // given
  ml.mag_sigma_nT = 0.0;  // to be estimated
  ml.huber_sigma = 2.5, ml.noise_passes = 4, ml.max_iterations = 17;
  const detail::RobustFitOptions o = detail::robust_fit_options(rec, ml);
  ASSERT_EQ(o.groups.size(), 3u);
  EXPECT_EQ(o.groups[0].given_sigma, 0.3);
  EXPECT_EQ(o.groups[1].given_sigma, 0.0);
  EXPECT_EQ(o.groups[2].typical_sigma, typical_noise(TriadKind::Magnetometer));
  EXPECT_EQ(o.groups[1].floor_sigma, detail::kSigmaFloorRelative * typical_field(TriadKind::Magnetometer));
  EXPECT_EQ(o.huber_sigma, 2.5);
  EXPECT_EQ(o.noise_passes, 4);
  EXPECT_EQ(o.max_iterations, 17);
  EXPECT_NO_THROW(o.validate());
}

TEST(RobustFit, OptionsOutOfRangeAreRefused) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  detail::RobustFitOptions ok;
  ok.groups = {{0.0, 1.0, 0.0}, {std::numeric_limits<double>::denorm_min(), 1e-300, 0.0}};
  EXPECT_NO_THROW(ok.validate());  // 0 (estimated) and the smallest positive σ are both valid
  const auto refused = [](detail::RobustFitOptions o) { EXPECT_THROW(o.validate(), ArgumentError); };
  refused(detail::RobustFitOptions{});  // no groups
  for (double bad : {-1.0, nan, HUGE_VAL}) {
    detail::RobustFitOptions o = ok;
    o.groups[0].given_sigma = bad;
    refused(o);
    o = ok;
    o.groups[1].floor_sigma = bad;
    refused(o);
    o = ok;
    o.huber_sigma = bad;
    refused(o);
  }
  for (double bad : {0.0, -1.0, nan}) {
    detail::RobustFitOptions o = ok;
    o.groups[0].typical_sigma = bad;
    refused(o);
  }
  detail::RobustFitOptions o = ok;
  o.noise_passes = -1;
  refused(o);
  o = ok;
  o.max_iterations = 0;
  refused(o);
}

}  // namespace
}  // namespace hddcal
