// The plant is not the nominal model, by the amounts the thesis measured: chapter 4's
// twist-sweep errors at the three pressure bands, the in-vivo error of chapter 5, and the
// three RA landmarks reachable from the mid-RA start with the TRUE shaft.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "cathnav/common/numbers.hpp"
#include "cathnav/model/kinematics.hpp"
#include "cathnav/sim/plant.hpp"
#include "sim/plant_test_support.hpp"

namespace cathnav::sim {
namespace {

const model::CatheterParams kNominal{50.0, 5.0, 1.17};

/// Chapter-4 pipeline on noise-free truth: θ3 from the chord elevation (3.5), d1 and θ2 as
/// measured at the base, then the nominal model's tip against the true tip in the base frame.
double chapterFourError(const PlantTruth& tr) {
  const Eigen::Isometry3d T_base_tracker = tr.T_tracker_base.inverse();
  const Eigen::Vector3d chord = T_base_tracker * tr.o4_mm - T_base_tracker * tr.o1_mm;
  const double theta3 = std::asin(chord.z() / chord.norm());
  const model::ShaftJoints q{tr.joints.d1_mm, tr.joints.theta2_rad, theta3};
  return (model::tipPosition(kNominal, q) - T_base_tracker * tr.o6_mm).norm();
}

double twistSweepError(double pressure_mmHg) {
  CathLabPlant plant(testing::benchPlantParams());
  plant.setChamberPressure(pressure_mmHg);
  double sum = 0.0, t = 0.0;
  int n = 0;
  model::HandlePosition h{127.0, 0.0, 30.0};  // §4.3.2: twist up to 360° both ways, 5° steps
  for (int i = -72; i <= 72; ++i) {
    h.twist_deg = 5.0 * (72 - std::abs(i)) * (i < 0 ? -1.0 : 1.0);
    plant.advance(h, t += 0.1);
    const PlantTruth tr = plant.truth();
    EXPECT_FALSE(tr.in_contact);
    sum += chapterFourError(tr);
    ++n;
  }
  return sum / n;
}

TEST(PlantModelError, TwistSweepOnTheBenchGrowsWithPressureAsInTable42) {
  const double low = twistSweepError(5.0), mid = twistSweepError(15.0), high = twistSweepError(25.0);
  // Table 4.2: 0.25 ± 0.11, 0.74 ± 0.25, 2.23 ± 1.53 mm; here from the plant's truth, without
  // the tracker's noise and bias that `cathnav-cli characterize` adds.
  EXPECT_GT(low, 0.1) << low;
  EXPECT_LT(low, 0.36) << low;
  EXPECT_GT(mid, 0.49) << mid;
  EXPECT_LT(mid, 0.99) << mid;
  EXPECT_GT(high, 0.70) << high;
  EXPECT_LT(high, 3.76) << high;
  // It rises band to band (table 4.2: ×3 each time; ×2 or more here).
  EXPECT_GT(mid, 2.0 * low);
  EXPECT_GT(high, 2.0 * mid);
}

/// |O1O4| against the constant-curvature chord for the same tip turn (the d4 error of §4.3), on
/// the bench in free air at 0 mmHg with the catheter's curvature profile set to `eta_ref`.
std::vector<std::pair<double, double>> chordErrorsOverDeflection(double eta_ref) {
  PlantParams p = testing::benchPlantParams();
  p.curvature.mid_excess_at_reference = eta_ref;
  p.curvature.distal_gradient = 0.0;  // the mid-section term alone
  p.pressure.bend_at_zero_mm = 0.0;  // no load: the profile alone
  p.pressure.bend_growth_mm = 0.0;
  CathLabPlant plant(p);
  plant.setChamberPressure(0.0);
  std::vector<std::pair<double, double>> out;  // (deflection deg, d4 error mm)
  double t = 0.0;
  for (double knob = 14.0; knob <= 40.0; knob += 2.0) {
    plant.advance({127.0, 0.0, knob}, t += 0.1);
    const PlantTruth tr = plant.truth();
    const Eigen::Isometry3d T_base_tracker = tr.T_tracker_base.inverse();
    const Eigen::Vector3d chord = T_base_tracker * tr.o4_mm - T_base_tracker * tr.o1_mm;
    // The turn of the tip segment against the base axis: what the two coils measure (3.5).
    const Eigen::Vector3d tip_dir = (T_base_tracker * tr.o6_mm - T_base_tracker * tr.o4_mm).normalized();
    const double turn = std::acos(std::clamp(tip_dir.z(), -1.0, 1.0));
    const double L = p.catheter.bending_length_mm;
    const double cc_chord = turn < 1e-9 ? L : 2.0 * L / turn * std::sin(0.5 * turn);
    out.emplace_back(turn / kDegToRad, chord.norm() - cc_chord);
  }
  return out;
}

TEST(PlantModelError, AnUnevenBendShortensTheChordMoreTheFurtherTheShaftIsBent) {
  // Without a profile the section is a circular arc: chord and tip turn agree with (2.2).
  for (const auto& [deflection, err] : chordErrorsOverDeflection(0.0)) EXPECT_NEAR(err, 0.0, 1e-6) << deflection;
  // With one (η = 0.45 at 70°, growing as (θ/70°)^6), the bend gathers mid-section: the chord is
  // shorter than the arc's, barely below 30° and by about a millimetre near 80° (§4.3: d4 errors of
  // 0.2–0.7 mm in free air, up to 3 mm in full motion).
  const auto with = chordErrorsOverDeflection(0.45);
  double previous = 0.0;
  for (const auto& [deflection, err] : with) {
    EXPECT_LE(err, 1e-9) << deflection;
    EXPECT_LE(err, previous + 1e-9) << "the shortening grows with the bend, at " << deflection;
    previous = err;
    if (deflection < 30.0) {
      EXPECT_GT(err, -0.05) << deflection;
    }
  }
  ASSERT_GT(with.back().first, 75.0);
  EXPECT_LT(with.back().second, -0.4);
  EXPECT_GT(with.back().second, -2.0);
}

TEST(PlantModelError, TheDistalGradientMovesTheSectionsEndMoreTheFurtherTheShaftIsBent) {
  // ε < 0: the distal part (the tip coil's) bends less than the proximal. Like η it grows as
  // (θ/70°)^6, so the section's end leaves the arc of (2.2) only at large bends, while the tip
  // still turns by θ (the coils' (3.5) reading), at 0 mmHg in free air.
  PlantParams p = testing::benchPlantParams();
  p.curvature.mid_excess_at_reference = 0.0;
  p.curvature.distal_gradient = -0.1;
  p.pressure.bend_at_zero_mm = 0.0;
  p.pressure.bend_growth_mm = 0.0;
  CathLabPlant plant(p);
  plant.setChamberPressure(0.0);
  double t = 0.0, previous = 0.0, last_deflection = 0.0;
  for (double knob = 14.0; knob <= 40.0; knob += 2.0) {
    plant.advance({127.0, 0.0, knob}, t += 0.1);
    const PlantTruth tr = plant.truth();
    const Eigen::Isometry3d T_base_tracker = tr.T_tracker_base.inverse();
    const Eigen::Vector3d o4 = T_base_tracker * tr.o4_mm;
    const double off_arc = (o4 - model::bendEndPosition(p.catheter, tr.joints)).norm();
    const Eigen::Vector3d tip_dir = (T_base_tracker * tr.o6_mm - o4).normalized();
    const double turn = std::acos(std::clamp(tip_dir.z(), -1.0, 1.0));
    EXPECT_NEAR(turn, 2.0 * (kHalfPi - tr.joints.theta3_rad), 1e-6) << "the tip turn is the joints' " << knob;
    EXPECT_GE(off_arc, previous - 1e-9) << "grows with the bend, knob " << knob;
    if (tr.deflection_deg < 35.0) {
      EXPECT_LT(off_arc, 0.05) << tr.deflection_deg;
    }
    previous = off_arc;
    last_deflection = tr.deflection_deg;
  }
  ASSERT_GT(last_deflection, 70.0);
  EXPECT_GT(previous, 0.3);
  EXPECT_LT(previous, 3.0);
}

TEST(PlantModelError, InVivoFreeMotionErrorIsTwoToFiveMillimetres) {
  // Chapter 5 (tables 5.1, 5.2): the nominal model at the true joints misses the beating-heart
  // tip by 2–5 mm: true L and d7, flow load and cardiac flex of the shaft.
  const PlantParams p = testing::defaultPlantParams();
  CathLabPlant plant(p);
  double sum = 0.0, t = 0.0;
  int n = 0;
  for (int i = 0; i < 600; ++i) {
    model::HandlePosition h = p.start_handle;
    h.knob_deg += 2.0 * std::sin(0.01 * i);
    h.twist_deg = 60.0 * std::sin(0.013 * i);
    plant.advance(h, t += 0.025);
    const PlantTruth tr = plant.truth();
    ASSERT_FALSE(tr.in_contact);
    sum += (model::tipPosition(kNominal, tr.joints) - tr.T_tracker_base.inverse() * tr.o6_mm).norm();
    ++n;
  }
  EXPECT_GT(sum / n, 2.0);
  EXPECT_LT(sum / n, 5.0);
}

/// Searches handle positions (within the actuator ranges) whose free tip, reached
/// monotonically from the start pose through the TRUE transfer, comes nearest a goal: one
/// shared grid of tips, then a pattern search from the best few grid points.
class HandleSearch {
 public:
  explicit HandleSearch(const CathLabPlant& plant) : plant_(plant) {
    const double s = plant.params().start_handle.travel_mm;
    for (double tv = s - 30.0; tv <= s + 30.0; tv += 7.5)
      for (double tw = -540.0; tw <= 540.0; tw += 20.0)
        for (double kn = -45.0; kn <= 45.0; kn += 2.0) {
          const model::HandlePosition h = clampToRanges({tv, tw, kn});
          grid_.emplace_back(h, tipFor(h));
        }
  }

  model::HandlePosition nearest(const Eigen::Vector3d& goal, double* miss_mm) const {
    std::vector<std::pair<double, model::HandlePosition>> ranked;
    for (const auto& [h, tip] : grid_) ranked.emplace_back((tip - goal).norm(), h);
    std::partial_sort(ranked.begin(), ranked.begin() + 6, ranked.end(),
                      [](const auto& a, const auto& b) { return a.first < b.first; });
    double best_miss = 1e300;
    model::HandlePosition best;
    for (int c = 0; c < 6; ++c) {
      auto [m0, h0] = ranked[static_cast<std::size_t>(c)];
      for (double step = 4.0; step > 0.02; step *= 0.5) {
        bool improved = true;
        while (improved) {
          improved = false;
          for (int axis = 0; axis < 3; ++axis)
            for (double sign : {-1.0, 1.0}) {
              const double scale = axis == 1 ? 5.0 : 1.0;  // twist moves the tip less per degree
              const model::HandlePosition h = clampToRanges(
                  model::HandlePosition::fromVector(h0.asVector() + sign * step * scale * Eigen::Vector3d::Unit(axis)));
              const double m = (tipFor(h) - goal).norm();
              if (m < m0 - 1e-9) m0 = m, h0 = h, improved = true;
            }
        }
      }
      if (m0 < best_miss) best_miss = m0, best = h0;
    }
    *miss_mm = best_miss;
    return best;
  }

 private:
  static model::HandlePosition clampToRanges(model::HandlePosition h) {
    h.travel_mm = std::clamp(h.travel_mm, 0.0, 254.0);     // table 3.2 stage
    h.twist_deg = std::clamp(h.twist_deg, -540.0, 540.0);  // table 3.1
    h.knob_deg = std::clamp(h.knob_deg, -45.0, 45.0);
    return h;
  }
  Eigen::Vector3d tipFor(const model::HandlePosition& h) const {
    const PlantParams& p = plant_.params();
    HandleToShaftTransfer transfer(p.knob, p.twist, p.translation);
    transfer.placeAt(p.start_handle);
    return plant_.freeTipFor(transfer.step(h), 0.0);
  }

  const CathLabPlant& plant_;
  std::vector<std::pair<model::HandlePosition, Eigen::Vector3d>> grid_;
};

TEST(PlantReachability, EveryLandmarkIsReachableFromMidAtriumWithTheTrueShaft) {
  CathLabPlant plant(testing::defaultPlantParams());
  const HandleSearch search(plant);
  const Eigen::Vector3d start_tip = plant.truth().o6_mm;
  for (const Landmark& l : plant.landmarks()) {
    SCOPED_TRACE(l.name);
    const Eigen::Vector3d touch = plant.landmarkTouchPoint(l.name, 0.0);
    EXPECT_GT((touch - start_tip).norm(), 12.0);  // a real navigation task
    double miss = 0.0;
    search.nearest(touch, &miss);
    EXPECT_LT(miss, 0.5);  // the free tip can be put on the landmark
    RecordProperty(l.name + "_free_tip_miss_mm", std::to_string(miss));

    // Drive there, aiming 2 mm past the wall, through the plant with heart and breathing: the
    // tip ends held on the wall at the landmark.
    const Eigen::Vector3d n = (plant.landmarkWallPoint(l.name, 0.0) - touch).normalized();
    const model::HandlePosition goal = search.nearest(touch + 2.0 * n, &miss);
    CathLabPlant drive(testing::defaultPlantParams());
    const model::HandlePosition s = drive.startHandle();
    double t = 0.0;
    for (int i = 1; i <= 500; ++i) {
      const double f = i / 500.0;
      drive.advance(model::HandlePosition::fromVector(s.asVector() + f * (goal.asVector() - s.asVector())), t += 0.01);
    }
    double dist_sum = 0.0;
    int contact = 0;
    for (int i = 0; i < 200; ++i) {
      drive.advance(goal, t += 0.01);
      const PlantTruth tr = drive.truth();
      contact += tr.in_contact ? 1 : 0;
      dist_sum += (tr.o6_mm - drive.landmarkTouchPoint(l.name, t)).norm();
    }
    EXPECT_GT(contact, 120);           // in contact most of the beating cycle
    EXPECT_LT(dist_sum / 200.0, 3.5);  // and near the landmark's touch point
    RecordProperty(l.name + "_held_tip_to_touch_mm", std::to_string(dist_sum / 200.0));
    RecordProperty(l.name + "_contact_frames_of_200", std::to_string(contact));
  }
}

}  // namespace
}  // namespace cathnav::sim
