// The navigator in closed loop with a kinematic fake cath lab (nav_test_support.hpp): automatic
// navigation with both controllers, STOP, faults, stale tracking, mode switching, Undo, jog,
// assisted input and stall handling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "cathnav/common/numbers.hpp"
#include "cathnav/control/navigator.hpp"
#include "nav_test_support.hpp"

using namespace cathnav;
using namespace cathnav::control;
using navtest::cycle;
using navtest::FakeCathLab;

namespace {

Navigator makeNavigator(ControllerKind kind, const FakeCathLab& lab) {
  return Navigator(navtest::navParams(kind), FakeCathLab::catheter(), lab.robot(), FakeCathLab::calibration());
}

// Runs cycles until `pred` holds or `max_s` of virtual time passed; returns whether it held.
template <class Pred>
bool runUntil(FakeCathLab& lab, Navigator& nav, Pred pred, double max_s) {
  const double t_end = lab.t() + max_s;
  while (lab.t() < t_end) {
    cycle(lab, nav);
    if (pred()) return true;
  }
  return false;
}

// A target the catheter can reach: the tip position for some joints away from the start.
Eigen::Vector3d reachableTarget(const FakeCathLab& lab, double dd1, double dtheta2, double dtheta3) {
  model::ShaftJoints q = lab.joints();
  q.d1_mm += dd1;
  q.theta2_rad += dtheta2;
  q.theta3_rad += dtheta3;
  return lab.trackerPointFor(q);
}

void warmUp(FakeCathLab& lab, Navigator& nav) {
  for (int i = 0; i < 80; ++i) cycle(lab, nav);  // 2 s of tracking before the first task
}

}  // namespace

TEST(Navigator, CathNavReachesAReferenceTargetAndHolds) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  const Eigen::Vector3d target = reachableTarget(lab, 8.0, 40 * kDegToRad, -25 * kDegToRad);
  lab.setReferenceTracker(target);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  const double t0 = lab.t();
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0)) << nav.status().message;
  EXPECT_LT((lab.tipTracker() - target).norm(), 0.8 + 1e-6);
  EXPECT_LT(lab.t() - t0, 8.0);
  EXPECT_EQ(lab.violations(), 0);
  // Two axes on different VXM units moved together at least once.
  bool together = false;
  for (const auto& m : lab.moves()) {
    if (m.phase[static_cast<int>(model::Axis::Knob)] >= 0 &&
        (m.phase[static_cast<int>(model::Axis::Knob)] == m.phase[static_cast<int>(model::Axis::Twist)] ||
         m.phase[static_cast<int>(model::Axis::Knob)] == m.phase[static_cast<int>(model::Axis::Travel)]))
      together = true;
  }
  EXPECT_TRUE(together);
  // Holding keeps the tip there without further moves while nothing changes.
  const auto moves = lab.moves().size();
  runUntil(lab, nav, [] { return false; }, 3.0);
  EXPECT_EQ(nav.state(), NavState::Holding);
  EXPECT_EQ(lab.moves().size(), moves);
}

TEST(Navigator, TheStatusReportsTheMapsItPlansOn_ConfiguredUntilIdentified) {
  FakeCathLab lab;
  NavigatorParams p = navtest::navParams(ControllerKind::CathNav);
  p.actuation.knob.dead_zone_deg = 12.5;  // not the fake lab's: only the status is under test
  Navigator nav(p, FakeCathLab::catheter(), lab.robot(), FakeCathLab::calibration());
  EXPECT_EQ(nav.status().knob_dead_zone_deg, 12.5);
  EXPECT_EQ(nav.status().knob_k3, p.actuation.knob.backlash_factor_k3);
  EXPECT_EQ(nav.status().knob_gap_deg, p.actuation.knob.min_backlash_deg);
  EXPECT_EQ(nav.status().bending_length_mm, FakeCathLab::catheter().bending_length_mm);
  EXPECT_EQ(nav.status().knob_look_pairs, 0);
  EXPECT_EQ(nav.status().length_looks, 0u);
}

TEST(Navigator, CathNavKeepsTheHeartPeriodItMeasuredWhileTheNewlyPlacedCoilHidesIt) {
  // The coil beats at 90 bpm, the config's prior is 80 bpm. Placed on the target, it makes a
  // step the period search cannot see past for a few seconds; the first decisions of the task
  // come in that time and must still look over one measured period, not the prior's.
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  ASSERT_DOUBLE_EQ(navtest::navParams(ControllerKind::CathNav).heart_rate_bpm, 80.0);
  lab.setReferenceBeat(1.5, 90.0);
  runUntil(lab, nav, [] { return false; }, 6.0);  // idle: nothing asks for the period but the navigator
  lab.setReferenceTracker(reachableTarget(lab, 8.0, 40 * kDegToRad, -25 * kDegToRad));
  runUntil(lab, nav, [] { return false; }, 0.7);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return !lab.moves().empty(); }, 5.0)) << nav.status().message;
  EXPECT_NEAR(nav.status().heart_period_s, 60.0 / 90.0, 0.02);
}

TEST(Navigator, CathNavRunsASmallKnobChangeBesideTheTwistRatherThanBesideThePullBack) {
  // Pull back, turn, and bend a little more: travel and twist share the master VXM and run one
  // after the other; the knob can join either. Beside the pull-back it takes a share of that
  // phase's tip-speed budget (both move the tip within the bending plane), beside the twist it
  // moves the tip across the twist's direction and costs almost nothing.
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  lab.setReferenceTracker(reachableTarget(lab, -6.0, 60 * kDegToRad, -2 * kDegToRad));
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return !lab.moves().empty(); }, 5.0)) << nav.status().message;
  const auto& m = lab.moves().front();
  const int tr = static_cast<int>(model::Axis::Travel), tw = static_cast<int>(model::Axis::Twist),
            kn = static_cast<int>(model::Axis::Knob);
  ASSERT_GE(m.phase[tr], 0);
  ASSERT_GE(m.phase[tw], 0);
  ASSERT_GE(m.phase[kn], 0) << "the move changes the bend";
  EXPECT_LT(m.phase[tr], m.phase[tw]) << "pull back before turning";
  EXPECT_EQ(m.phase[kn], m.phase[tw]);
}

TEST(Navigator, WhenTheModelIsShorterThanTheCatheter_CathNavStillArrivesWithoutDithering) {
  // The true bending section is 2 mm longer than the model's (the benchmark plant's is 1.5 mm
  // longer): the fit (3.8)/(3.9) leaves a residual of about 2 mm along the shaft. The set points
  // must be solved as displacements from the fitted tip, or that residual is never corrected.
  FakeCathLab lab;
  lab.setTrueCatheter({52.0, 5.0, 1.17});
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  const Eigen::Vector3d target = reachableTarget(lab, -6.0, 25 * kDegToRad, -15 * kDegToRad);
  lab.setReferenceTracker(target);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  const double t0 = lab.t();
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0)) << nav.status().message;
  EXPECT_LT((lab.tipTracker() - target).norm(), 0.8 + 1e-6);
  EXPECT_LT(lab.t() - t0, 8.0);
  EXPECT_LE(lab.moves().size(), 4u);
  EXPECT_EQ(lab.violations(), 0);
}

TEST(Navigator, CathNavIdentifiesTheBendingLengthFromTheChordItMeasures) {
  // The same catheter 2 mm longer than the model: with the identification on, the model the
  // navigator solves with takes the true length from the chord |O1O4| of its looks (five are
  // needed, one or two per task here), and every task still ends on target.
  FakeCathLab lab;
  lab.setTrueCatheter({52.0, 5.0, 1.17});
  NavigatorParams p = navtest::navParams(ControllerKind::CathNav);
  p.identify_bending_length = true;
  Navigator nav(p, FakeCathLab::catheter(), lab.robot(), FakeCathLab::calibration());
  ASSERT_DOUBLE_EQ(nav.catheterModel().bending_length_mm, FakeCathLab::catheter().bending_length_mm);
  warmUp(lab, nav);
  nav.setMode(NavMode::Automatic);
  for (const Eigen::Vector3d& step : {Eigen::Vector3d(-6.0, 0.44, -0.26), Eigen::Vector3d(4.0, -0.6, 0.1),
                                      Eigen::Vector3d(3.0, 0.5, -0.15), Eigen::Vector3d(-4.0, -0.4, 0.2),
                                      Eigen::Vector3d(5.0, 0.3, -0.1)}) {
    const Eigen::Vector3d target = reachableTarget(lab, step.x(), step.y(), step.z());
    lab.setReferenceTracker(target);
    nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
    ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0)) << nav.status().message;
    EXPECT_LT((lab.tipTracker() - target).norm(), 0.8 + 1e-6);
    nav.finish();
    runUntil(lab, nav, [&] { return nav.state() == NavState::Idle; }, 1.0);
  }
  EXPECT_NEAR(nav.catheterModel().bending_length_mm, 52.0, 0.3);
  EXPECT_EQ(lab.violations(), 0);
}

/// Largest |twist| a move commanded, from the start of navigation until Holding (or 40 s).
double largestTwistCommanded(double straight_shaft_deg, bool* arrived) {
  // The true knob dead zone is 1° wider than the model's: knob angles just past the model's leave
  // the shaft straight, as the plant's play does.
  ActuationParams truth = navtest::nominalActuation();
  truth.knob.dead_zone_deg = 11.0;
  FakeCathLab lab(truth, {127.0, 0.0, 5.0});  // knob inside the dead zone: straight
  lab.setTipPush({1.5, 0.0, 0.0});  // flow pushes the straight shaft 1.5 mm sideways
  NavigatorParams p = navtest::navParams(ControllerKind::CathNav);
  p.straight_shaft_deg = straight_shaft_deg;
  Navigator nav(p, FakeCathLab::catheter(), lab.robot(), FakeCathLab::calibration());
  warmUp(lab, nav);
  // A couple of mm off the axis: a bend of 2° in a plane the handle must first turn to.
  lab.setReferenceTracker(reachableTarget(lab, 2.0, 100 * kDegToRad, -2 * kDegToRad));
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  *arrived = runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 40.0);
  double largest = 0.0;
  for (const auto& m : lab.moves()) largest = std::max(largest, std::abs(m.target.twist_deg));
  return largest;
}

TEST(Navigator, OnANearlyStraightShaftPushedByFlow_CathNavDoesNotKeepTurningTheHandle) {
  // With the shaft straight and pushed sideways by flow, the fit sees a small bend toward the
  // push whatever the handle's twist: fitted afresh after every move, θ2 asks for another turn
  // each time (the handle winds toward the ±540° limit); carried forward by the twist map, it
  // does not.
  bool arrived = false;
  const double carried = largestTwistCommanded(3.0, &arrived);
  EXPECT_TRUE(arrived);
  EXPECT_LT(carried, 200.0);
  bool arrived_fitting = false;
  const double fitted = largestTwistCommanded(0.0, &arrived_fitting);
  // Measured: 88° and arrived, against 267° and still short of the target after 40 s.
  EXPECT_GT(fitted, 2.0 * carried) << "without carrying θ2 forward the handle turns further (arrived: "
                                   << arrived_fitting << ")";
}

/// The joints the navigator estimated when it planned its first move toward a target 20° of bend
/// away, from a shaft held at `knob_deg` whose tip coil flow pushes `push_mm` sideways.
model::ShaftJoints firstEstimate(ControllerKind kind, double knob_deg, const Eigen::Vector3d& push_mm, model::ShaftJoints* truth) {
  FakeCathLab lab(navtest::nominalActuation(), {127.0, 0.0, knob_deg});
  lab.setTipPush(push_mm);
  Navigator nav = makeNavigator(kind, lab);
  warmUp(lab, nav);
  *truth = lab.joints();
  lab.setReferenceTracker(reachableTarget(lab, 5.0, 0.0, -20 * kDegToRad));
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  EXPECT_TRUE(runUntil(lab, nav, [&] { return nav.status().moves_issued > 0; }, 20.0)) << nav.status().message;
  return nav.status().q_a;
}

TEST(Navigator, CathNavReadsASmallBendFromTheTipCoilsAxis_NotFromAPushedTipPosition) {
  // Straight (knob inside the dead zone), the tip pushed 1.5 mm sideways: fitted to the tip
  // position alone (the baseline, (3.8)) the shaft looks bent by a few degrees; the tip coil's
  // axis still points along the shaft, and CathNav reads the bend from it.
  model::ShaftJoints truth;
  const model::ShaftJoints fitted = firstEstimate(ControllerKind::Baseline, 5.0, {1.5, 0.0, 0.0}, &truth);
  ASSERT_NEAR(truth.theta3_rad, kPi / 2.0, 1e-12);
  EXPECT_GT(std::abs(kPi / 2.0 - fitted.theta3_rad), 1.0 * kDegToRad) << "the position fit is expected to read a bend";
  const model::ShaftJoints from_axis = firstEstimate(ControllerKind::CathNav, 5.0, {1.5, 0.0, 0.0}, &truth);
  EXPECT_NEAR(from_axis.theta3_rad, kPi / 2.0, 0.2 * kDegToRad);
  // A real small bend is read as such, in its plane.
  const model::ShaftJoints bent = firstEstimate(ControllerKind::CathNav, 12.0, Eigen::Vector3d::Zero(), &truth);
  ASSERT_GT(std::abs(kPi / 2.0 - truth.theta3_rad), 3.0 * kDegToRad);
  EXPECT_NEAR(bent.theta3_rad, truth.theta3_rad, 0.2 * kDegToRad);
  EXPECT_NEAR(std::remainder(bent.theta2_rad - truth.theta2_rad, 2.0 * kPi), 0.0, 2.0 * kDegToRad);
}

TEST(Navigator, CathNavProbesTheBendingPlaneOnceWhenATaskStartsOnAStraightShaft) {
  // Straight, the shaft shows no bending plane; the first move of the first task bends it with
  // the knob alone. Once a bend has shown the plane, a later task from a straight shaft plans
  // straight away.
  FakeCathLab lab(navtest::nominalActuation(), {127.0, 0.0, 5.0});  // knob inside the dead zone
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  const model::HandlePosition start = lab.handle();
  lab.setReferenceTracker(reachableTarget(lab, 6.0, 60 * kDegToRad, -25 * kDegToRad));
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0)) << nav.status().message;
  ASSERT_GE(lab.moves().size(), 2u);
  const auto& probe = lab.moves().front();
  EXPECT_DOUBLE_EQ(probe.target.travel_mm, start.travel_mm);
  EXPECT_DOUBLE_EQ(probe.target.twist_deg, start.twist_deg);
  EXPECT_GT(probe.target.knob_deg, navtest::nominalActuation().knob.dead_zone_deg) << "the probe bends on the knob's side";
  EXPECT_EQ(lab.violations(), 0);

  // Back to straight, a new target: no probe this time.
  nav.finish();
  cycle(lab, nav);
  nav.setMode(NavMode::Motorized);
  nav.setMotorizedGoal({start.travel_mm, start.twist_deg, start.knob_deg});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding || nav.state() == NavState::Idle; }, 30.0));
  ASSERT_TRUE(runUntil(lab, nav, [&] { return (lab.handle().asVector() - start.asVector()).norm() < 1e-6; }, 30.0));
  const std::size_t before = lab.moves().size();
  lab.setReferenceTracker(reachableTarget(lab, 4.0, -50 * kDegToRad, -20 * kDegToRad));
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return lab.moves().size() > before; }, 30.0)) << nav.status().message;
  const auto& first = lab.moves()[before];
  EXPECT_TRUE(first.target.twist_deg != start.twist_deg || first.target.travel_mm != start.travel_mm)
      << "a knob-only first move again: the plane seen in the first task was not kept";
}

// How long after the goal the first move of an automatic task comes (virtual time; −1: none
// within 5 s).
double firstMoveDelay(FakeCathLab& lab, Navigator& nav) {
  const std::size_t before = lab.moves().size();
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  const double t0 = lab.t();
  if (!runUntil(lab, nav, [&] { return lab.moves().size() > before; }, 5.0)) return -1.0;
  return lab.t() - t0;
}

// A CathNav navigator after 2 s of tracking at rest, and a target a coarse move away.
struct RestingNavigator {
  FakeCathLab lab;
  Navigator nav;
  Eigen::Vector3d target;
  RestingNavigator() : nav(makeNavigator(ControllerKind::CathNav, lab)) {
    warmUp(lab, nav);
    target = reachableTarget(lab, 8.0, 40 * kDegToRad, -25 * kDegToRad);
  }
  // The first move came no sooner than a fresh look takes.
  void expectFirstMoveWaitsForALook() {
    const double delay = firstMoveDelay(lab, nav);
    ASSERT_GE(delay, 0.0) << nav.status().message;
    EXPECT_GE(delay, navtest::navParams(ControllerKind::CathNav).coarse_settle_s - 1e-9);
  }
};

TEST(Navigator, CathNavPlansTheFirstMoveAtOnceFromFramesTakenAtRestBeforeTheGoal) {
  // The reference coil has lain on the target for longer than a heart cycle and the robot has not
  // moved: those frames describe tip and target, so no look has to be waited for.
  RestingNavigator r;
  r.lab.setReferenceTracker(r.target);
  runUntil(r.lab, r.nav, [] { return false; }, 1.0);
  const double delay = firstMoveDelay(r.lab, r.nav);
  ASSERT_GE(delay, 0.0) << r.nav.status().message;
  EXPECT_LT(delay, navtest::navParams(ControllerKind::CathNav).coarse_settle_s) << "waited for a look it already had";
}

TEST(Navigator, CathNavDoesNotLookBackPastTheMomentTheReferenceCoilWasPlaced) {
  // The coil jumped onto the target just before the goal: the frames before describe another
  // place, so the first move waits for a look at the new one.
  RestingNavigator r;
  r.lab.setReferenceTracker(r.target);
  cycle(r.lab, r.nav);
  r.expectFirstMoveWaitsForALook();
}

TEST(Navigator, CathNavDoesNotLookBackOverAReferenceCoilThatWasMovingSmoothly) {
  // Carried to the target at 30 mm/s (0.75 mm a frame: no jump), the coil's positions of the last
  // cycle spread far beyond the heartbeat's: they are not a picture of the target.
  RestingNavigator r;
  const Eigen::Vector3d from = r.target + Eigen::Vector3d(0.0, 30.0, 0.0);
  const double t0 = r.lab.t();
  while (r.lab.t() < t0 + 1.0) {
    r.lab.setReferenceTracker(from + std::min(1.0, r.lab.t() - t0) * (r.target - from));
    cycle(r.lab, r.nav);
  }
  r.lab.setReferenceTracker(r.target);
  r.expectFirstMoveWaitsForALook();
}

TEST(Navigator, CathNavNeverJudgesArrivalFromFramesTakenBeforeTheGoal) {
  // The coil lay on the tip and is moved 3 mm (less than a step the heartbeat could make) just
  // before the goal: a look back over the last cycle would see it still at the tip and report
  // arrival. Targets this close are judged from frames taken after the goal only.
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  const Eigen::Vector3d target = reachableTarget(lab, 3.0, 0.0, 0.0);
  ASSERT_NEAR((target - lab.tipTracker()).norm(), 3.0, 1e-9);
  lab.setReferenceTracker(target);
  cycle(lab, nav);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding || !lab.moves().empty(); }, 10.0))
      << nav.status().message;
  EXPECT_FALSE(lab.moves().empty()) << "arrived without moving, 3 mm from the target";
}

namespace {

struct BeatTouch {
  bool arrived = false;
  double held_push_mm = 0.0;        ///< the most push over the beat held after arrival
  double held_contact_share = 0.0;  ///< share of that beat's frames with the tip on the wall
  WallContact contact = WallContact::Unknown;  ///< as the navigator saw it at arrival
  std::string message;
};

// A wall target whose wall beats along its normal by ±amplitude_mm at 80 bpm; the tip starts
// about 12 mm in front of it and approaches end-on. The model is exact here, so the held beat
// shows where the touching logic put the tip (on the way the axes' phases can swing the tip
// past the end of a move: the push during moves is not what these tests are about).
BeatTouch touchABeatingWall(double amplitude_mm, bool by_band) {
  FakeCathLab lab;
  NavigatorParams p = navtest::navParams(ControllerKind::CathNav);
  p.touch_by_band = by_band;
  p.precontact_mm = 2.0;
  p.stage_tolerance_mm = 2.5;
  p.touch_margin_mm = 0.3;
  p.touch_push_cap_mm = 1.7;
  Navigator nav(p, FakeCathLab::catheter(), lab.robot(), FakeCathLab::calibration());
  const Eigen::Vector3d target = reachableTarget(lab, 6.0, 30 * kDegToRad, -20 * kDegToRad);
  const Eigen::Vector3d n = (target - lab.tipTracker()).normalized();
  lab.setReferenceTracker(target);
  lab.setReferenceOrientation(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), n.unitOrthogonal()));
  lab.setReferenceBeat(amplitude_mm, 80.0, n);
  lab.setWall(n, p.reference_standoff_mm);
  warmUp(lab, nav);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, true});
  BeatTouch r;
  r.arrived = runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0);
  r.message = nav.status().message;
  r.contact = nav.status().wall_contact;
  int frames = 0, touching = 0;
  runUntil(lab, nav, [&] {
    ++frames;
    touching += lab.wallPushNow() > 0.0;
    r.held_push_mm = std::max(r.held_push_mm, lab.wallPushNow());
    return frames >= 30;  // 0.75 s: one beat at 80 bpm
  }, 2.0);
  r.held_contact_share = static_cast<double>(touching) / std::max(1, frames);
  return r;
}

}  // namespace

TEST(Navigator, CathNavTouchingByTheBeatStaysOnAGentlyBeatingWallAllBeatWithLittlePush) {
  // ±0.4 mm: the beat's band fits under the cap, so the tip goes in until the lowest point of
  // the beat touches (plus the 0.3 mm margin) and stays on the wall the whole beat.
  const BeatTouch r = touchABeatingWall(0.4, true);
  ASSERT_TRUE(r.arrived) << r.message;
  EXPECT_EQ(r.held_contact_share, 1.0);
  EXPECT_EQ(r.contact, WallContact::AllBeat) << wallContactName(r.contact);
  EXPECT_LT(r.held_push_mm, 0.3 + 0.8 + 0.2) << "margin + the beat's swing (+ what the 10/90 % band leaves out)";
}

TEST(Navigator, CathNavTouchingByTheBeatCapsThePushOnAStronglyBeatingWall) {
  // ±1.3 mm: staying on the wall all beat would take 2.6 mm of push at the beat's top. The cap
  // (1.7 mm) wins: the tip touches for part of the beat only. Approaching the coil directly
  // puts the beat's mean on the touch level instead, and touches less of the beat.
  const BeatTouch band = touchABeatingWall(1.3, true);
  ASSERT_TRUE(band.arrived) << band.message;
  EXPECT_LT(band.held_push_mm, 1.7 + 0.2);
  EXPECT_GT(band.held_push_mm, 1.7 - 0.3) << "in as deep as the cap lets it";
  EXPECT_GT(band.held_contact_share, 0.2);
  EXPECT_LT(band.held_contact_share, 1.0);
  // The tip lifts off by less than touch_band_mm (0.7) where the wall is farthest: the navigator
  // cannot tell that from all beat, only that it is on the wall.
  EXPECT_TRUE(band.contact == WallContact::TopOfBeat || band.contact == WallContact::AllBeat) << wallContactName(band.contact);
  const BeatTouch direct = touchABeatingWall(1.3, false);
  ASSERT_TRUE(direct.arrived) << direct.message;
  EXPECT_LT(direct.held_contact_share, band.held_contact_share);
}

TEST(Navigator, CathNavTouchingByTheBeatApproachesATypedPointOnTissueDirectly) {
  // A typed point has no coil and no beat to measure: it is approached as without touching by
  // the beat, the goal the point itself (less the stand-off), not a point precontact_mm short.
  FakeCathLab lab;
  NavigatorParams p = navtest::navParams(ControllerKind::CathNav);
  p.touch_by_band = true;
  p.precontact_mm = 2.0;
  p.stage_tolerance_mm = 2.5;
  Navigator nav(p, FakeCathLab::catheter(), lab.robot(), FakeCathLab::calibration());
  warmUp(lab, nav);
  const Eigen::Vector3d target = reachableTarget(lab, 6.0, 30 * kDegToRad, -20 * kDegToRad);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::TypedPoint, target, true});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return !lab.moves().empty(); }, 10.0)) << nav.status().message;
  const NavStatus& st = nav.status();
  EXPECT_NEAR((st.goal_F - st.tip_F).norm(), st.distance_mm, 1e-9) << "the first move's goal is the final one";
  EXPECT_EQ(st.wall_contact, WallContact::Unknown);
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0)) << nav.status().message;
  EXPECT_LT((lab.tipTracker() - target).norm(), p.reference_standoff_mm + p.contact_tolerance_mm);
}

TEST(Navigator, CathNavCorrectsHarderAlongTheWallAfterAFineMoveTheWallHeldBack) {
  // On tissue, a fine correction that achieved less than half of its planned progress was held
  // by the wall's friction: the next one asks for more along the wall (not into it).
  FakeCathLab lab;
  NavigatorParams p = navtest::navParams(ControllerKind::CathNav);
  p.stall.min_expected_mm = 2.0;  // as shipped: fine corrections are not judged as stalls
  Navigator nav(p, FakeCathLab::catheter(), lab.robot(), FakeCathLab::calibration());
  warmUp(lab, nav);
  const Eigen::Vector3d target = reachableTarget(lab, 1.0, 0.0, -2.5 * kDegToRad);
  const double gap = (target - lab.tipTracker()).norm() - p.reference_standoff_mm;
  ASSERT_GT(gap, 1.0);
  ASSERT_LT(gap, p.stall.min_expected_mm);
  lab.setReferenceTracker(target);
  // The coil lies on the wall with its axis 45° off the line from the tip, so the approach
  // normal (the line's part across the axis) leaves the correction a part along the wall.
  const Eigen::Vector3d u = (target - lab.tipTracker()).normalized();
  lab.setReferenceOrientation(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (u + u.unitOrthogonal()).normalized()));
  runUntil(lab, nav, [] { return false; }, 1.0);
  lab.freezeTip(true);  // the wall holds the tip where it is
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, true});
  std::vector<Eigen::Vector3d> steps;
  runUntil(lab, nav, [&] {
    if (lab.moves().size() > steps.size()) steps.push_back(nav.status().delta_q_d);
    return steps.size() >= 2;
  }, 20.0);
  ASSERT_EQ(steps.size(), 2u) << nav.status().message;
  EXPECT_GT(steps[1].norm(), 1.15 * steps[0].norm());
}

TEST(Navigator, TheOnlineKnobIdentificationIsRefusedWithThePlayKnobModel) {
  // The identification fits the reversal lines of (2.21); its estimate would replace a play model.
  NavigatorParams p = navtest::navParams(ControllerKind::CathNav);
  p.identify_online = true;
  p.actuation.knob.hysteresis = KnobHysteresis::Play;
  try {
    validate(p);
    FAIL() << "identify_online with the play knob model accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("identify_online"), std::string::npos) << e.what();
  }
  p.actuation.knob.hysteresis = KnobHysteresis::ReversalLines;
  EXPECT_NO_THROW(validate(p));
}

TEST(Navigator, CathNavKeepsTheBendOnTheKnobsSideWhenTheMirrorWouldBeReachedSooner) {
  // Bent 25° by the knob at +20°. The target needs a 3° bend in the opposite direction: the
  // mirror (knob −11°, no twist: 31° of knob, 0.8 s) is reached sooner than the same side (knob
  // +11°, half a turn of twist: 0.9 s), but it takes the knob through the dead zone and its play.
  FakeCathLab lab(navtest::nominalActuation(), {127.0, 0.0, 20.0});
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  lab.setReferenceTracker(reachableTarget(lab, 0.0, kPi, 22 * kDegToRad));
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0)) << nav.status().message;
  ASSERT_FALSE(lab.moves().empty());
  for (const auto& m : lab.moves()) EXPECT_GT(m.target.knob_deg, 0.0) << "a move crossed to the mirror bend";
  EXPECT_EQ(lab.violations(), 0);
}

TEST(Navigator, BaselineFollowsTheThesisStepsOneAxisAtATime) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::Baseline, lab);
  warmUp(lab, nav);
  const Eigen::Vector3d target = reachableTarget(lab, 5.0, 30 * kDegToRad, -15 * kDegToRad);
  lab.setReferenceTracker(target);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 120.0)) << nav.status().message;
  // ε_p = 1 mm on the last step of the straight line.
  EXPECT_LT((lab.tipTracker() - target).norm(), 1.2);
  EXPECT_EQ(lab.violations(), 0);
  ASSERT_FALSE(lab.moves().empty());
  for (const auto& m : lab.moves()) {
    // Sequential: every phase holds exactly one axis.
    for (int p = 0; p < m.phaseCount(); ++p) {
      int n = 0;
      for (int i = 0; i < 3; ++i) n += m.phase[i] == p;
      EXPECT_EQ(n, 1);
    }
  }
  // Small steps: many more moves than the look-and-move controller needs.
  EXPECT_GT(lab.moves().size(), 6u);
}

TEST(Navigator, OnTissueTargetsAreApproachedWithTheStandoff) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  const Eigen::Vector3d start_tip = lab.tipTracker();
  const Eigen::Vector3d target = reachableTarget(lab, 6.0, 20 * kDegToRad, -20 * kDegToRad);
  lab.setReferenceTracker(target);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, true});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0));
  // Stops 0.8 mm short of the coil along the wall normal estimated from the approach line and
  // the coil's axis (the fake coil's axis is the tracker z), ±0.8 mm arrival tolerance.
  const Eigen::Vector3d u = (target - start_tip).normalized(), axis = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d n = (u - u.dot(axis) * axis).normalized();
  const Eigen::Vector3d expected = target - 0.8 * n;
  EXPECT_LT((lab.tipTracker() - expected).norm(), 0.8 + 1e-6);
  EXPECT_GT((lab.tipTracker() - target).norm(), 0.0);
}

TEST(Navigator, TypedTargetsInTheTrackerFrameAreReached) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  const Eigen::Vector3d target = reachableTarget(lab, -6.0, -30 * kDegToRad, -10 * kDegToRad);
  lab.setReferenceValid(false);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::TypedPoint, target, false});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0)) << nav.status().message;
  EXPECT_LT((lab.tipTracker() - target).norm(), 0.8 + 1e-6);
}

// ---- STOP -------------------------------------------------------------------------------------

namespace {
// Brings a navigator into `s` in the fake lab.
void driveInto(NavState s, FakeCathLab& lab, Navigator& nav) {
  if (s != NavState::Initializing) warmUp(lab, nav);
  switch (s) {
    case NavState::Idle: break;
    case NavState::Initializing:
      nav.setMode(NavMode::Automatic);
      lab.setTrackerDelivering(false);  // no frames: initialization has to wait
      nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
      cycle(lab, nav);
      break;
    case NavState::Navigating:
      nav.setMode(NavMode::Automatic);
      lab.setReferenceTracker(reachableTarget(lab, 10.0, 60 * kDegToRad, -30 * kDegToRad));
      nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
      runUntil(lab, nav, [&] { return lab.busy(); }, 2.0);
      break;
    case NavState::Holding:
      nav.setMotorizedGoal({std::nullopt, 10.0, std::nullopt});
      runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 5.0);
      break;
    case NavState::Stalled: {
      nav.setMode(NavMode::Automatic);
      lab.setReferenceTracker(reachableTarget(lab, 10.0, 0.0, -30 * kDegToRad));
      lab.freezeTip(true);
      nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
      runUntil(lab, nav, [&] { return nav.state() == NavState::Stalled; }, 120.0);
      break;
    }
    case NavState::Stopped:
      nav.stop();
      cycle(lab, nav);
      break;
    case NavState::Fault:
      lab.setRobotFault(true);
      cycle(lab, nav);
      break;
  }
  ASSERT_EQ(nav.state(), s) << navStateName(s) << ": " << nav.status().message;
}

class StopFromEveryState : public ::testing::TestWithParam<NavState> {};
}  // namespace

TEST_P(StopFromEveryState, HaltsAtTheNextCycleAndNothingMovesAfterwards) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  driveInto(GetParam(), lab, nav);
  nav.stop();
  const MotionCommand c = cycle(lab, nav);
  if (GetParam() == NavState::Fault) {
    // Fault already halted; it stays until acknowledged.
    EXPECT_NE(c.kind, MotionCommand::Kind::Move);
    EXPECT_EQ(nav.state(), NavState::Fault);
  } else {
    ASSERT_EQ(c.kind, MotionCommand::Kind::Halt);
    EXPECT_EQ(c.halt_kind, HaltKind::Kill);
    EXPECT_EQ(nav.state(), NavState::Stopped);
  }
  EXPECT_FALSE(lab.busy());
  lab.setTrackerDelivering(true);
  const auto moves = lab.moves().size();
  runUntil(lab, nav, [] { return false; }, 3.0);
  EXPECT_EQ(lab.moves().size(), moves);
}

INSTANTIATE_TEST_SUITE_P(AllStates, StopFromEveryState,
                         ::testing::Values(NavState::Idle, NavState::Initializing, NavState::Navigating,
                                           NavState::Holding, NavState::Stalled, NavState::Stopped, NavState::Fault),
                         [](const ::testing::TestParamInfo<NavState>& i) { return std::string(navStateName(i.param)); });

TEST(Navigator, AfterStopANewTaskStartsAgain) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  driveInto(NavState::Stopped, lab, nav);
  nav.setMotorizedGoal({std::nullopt, std::nullopt, 25.0});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 5.0));
  EXPECT_NEAR(lab.handle().knob_deg, 25.0, 0.011);
}

// ---- faults -----------------------------------------------------------------------------------

TEST(Navigator, LeavingFaultNeedsAnAcknowledgement) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  driveInto(NavState::Fault, lab, nav);
  lab.setRobotFault(false);
  nav.setMotorizedGoal({std::nullopt, 30.0, std::nullopt});
  runUntil(lab, nav, [] { return false; }, 1.0);
  EXPECT_EQ(nav.state(), NavState::Fault);
  EXPECT_TRUE(lab.moves().empty());
  nav.acknowledge();
  cycle(lab, nav);
  EXPECT_EQ(nav.state(), NavState::Idle);
  nav.setMotorizedGoal({std::nullopt, 30.0, std::nullopt});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 5.0));
  EXPECT_NEAR(lab.handle().twist_deg, 30.0, 0.051);
}

TEST(Navigator, WhenTrackerFrameIsStale_MotionHalts) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  driveInto(NavState::Navigating, lab, nav);
  ASSERT_TRUE(lab.busy());
  lab.setTrackerDelivering(false);
  // Within stale_after_s (0.1 s) of the last frame the move continues; then it is killed.
  bool halted = false;
  double halted_at = 0.0;
  const double t_lost = lab.t();
  for (int i = 0; i < 20 && !halted; ++i) {
    const MotionCommand c = cycle(lab, nav);
    if (c.kind == MotionCommand::Kind::Halt) {
      halted = true;
      halted_at = lab.t();
    }
    EXPECT_NE(c.kind, MotionCommand::Kind::Move);
  }
  ASSERT_TRUE(halted);
  EXPECT_LE(halted_at - t_lost, 0.1 + 0.05);
  EXPECT_FALSE(lab.busy());
  // No motion while stale; Fault after tracker_fault_after_s (1 s).
  const auto moves = lab.moves().size();
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Fault; }, 1.5));
  EXPECT_EQ(lab.moves().size(), moves);
  EXPECT_NEAR(lab.t() - t_lost, 1.0, 0.1);
}

TEST(Navigator, ARobotFaultKillsTheMoveAndFaults) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  driveInto(NavState::Navigating, lab, nav);
  lab.setRobotFault(true);
  const MotionCommand c = cycle(lab, nav);
  EXPECT_EQ(c.kind, MotionCommand::Kind::Halt);
  EXPECT_EQ(c.halt_kind, HaltKind::Kill);
  EXPECT_EQ(nav.state(), NavState::Fault);
}

// The completion deadline counts from when the move should have ended: a long turn at its
// programmed speed is not late, a move that never completes is, and only after its margin.
TEST(Navigator, AMoveIsLateOnlyAfterItsOwnDurationPlusTheTimeout) {
  FakeCathLab lab;
  NavigatorParams p = navtest::navParams(ControllerKind::CathNav);
  p.move_timeout_s = 1.0;
  Navigator nav(p, FakeCathLab::catheter(), lab.robot(), FakeCathLab::calibration());
  warmUp(lab, nav);
  nav.setMotorizedGoal({std::nullopt, 500.0, std::nullopt});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return lab.busy(); }, 1.0));
  const MotionCommand& m = lab.moves().back();
  const double expected_s = 500.0 / m.speed_units_s[static_cast<int>(model::Axis::Twist)];
  ASSERT_GT(expected_s, 2.0 * p.move_timeout_s) << "the turn must outlast the timeout for this test to mean anything";
  ASSERT_TRUE(runUntil(lab, nav, [&] { return !lab.busy(); }, expected_s + 1.0));
  EXPECT_NE(nav.state(), NavState::Fault) << nav.status().message;
  EXPECT_NEAR(lab.handle().twist_deg, 500.0, 1e-6);

  // The same turn back with a robot that never reports completion: no fault while the move
  // could still be running, a Kill and Fault once its duration and the margin have passed.
  lab.setRobotFrozen(true);
  nav.setMotorizedGoal({std::nullopt, 0.0, std::nullopt});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return lab.busy(); }, 1.0));
  const double issued = lab.t();
  EXPECT_FALSE(runUntil(lab, nav, [&] { return nav.state() == NavState::Fault; }, expected_s + 0.9 * p.move_timeout_s));
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Fault; }, 0.3 * p.move_timeout_s));
  EXPECT_GE(lab.t() - issued, expected_s + p.move_timeout_s);
  EXPECT_EQ(lab.lastHalt(), HaltKind::Kill);
  EXPECT_NE(nav.status().message.find("did not complete a move in time"), std::string::npos) << nav.status().message;
}

// ---- modes ------------------------------------------------------------------------------------

TEST(Navigator, ModeSwitchMidMotionDeceleratesAndStartsFromTheReachedPose) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  driveInto(NavState::Navigating, lab, nav);
  ASSERT_TRUE(lab.busy());
  nav.setMode(NavMode::Motorized);
  const MotionCommand c = cycle(lab, nav);
  ASSERT_EQ(c.kind, MotionCommand::Kind::Halt);
  EXPECT_EQ(c.halt_kind, HaltKind::Decelerate);
  EXPECT_EQ(nav.state(), NavState::Idle);
  const model::HandlePosition stopped_at = lab.handle();
  const auto moves = lab.moves().size();
  runUntil(lab, nav, [] { return false; }, 1.0);
  EXPECT_EQ(lab.moves().size(), moves);  // the automatic task is gone
  // The set point is executed from where the robot stopped.
  nav.setMotorizedGoal({std::nullopt, std::nullopt, 5.0});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return lab.moves().size() > moves; }, 1.0));
  const MotionCommand& m = lab.moves().back();
  EXPECT_NEAR(m.target.travel_mm, stopped_at.travel_mm, 1e-9);
  EXPECT_NEAR(m.target.twist_deg, stopped_at.twist_deg, 1e-9);
  EXPECT_NEAR(m.target.knob_deg, 5.0, 1e-9);
}

TEST(Navigator, InputsForAnotherModeAreIgnored) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});  // still motorized
  runUntil(lab, nav, [] { return false; }, 1.0);
  EXPECT_EQ(nav.state(), NavState::Idle);
  EXPECT_TRUE(lab.moves().empty());
}

TEST(Navigator, JogMovesOneAxisInChunksUntilReleasedAndStopsAtTheRange) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  // 5°/s: below what the tip-speed bound allows the knob (≈ 6°/s at 20 mm/s).
  nav.setJog({model::Axis::Knob, 5.0});
  runUntil(lab, nav, [] { return false; }, 2.0);
  EXPECT_GT(lab.handle().knob_deg, 26.0);
  for (const auto& m : lab.moves()) {
    EXPECT_EQ(m.phase[static_cast<int>(model::Axis::Travel)], -1);
    EXPECT_EQ(m.phase[static_cast<int>(model::Axis::Twist)], -1);
  }
  runUntil(lab, nav, [] { return false; }, 6.0);
  EXPECT_NEAR(lab.handle().knob_deg, 45.0, 1e-9);  // the knob range stops it
  nav.setJog({model::Axis::Knob, 0.0});
  runUntil(lab, nav, [] { return false; }, 0.5);
  const auto moves = lab.moves().size();
  runUntil(lab, nav, [] { return false; }, 1.0);
  EXPECT_EQ(lab.moves().size(), moves);
}

TEST(Navigator, AssistedInputMovesTheTipAlongTheRotatedDirection) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  nav.setMode(NavMode::Assisted);
  const Eigen::Vector3d before = lab.tipTracker();
  // Falcon +Y ("up") is tracker −X by (3.10).
  for (int i = 0; i < 40; ++i) {
    nav.setAssistedInput({Eigen::Vector3d(0, 1, 0), lab.t()});
    cycle(lab, nav);
  }
  const Eigen::Vector3d moved = lab.tipTracker() - before;
  ASSERT_GT(moved.norm(), 1.0);
  EXPECT_GT(moved.normalized().dot(Eigen::Vector3d(-1, 0, 0)), 0.8);
  // Releasing the input holds the tip.
  for (int i = 0; i < 20; ++i) {
    nav.setAssistedInput({Eigen::Vector3d::Zero(), lab.t()});
    cycle(lab, nav);
  }
  const auto moves = lab.moves().size();
  for (int i = 0; i < 40; ++i) {
    nav.setAssistedInput({Eigen::Vector3d::Zero(), lab.t()});
    cycle(lab, nav);
  }
  EXPECT_EQ(lab.moves().size(), moves);
}

// ---- undo -------------------------------------------------------------------------------------

TEST(Navigator, UndoReturnsAlongTheReverseOfEveryManipulation) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  const model::HandlePosition start = lab.handle();
  nav.markUndoStart();
  std::vector<model::HandlePosition> visited{start};
  const MotorizedGoal goals[] = {{130.0, std::nullopt, std::nullopt}, {std::nullopt, 45.0, 30.0}, {125.0, -20.0, std::nullopt}};
  for (const auto& g : goals) {
    nav.setMotorizedGoal(g);
    ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 10.0));
    visited.push_back(lab.handle());
  }
  EXPECT_EQ(nav.journal().size(), 3u);
  const auto moves_before = lab.moves().size();
  nav.startUndo();
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 20.0));
  ASSERT_EQ(lab.moves().size(), moves_before + 3);
  // The undo moves visit the same poses backwards.
  for (int k = 0; k < 3; ++k) {
    const auto& m = lab.moves()[moves_before + static_cast<std::size_t>(k)];
    const auto& want = visited[static_cast<std::size_t>(2 - k)];
    EXPECT_NEAR((m.target.asVector() - want.asVector()).norm(), 0.0, 1e-9) << k;
  }
  EXPECT_NEAR((lab.handle().asVector() - start.asVector()).norm(), 0.0, 1e-9);
}

TEST(Navigator, UndoAfterAutomaticNavigationReturnsToTheStartPose) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  const model::HandlePosition start = lab.handle();
  nav.markUndoStart();
  lab.setReferenceTracker(reachableTarget(lab, 8.0, 50 * kDegToRad, -20 * kDegToRad));
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0));
  nav.startUndo();
  cycle(lab, nav);
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Holding; }, 30.0));
  EXPECT_NEAR((lab.handle().asVector() - start.asVector()).norm(), 0.0, 1e-9);
}

// ---- stall ------------------------------------------------------------------------------------

TEST(Navigator, WhenTheTipIsStuck_ItBacksOffBoundedTimesThenReportsStalled) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::CathNav, lab);
  warmUp(lab, nav);
  lab.setReferenceTracker(reachableTarget(lab, 12.0, 0.0, -30 * kDegToRad));
  lab.freezeTip(true);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  // The back-offs turn the handle back at the recovery's pace: allow two minutes.
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Stalled; }, 120.0)) << nav.status().message;
  EXPECT_EQ(nav.status().stall_recoveries, 2);
  // Moves: at most window (3) forward moves per attempt, each attempt followed by a back-off
  // that retracts the catheter; never an endless push.
  const auto& moves = lab.moves();
  int backoffs = 0;
  model::HandlePosition prev{127.0, 0.0, 20.0};
  for (const auto& m : moves) {
    if (m.target.travel_mm < prev.travel_mm - 1.0) ++backoffs;
    prev = m.target;
  }
  EXPECT_EQ(backoffs, 2);
  EXPECT_LE(moves.size(), 3u * 3u + 2u);
  // Stalled is final until acknowledged.
  const auto n = moves.size();
  runUntil(lab, nav, [] { return false; }, 3.0);
  EXPECT_EQ(lab.moves().size(), n);
}

TEST(Navigator, BaselineStopsWithoutRecoveryWhenStuck) {
  FakeCathLab lab;
  Navigator nav = makeNavigator(ControllerKind::Baseline, lab);
  warmUp(lab, nav);
  lab.setReferenceTracker(reachableTarget(lab, 12.0, 0.0, -30 * kDegToRad));
  lab.freezeTip(true);
  nav.setMode(NavMode::Automatic);
  nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, false});
  ASSERT_TRUE(runUntil(lab, nav, [&] { return nav.state() == NavState::Stalled; }, 120.0)) << nav.status().message;
  EXPECT_EQ(nav.status().stall_recoveries, 0);
}

TEST(Navigator, RejectsIncompleteParameters) {
  auto p = navtest::navParams(ControllerKind::CathNav);
  p.arrival_tolerance_mm = kUnset;
  FakeCathLab lab;
  EXPECT_THROW(Navigator(p, FakeCathLab::catheter(), lab.robot(), FakeCathLab::calibration()), std::invalid_argument);
  p = navtest::navParams(ControllerKind::CathNav);
  p.hold_tolerance_mm = 0.1;  // below the arrival tolerance
  EXPECT_THROW(Navigator(p, FakeCathLab::catheter(), lab.robot(), FakeCathLab::calibration()), std::invalid_argument);
}
