// The simulated Aurora: precision, accuracy, dropped frames, volume, distortion, and coils
// rigidly mounted so the calibration vectors of Alg 3.1/3.2 exist.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "cathnav/sim/plant.hpp"
#include "sim/plant_test_support.hpp"

namespace cathnav::sim {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

double angleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a * b.conjugate()).angle() * kRadToDeg;
}

struct Stats {
  double position_rms_mm = 0.0;      ///< RMS distance from the sample mean
  double orientation_rms_deg = 0.0;  ///< RMS angle from the mean rotation
  Eigen::Vector3d mean_error_mm = Eigen::Vector3d::Zero();
  double mean_angle_error_deg = 0.0;
};

/// N frames of one coil of a motionless plant.
Stats frameStats(CathLabPlant& plant, SensorSlot slot, int n) {
  const model::SensorPose truth = plant.truth().sensors[static_cast<int>(slot)];
  std::vector<model::SensorPose> poses;
  for (int i = 0; i < n; ++i) poses.push_back(plant.measure(0.025 * (i + 1))[static_cast<int>(slot)].pose);
  Stats s;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector4d qsum = Eigen::Vector4d::Zero();
  for (const auto& p : poses) {
    mean += p.position_mm;
    Eigen::Quaterniond q = p.orientation * truth.orientation.conjugate();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    qsum += q.coeffs();
  }
  mean /= n;
  const Eigen::Quaterniond qmean(Eigen::Vector4d(qsum.normalized()));
  double ss = 0.0, sa = 0.0;
  for (const auto& p : poses) {
    ss += (p.position_mm - mean).squaredNorm();
    const double a = angleDeg(p.orientation * truth.orientation.conjugate(), qmean);
    sa += a * a;
  }
  s.position_rms_mm = std::sqrt(ss / n);
  s.orientation_rms_deg = std::sqrt(sa / n);
  s.mean_error_mm = mean - truth.position_mm;
  s.mean_angle_error_deg = Eigen::AngleAxisd(qmean).angle() * kRadToDeg;
  return s;
}

TEST(SimulatedAurora, PrecisionMatchesTheAuroraFigures) {
  CathLabPlant plant(testing::stillPlantParams());
  const Stats s = frameStats(plant, SensorSlot::Base, 4000);
  EXPECT_NEAR(s.position_rms_mm, 0.4, 0.02);      // §3.3: 0.4 mm precision (3-D RMS)
  EXPECT_NEAR(s.orientation_rms_deg, 0.2, 0.01);  // §3.3: 0.2°
}

TEST(SimulatedAurora, AccuracyIsAPerSeedBiasOfAboutTheAuroraFigure) {
  // The bias is fixed for a seed; across seeds its RMS is the accuracy figure.
  double ss = 0.0, sa = 0.0;
  const int seeds = 120;
  for (int seed = 1; seed <= seeds; ++seed) {
    CathLabPlant plant(testing::stillPlantParams(), static_cast<std::uint64_t>(seed));
    const Stats s = frameStats(plant, SensorSlot::Reference, 100);
    ss += s.mean_error_mm.squaredNorm();
    sa += s.mean_angle_error_deg * s.mean_angle_error_deg;
  }
  EXPECT_NEAR(std::sqrt(ss / seeds), 0.6, 0.08);  // §3.3: 0.6 mm accuracy
  EXPECT_NEAR(std::sqrt(sa / seeds), 0.4, 0.06);  // §3.3: 0.4°
}

TEST(SimulatedAurora, BiasOfTheTipCoilSeenFromTheBaseCoilIsSmall) {
  // EM errors are smooth in space and mostly rigid: the catheter model works on S2 in the S1
  // frame (3.12)/(3.13), which keeps only the small non-rigid part of the bias.
  double ss = 0.0;
  const int seeds = 40;
  for (int seed = 1; seed <= seeds; ++seed) {
    CathLabPlant plant(testing::stillPlantParams(), static_cast<std::uint64_t>(seed));
    const PlantTruth tr = plant.truth();
    const Eigen::Vector3d truth =
        tr.sensors[0].orientation.conjugate() * (tr.sensors[1].position_mm - tr.sensors[0].position_mm);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i = 0; i < 200; ++i) {
      const TrackerSample s = plant.measure(0.025 * (i + 1));
      mean += s[0].pose.orientation.conjugate() * (s[1].pose.position_mm - s[0].pose.position_mm);
    }
    ss += (mean / 200.0 - truth).squaredNorm();
  }
  EXPECT_LT(std::sqrt(ss / seeds), 0.25);  // against 0.6 mm on each coil alone
}

TEST(SimulatedAurora, ACoilReadsWhereTrackedPositionOfSaysPlusNoise) {
  // trackedPositionOf is the field's accuracy error at a point: the mean reading of a coil
  // there (here the tip coil, standing still) converges to it, and it is off the truth by
  // about the Aurora's accuracy, not by zero.
  CathLabPlant plant(testing::stillPlantParams(), 3);
  const PlantTruth tr = plant.truth();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const int n = 400;
  for (int i = 0; i < n; ++i) mean += plant.measure(0.025 * (i + 1))[1].pose.position_mm;
  mean /= n;
  const double t_mid = 0.025 * (n / 2);
  const Eigen::Vector3d expected = plant.trackedPositionOf(tr.sensors[1].position_mm, t_mid);
  // Noise 0.4 mm RMS over 400 frames: 0.02 mm; the slow drift adds less than 0.01 mm here.
  EXPECT_LT((mean - expected).norm(), 0.08);
  EXPECT_GT((expected - tr.sensors[1].position_mm).norm(), 0.05);
  EXPECT_LT((expected - tr.sensors[1].position_mm).norm(), 3.0);
}

TEST(SimulatedAurora, OccasionalFramesGoMissingAtTheConfiguredRate) {
  PlantParams p = testing::stillPlantParams();
  p.tracker.missing_probability = 0.05;
  CathLabPlant plant(p);
  int missing = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) missing += plant.measure(0.025 * (i + 1))[1].missing ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(missing) / n, 0.05, 0.012);
}

TEST(SimulatedAurora, ForcedMissingSpanAffectsOnlyThatSensorAndSpan) {
  CathLabPlant plant(testing::stillPlantParams());
  plant.forceSensorMissing(SensorSlot::Tip, 1.0, 2.0);
  EXPECT_FALSE(plant.measure(0.99)[1].missing);
  EXPECT_TRUE(plant.measure(1.0)[1].missing);
  EXPECT_TRUE(plant.measure(1.99)[1].missing);
  EXPECT_FALSE(plant.measure(1.995)[0].missing);
  EXPECT_FALSE(plant.measure(2.0)[1].missing);
}

TEST(SimulatedAurora, ReferenceCoilPulledOutOfVolumeIsFlaggedButStillReported) {
  CathLabPlant plant(testing::stillPlantParams());
  plant.forceReferenceOutOfVolume(3.0, 4.0);
  const TrackerSample before = plant.measure(2.9);
  const TrackerSample during = plant.measure(3.5);
  const TrackerSample after = plant.measure(4.1);
  EXPECT_FALSE(before[2].out_of_volume);
  EXPECT_TRUE(during[2].out_of_volume);
  EXPECT_FALSE(during[2].missing);
  EXPECT_FALSE(during[0].out_of_volume);
  EXPECT_FALSE(after[2].out_of_volume);
}

TEST(TrackerErrorModel, VolumeFlagsFollowTheCharacterizedVolume) {
  TrackerErrorParams p = testing::defaultPlantParams().tracker;
  TrackerErrorModel m(p, Eigen::Vector3d(0, 0, -200), 5);
  model::SensorPose pose;
  pose.position_mm = {0.0, 0.0, -300.0};
  auto r = m.read(SensorSlot::Base, pose, 0.0);
  EXPECT_FALSE(r.out_of_volume || r.partially_out_of_volume || r.missing);
  pose.position_mm = {p.volume_max_mm.x() - 0.5 * p.partial_margin_mm, 0.0, -300.0};
  r = m.read(SensorSlot::Base, pose, 0.0);
  EXPECT_TRUE(r.partially_out_of_volume);
  EXPECT_FALSE(r.out_of_volume);
  pose.position_mm = {0.0, p.volume_min_mm.y() - 1.0, -300.0};
  r = m.read(SensorSlot::Base, pose, 0.0);
  EXPECT_TRUE(r.out_of_volume);
  EXPECT_FALSE(r.missing);
  pose.position_mm = {0.0, 0.0, p.volume_max_mm.z() + p.lost_margin_mm + 1.0};
  EXPECT_TRUE(m.read(SensorSlot::Base, pose, 0.0).missing);  // far outside: no solution at all
}

TEST(SimulatedAurora, FieldDistortionRaisesTheRmsIndicatorAndTheNoise) {
  CathLabPlant plant(testing::stillPlantParams());
  const Stats calm = frameStats(plant, SensorSlot::Tip, 1000);
  const double calm_rms = plant.measure(100.0)[1].rms_error;
  plant.setFieldDistortion(1.0);
  double rms_sum = 0.0;
  for (int i = 0; i < 200; ++i) rms_sum += plant.measure(200.0 + 0.025 * i)[1].rms_error;
  EXPECT_LT(calm_rms, 0.1);
  EXPECT_NEAR(rms_sum / 200.0, 0.05 + 0.5, 0.02);
  CathLabPlant distorted(testing::stillPlantParams());
  distorted.setFieldDistortion(1.0);
  const Stats d = frameStats(distorted, SensorSlot::Tip, 1000);
  EXPECT_NEAR(d.position_rms_mm, 2.0 * calm.position_rms_mm, 0.1);
  EXPECT_GT((d.mean_error_mm - calm.mean_error_mm).norm(), 1.0);  // distortion also biases
  EXPECT_THROW(plant.setFieldDistortion(-1.0), std::invalid_argument);
}

TEST(SimulatedAurora, UnpluggedCoilIsReportedAsSuch) {
  CathLabPlant plant(testing::stillPlantParams());
  plant.setSensorPluggedIn(SensorSlot::Reference, false);
  const TrackerSample s = plant.measure(0.1);
  EXPECT_FALSE(s[2].plugged_in);
  EXPECT_TRUE(s[2].missing);
  EXPECT_TRUE(s[0].plugged_in);
}

TEST(SensorMounts, CalibrationVectorsAreConstantInTheSensorFrames) {
  // Alg 3.1–3.3: O1 = S1 + R_S1·v1, O4 = S2 + R_S2·v4, O6 = S2 + R_S2·v6 with fixed v's, in
  // free motion and in contact alike (the coils are rigid on the shaft and the tip segment).
  const PlantParams params = testing::defaultPlantParams();
  CathLabPlant plant(params);
  Eigen::Vector3d v1_ref = Eigen::Vector3d::Zero(), v4_ref = Eigen::Vector3d::Zero(), v6_ref = Eigen::Vector3d::Zero();
  bool first = true, saw_contact = false;
  double t = 0.0;
  model::HandlePosition h = plant.startHandle();
  for (int i = 0; i < 400; ++i) {
    h.knob_deg = plant.startHandle().knob_deg + 12.0 * std::sin(0.02 * i);
    h.twist_deg = 90.0 * std::sin(0.013 * i);
    h.travel_mm = plant.startHandle().travel_mm + 8.0 * std::sin(0.011 * i);
    plant.advance(h, t += 0.05);
    const PlantTruth tr = plant.truth();
    saw_contact = saw_contact || tr.in_contact;
    const model::SensorPose& s1 = tr.sensors[0];
    const model::SensorPose& s2 = tr.sensors[1];
    const Eigen::Vector3d v1 = s1.orientation.conjugate() * (tr.o1_mm - s1.position_mm);
    const Eigen::Vector3d v4 = s2.orientation.conjugate() * (tr.o4_mm - s2.position_mm);
    const Eigen::Vector3d v6 = s2.orientation.conjugate() * (tr.o6_mm - s2.position_mm);
    if (first) {
      v1_ref = v1, v4_ref = v4, v6_ref = v6;
      first = false;
    }
    EXPECT_LT((v1 - v1_ref).norm(), 1e-9);
    EXPECT_LT((v4 - v4_ref).norm(), 1e-9);
    EXPECT_LT((v6 - v6_ref).norm(), 1e-9);
  }
  EXPECT_TRUE(saw_contact);  // the sweep also exercised the wall
  // (3.1)/(3.2): v = a + b with a = ±l_s/2 along the coil and |b| = r_s + r_c.
  EXPECT_NEAR(v1_ref.z(), 4.5, 1e-9);
  EXPECT_NEAR(v1_ref.head<2>().norm(), 1.57, 1e-9);
  EXPECT_NEAR(v4_ref.z(), -4.5, 1e-9);
  EXPECT_NEAR(v4_ref.head<2>().norm(), 1.57, 1e-9);
  EXPECT_NEAR((v6_ref - v4_ref).norm(), params.catheter.tip_length_mm, 1e-9);
}

TEST(SensorMounts, BaseCoilTwistsWithTheShaftBase) {
  // (3.4) measures θ2 from the rotation of S1 about its z axis.
  CathLabPlant plant(testing::stillPlantParams());
  const Eigen::Quaterniond q0 = plant.truth().sensors[0].orientation;
  const double th0 = plant.truth().joints.theta2_rad;
  model::HandlePosition h = plant.startHandle();
  h.twist_deg = 60.0;
  plant.advance(h, 1.0);
  const PlantTruth tr = plant.truth();
  EXPECT_NEAR(angleDeg(tr.sensors[0].orientation, q0), (tr.joints.theta2_rad - th0) * kRadToDeg, 1e-6);
  EXPECT_GT(tr.joints.theta2_rad - th0, 0.5);
}

}  // namespace
}  // namespace cathnav::sim
