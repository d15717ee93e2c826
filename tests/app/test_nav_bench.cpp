// The virtual-time navigation and model-validation benchmarks on the default plant: short runs
// that check the harness (VXM programs, figures, determinism), not the headline numbers
// (those are in docs/performance.md, from `cathnav-cli bench navigation`).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "cathnav/app/nav_bench.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/model/calibration.hpp"
#include "cathnav/sim/plant_params.hpp"
#include "app_test_support.hpp"
#include "sanitizer_scale.hpp"

using namespace cathnav;

using app::testing::defaultPlant;
using app::testing::shippedConfig;

TEST(NavBenchPeakRates, ACircleAtConstantSpeedGivesTheCentralDifferencesExactly) {
  // On a circle the central differences have the same length at every sample:
  // speed A·sin(ω·dt)/dt and acceleration A·(2 − 2·cos(ω·dt))/dt², which tend to A·ω and A·ω².
  const double A = 2.0, w = 2.0 * 3.14159265358979 * 1.5, dt = 0.025;
  std::vector<Eigen::Vector3d> v;
  for (int k = 0; k < 40; ++k) v.emplace_back(5.0 + A * std::cos(w * k * dt), -3.0 + A * std::sin(w * k * dt), 7.0);
  const app::PeakRates r = app::peakRates(v, dt);
  EXPECT_NEAR(r.speed, A * std::sin(w * dt) / dt, 1e-9);
  EXPECT_NEAR(r.accel, A * (2.0 - 2.0 * std::cos(w * dt)) / (dt * dt), 1e-9);
  EXPECT_NEAR(r.speed, A * w, 0.02 * A * w);
  EXPECT_NEAR(r.accel, A * w * w, 0.02 * A * w * w);
}

TEST(NavBenchPeakRates, AStillSignalHasNoRatesAndTooFewSamplesHaveNone) {
  const std::vector<Eigen::Vector3d> still(10, Eigen::Vector3d(1.0, 2.0, 3.0));
  const app::PeakRates r = app::peakRates(still, 0.025);
  EXPECT_EQ(r.speed, 0.0);
  EXPECT_EQ(r.accel, 0.0);
  const app::PeakRates two = app::peakRates({Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()}, 0.025);
  EXPECT_TRUE(std::isnan(two.speed));
  EXPECT_TRUE(std::isnan(two.accel));
  EXPECT_THROW(app::peakRates(still, 0.0), std::invalid_argument);
}

TEST(NavBench, FollowingTheBeatAtAnInteriorTargetWouldTakeMoreThanTheTipLimitsAllow) {
  // The motion floor at an interior target is the chamber's beat against the free shaft's; a
  // controller that removed it would have to move the tip with the difference. On the default
  // plant that takes more tip speed than the limit allows and more acceleration than the VXM's
  // ramps gave the tip in the same run, so the floor is a property of the plant, the limit and
  // the robot, not of a controller (performance.md).
  const config::AppConfig cfg = shippedConfig();
  app::NavBenchOptions o;
  o.protocol = app::BenchProtocol::Random;
  o.seed = 1;
  o.trials = 6;  // every other target is interior
  o.controllers = {control::ControllerKind::CathNav};
  const auto rep = app::runNavigationBenchmark(o, cfg, defaultPlant());
  ASSERT_EQ(rep.summaries.size(), 1u);
  const auto& s = rep.summaries[0];
  ASSERT_GE(s.interior_trials, 2);
  EXPECT_GT(s.max_robot_tip_accel_mm_s2, 10.0) << "no robot acceleration measured";
  EXPECT_GT(s.follow_accel_mm_s2.median, s.max_robot_tip_accel_mm_s2);
  EXPECT_GT(s.follow_speed_mm_s.median, cfg.controller.max_tip_speed_mm_s);
  for (const auto& t : rep.trials) {
    if (t.outcome != "arrived") continue;
    EXPECT_TRUE(std::isfinite(t.follow_accel_mm_s2)) << "trial " << t.index;
    // Removing a floor of f mm takes at least some motion: a tip held still has f = 0.
    if (!t.on_wall) {
      EXPECT_GT(t.motion_floor_mm, 0.5) << "trial " << t.index;
    }
  }
}

TEST(NavBench, ThesisProtocolRunsBothControllersWithinTheLimits) {
  app::NavBenchOptions o;
  o.protocol = app::BenchProtocol::Thesis;
  o.trials = 3;  // one per landmark
  int seen = 0;
  const auto rep = app::runNavigationBenchmark(o, shippedConfig(), defaultPlant(), [&](const app::NavTrial&) { ++seen; });
  ASSERT_EQ(rep.summaries.size(), 2u);
  EXPECT_EQ(seen, 6);
  for (const auto& s : rep.summaries) {
    EXPECT_EQ(s.trials, 3);
    EXPECT_EQ(s.limit_violations, 0) << control::controllerKindName(s.controller);
    EXPECT_LE(s.final_distance_mm.median, s.final_distance_mm.p95 + 1e-12);
    EXPECT_EQ(s.landmarks.size(), 3u);
  }
  for (const auto& t : rep.trials) {
    // The per-trial bound is a lower bound of what any controller achieves.
    ASSERT_TRUE(std::isfinite(t.lower_bound_s)) << t.target;
    EXPECT_GT(t.duration_s, t.lower_bound_s) << t.target;
    EXPECT_GT(t.initial_distance_mm, 5.0);
    EXPECT_GT(t.moves, 0);
  }
  const auto& cathnav = rep.summaries[1];
  EXPECT_EQ(cathnav.controller, control::ControllerKind::CathNav);
  EXPECT_GE(cathnav.successes, 2);
  EXPECT_LT(cathnav.duration_s.median, rep.summaries[0].duration_s.median);  // faster than the thesis
  EXPECT_TRUE(std::isfinite(rep.duration_over_bound_median));
}

TEST(NavBench, NeitherControllerDrivesTheTipFasterThanTheTipSpeedLimit) {
  // Measured on the plant's own shape, not on the navigator's model: the speed bound the
  // navigators compute from their model must hold for the catheter they actually move. Seed 22
  // has a near-axis target whose fast twists of a nearly straight shaft broke a bound with only
  // a relative margin (20.9 mm/s against 20).
  app::NavBenchOptions o;
  o.protocol = app::BenchProtocol::Random;
  o.seed = 22;
  o.trials = 8;
  const config::AppConfig cfg = shippedConfig();
  const auto rep = app::runNavigationBenchmark(o, cfg, defaultPlant());
  ASSERT_EQ(rep.summaries.size(), 2u);
  for (const auto& t : rep.trials) {
    EXPECT_LE(t.max_robot_tip_speed_mm_s, cfg.controller.max_tip_speed_mm_s)
        << control::controllerKindName(t.controller) << " trial " << t.index;
  }
  for (const auto& s : rep.summaries) EXPECT_GT(s.max_robot_tip_speed_mm_s, 1.0) << "no motion measured";
}

TEST(NavBench, WhereTheKnobMapAndTheEstimateDisagreeOnTheBendTheTipStaysWithinTheSpeedLimit) {
  // The handle target is the maps' inverse applied to the maps' own state, so the shaft bends
  // where the maps say even when the last estimate put it elsewhere; the speed bound samples
  // both (Navigator::sensitivityAt). With the bends of the estimate alone, and the knob's play
  // identified as shipped, trial 64 of random seed 7 drove the tip at 24.6 mm/s.
  const config::AppConfig cfg = shippedConfig();
  ASSERT_TRUE(cfg.controller.cathnav.identify_knob_play);
  app::NavBenchOptions o;
  o.protocol = app::BenchProtocol::Random;
  o.seed = 7;
  o.trials = test_scale::sampleCount(64);
  o.controllers = {control::ControllerKind::CathNav};
  const auto rep = app::runNavigationBenchmark(o, cfg, defaultPlant());
  ASSERT_EQ(rep.trials.size(), static_cast<std::size_t>(o.trials));
  for (const auto& t : rep.trials) EXPECT_LE(t.max_robot_tip_speed_mm_s, cfg.controller.max_tip_speed_mm_s) << "trial " << t.index;
}

TEST(NavBench, WithTheOnlineIdentificationTheTipStaysWithinTheSpeedLimitBarTheShaftsOwnSlips) {
  // The identified maps can mispredict the bend a move makes, and with it the radius a following
  // twist swings: the bound then ignores the configuration (Navigator::sensitivityAt). Before
  // that, trial 21 of random seed 2 drove the tip at 26 mm/s. What remains above the limit is
  // the shaft's own stick-slip (a slip turns it faster than the handle), a few per cent.
  config::AppConfig cfg = shippedConfig();
  cfg.controller.cathnav.identify_online = true;
  cfg.controller.cathnav.knob_hysteresis = "reversal_lines";  // what the identification fits
  cfg.controller.cathnav.identify_knob_play = false;           // the play model's k3 fit
  cfg.controller.cathnav.knob_dead_zone_search_deg = 0.0;      // ... and its dead-zone search
  app::NavBenchOptions o;
  o.protocol = app::BenchProtocol::Random;
  o.seed = 2;
  o.trials = 24;
  o.controllers = {control::ControllerKind::CathNav};
  const auto rep = app::runNavigationBenchmark(o, cfg, defaultPlant());
  ASSERT_EQ(rep.summaries.size(), 1u);
  EXPECT_GT(rep.summaries[0].max_robot_tip_speed_mm_s, 1.0) << "no motion measured";
  EXPECT_LE(rep.summaries[0].max_robot_tip_speed_mm_s, 1.05 * cfg.controller.max_tip_speed_mm_s);
}

TEST(NavBench, TouchingByTheBeatPushesTheWallLessThanApproachingTheCoilDirectly) {
  // The thesis protocol's three landmarks, 15 wall targets per seed. Approaching the coil
  // directly lands the tip in contact as deep as the model's error puts it; touching by the
  // beat stops short and goes in by what the beat's band asks for, capped. The difference is in
  // the tail: a direct approach also lands softly now and then, so its median push can be the
  // lower one on a seed (seed 1 since session 16: 1.73 against 1.94 mm), while its deep landings
  // are what the band removes (seeds 1–16: 93 against 13 trials over 3 mm).
  app::NavBenchOptions o;
  o.protocol = app::BenchProtocol::Thesis;
  o.controllers = {control::ControllerKind::CathNav};
  config::AppConfig by_band = shippedConfig();
  ASSERT_TRUE(by_band.controller.cathnav.touch_by_band) << "the shipped configuration touches by the beat";
  config::AppConfig direct = by_band;
  direct.controller.cathnav.touch_by_band = false;
  direct.controller.cathnav.precontact_mm = 0.0;
  direct.controller.cathnav.stage_tolerance_mm = 1.2;
  int band_over_2 = 0, coil_over_2 = 0, band_over_3 = 0, coil_over_3 = 0;
  double band_max = 0.0, coil_max = 0.0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    o.seed = seed;
    const auto a = app::runNavigationBenchmark(o, by_band, defaultPlant());
    const auto b = app::runNavigationBenchmark(o, direct, defaultPlant());
    ASSERT_EQ(a.summaries.size(), 1u);
    ASSERT_EQ(b.summaries.size(), 1u);
    const auto& band = a.summaries[0];
    const auto& coil = b.summaries[0];
    EXPECT_EQ(band.wall_trials, 15);
    EXPECT_GE(band.successes, 14) << "seed " << seed;
    EXPECT_LE(band.final_distance_mm.median, 1.0) << "seed " << seed;
    band_over_2 += band.wall_trials_over_2mm;
    coil_over_2 += coil.wall_trials_over_2mm;
    for (const auto& t : a.trials) band_over_3 += t.max_wall_push_mm > 3.0 ? 1 : 0;
    for (const auto& t : b.trials) coil_over_3 += t.max_wall_push_mm > 3.0 ? 1 : 0;
    band_max = std::max(band_max, band.max_wall_push_mm);
    coil_max = std::max(coil_max, coil.max_wall_push_mm);
    for (const auto& t : a.trials) {
      if (t.outcome != "arrived") continue;
      // The held beat's range is measured (at frame times), and the trial's max covers it and the
      // approach's (the plant's maximum is taken at its own, finer steps).
      EXPECT_LE(t.held_push_min_mm, t.held_push_max_mm) << t.index;
      EXPECT_LE(t.held_push_max_mm, t.max_wall_push_mm + 1e-12) << t.index;
      EXPECT_LE(t.push_until_last_move_mm, t.max_wall_push_mm + 1e-12) << t.index;
    }
  }
  EXPECT_LT(band_over_2, coil_over_2);
  EXPECT_LT(2 * band_over_3, coil_over_3) << band_over_3 << " against " << coil_over_3;
  EXPECT_LT(band_max, coil_max);
}

TEST(NavBench, SearchingTheKnobDeadZoneRecoversACatheterWhoseDeadZoneIsWiderThanConfigured) {
  // The plant's knob dead zone at 15° against the config's 10°: with θ0 taken as known, the maps
  // bend the shaft 13.5° short near the straight shaft (thesis seed 1: 14 of 15, median 7.6 s,
  // p95 31.6 s, 8.5 mm of push). The dead-zone search of KnobPlayIdentifier finds it (15 of 15,
  // 5.9 s, 17.8 s, 4.7 mm).
  sim::PlantParams plant = defaultPlant();
  plant.knob.dead_zone_deg = 15.0;
  app::NavBenchOptions o;
  o.protocol = app::BenchProtocol::Thesis;
  o.seed = 1;
  o.controllers = {control::ControllerKind::CathNav};
  const config::AppConfig searching = shippedConfig();
  ASSERT_GT(searching.controller.cathnav.knob_dead_zone_search_deg, 5.0) << "the shipped search covers a 5° error";
  config::AppConfig known = searching;
  known.controller.cathnav.knob_dead_zone_search_deg = 0.0;
  const auto a = app::runNavigationBenchmark(o, searching, plant);
  const auto b = app::runNavigationBenchmark(o, known, plant);
  ASSERT_EQ(a.summaries.size(), 1u);
  ASSERT_EQ(b.summaries.size(), 1u);
  const auto& found = a.summaries[0];
  const auto& assumed = b.summaries[0];
  EXPECT_EQ(found.successes, 15);
  EXPECT_GE(found.successes, assumed.successes);
  EXPECT_LT(found.duration_s.median, assumed.duration_s.median);
  EXPECT_LT(found.duration_s.p95, 0.75 * assumed.duration_s.p95);
  EXPECT_LT(found.max_wall_push_mm, assumed.max_wall_push_mm);
}

TEST(NavBench, TheSameSeedGivesTheSameFigures) {
  app::NavBenchOptions o;
  o.protocol = app::BenchProtocol::Random;
  o.trials = 2;
  o.controllers = {control::ControllerKind::CathNav};
  const auto a = app::runNavigationBenchmark(o, shippedConfig(), defaultPlant());
  const auto b = app::runNavigationBenchmark(o, shippedConfig(), defaultPlant());
  ASSERT_EQ(a.trials.size(), 2u);
  ASSERT_EQ(b.trials.size(), 2u);
  for (std::size_t i = 0; i < a.trials.size(); ++i) {
    EXPECT_EQ(a.trials[i].final_distance_mm, b.trials[i].final_distance_mm);
    EXPECT_EQ(a.trials[i].duration_s, b.trials[i].duration_s);
    EXPECT_EQ(a.trials[i].on_wall, i % 2 == 0);  // wall and interior targets alternate
  }
}

TEST(NavBench, TheFinalDistanceLiesBetweenItsStaticOffsetAndTheOffsetPlusTheMotionFloor) {
  // mean|v| ≥ |mean v| (Jensen) and mean|v| ≤ |mean v| + mean|v − mean v| (triangle), over the
  // same heart period of samples: the split printed beside the final distance must obey both.
  app::NavBenchOptions o;
  o.protocol = app::BenchProtocol::Random;
  o.trials = 4;
  o.controllers = {control::ControllerKind::CathNav};
  const auto rep = app::runNavigationBenchmark(o, shippedConfig(), defaultPlant());
  ASSERT_EQ(rep.trials.size(), 4u);
  for (const auto& t : rep.trials) {
    EXPECT_GT(t.motion_floor_mm, 0.0) << t.target;  // the heart moves tip and target differently
    EXPECT_LE(t.final_offset_mm, t.final_distance_mm + 1e-9) << t.target;
    EXPECT_LE(t.final_distance_mm, t.final_offset_mm + t.motion_floor_mm + 1e-9) << t.target;
  }
  ASSERT_EQ(rep.summaries.size(), 1u);
  EXPECT_LE(rep.summaries[0].final_offset_mm.median, rep.summaries[0].final_offset_mm.p95 + 1e-12);
}

TEST(NavBench, TheCalibrationIsMadeInTheTrackersFieldSoAlg33FindsTheTipWhereTheTrackerSeesIt) {
  // Alg 3.2's third coil reads in the same biased field as the shaft coils. With the vectors
  // the lab measures, Alg 3.3 on the readings must put O6 where a coil at the true O6 would
  // read (trackedPositionOf), to within the calibration's stopping precision; a calibration
  // against the unbiased truth would leave the field's bias (≈ 0.6 mm) in v6 instead.
  const config::AppConfig cfg = shippedConfig();
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    app::VirtualCathLab lab(cfg, defaultPlant(), seed);
    const model::CalibrationVectors v = lab.calibrate(cfg.calibration);
    Eigen::Vector3d err = Eigen::Vector3d::Zero();
    int n = 0;
    for (int i = 0; i < 400; ++i) {
      lab.advanceTo(lab.now_s() + 0.025);
      const control::TrackerFrame f = lab.frame();
      const auto& s1 = f.coil(control::TrackedCoil::Base);
      const auto& s2 = f.coil(control::TrackedCoil::Tip);
      if (!s1.valid || !s2.valid) continue;
      const model::KeyPositions k = model::keyPositions(s1.pose, s2.pose, v);
      err += k.o6_mm - lab.plant().trackedPositionOf(lab.plant().truth().o6_mm, lab.now_s());
      ++n;
    }
    ASSERT_GT(n, 350);
    EXPECT_LT((err / n).norm(), 0.3) << "seed " << seed;
  }
}

TEST(NavBench, ModelValidationErrorsAreInTheInVivoRange) {
  app::ModelBenchOptions o;
  o.cycles = 2;
  const auto rep = app::runModelValidationBenchmark(o, shippedConfig(), defaultPlant());
  // One measurement per step; a frame the tracker dropped is a step without one.
  EXPECT_LE(rep.deflection.samples, 2 * 80);
  EXPECT_GE(rep.deflection.samples, 2 * 80 * 95 / 100);
  EXPECT_LE(rep.combined.samples, 2 * 72);
  EXPECT_GE(rep.combined.samples, 2 * 72 * 95 / 100);
  for (const auto* t : {&rep.deflection, &rep.combined}) {
    // Tables 5.1/5.2 report 2–5 mm; a plant that gives less than 0.3 mm would be too kind.
    EXPECT_GT(t->mean_euclidean_mm, 0.3) << t->experiment;
    EXPECT_LT(t->mean_euclidean_mm, 8.0) << t->experiment;
    EXPECT_TRUE(t->sd_mm.allFinite());
  }
}

TEST(NavBench, TheTravelMapIsIdentifiedWhileNavigating_226) {
  // The default plant's shaft follows the handle with k1 = 0.9 and a 2-mm reversal dead band;
  // the shipped config has the bench's 0.95 and 1 mm. Over one thesis protocol the travel
  // identifier finds the plant's map to within a grid step (0.025, 0.25 mm); with it off the
  // navigator keeps the config's.
  const sim::PlantParams plant = defaultPlant();
  ASSERT_DOUBLE_EQ(plant.translation.k1, 0.9);
  ASSERT_DOUBLE_EQ(plant.translation.backlash_mm, 2.0);
  app::NavBenchOptions o;
  o.protocol = app::BenchProtocol::Thesis;
  o.seed = 2;
  o.controllers = {control::ControllerKind::CathNav};
  const config::AppConfig on = shippedConfig();
  ASSERT_TRUE(on.controller.cathnav.identify_travel);
  config::AppConfig off = on;
  off.controller.cathnav.identify_travel = false;
  const auto a = app::runNavigationBenchmark(o, on, plant);
  const auto b = app::runNavigationBenchmark(o, off, plant);
  ASSERT_EQ(a.trials.size(), 15u);
  ASSERT_EQ(b.trials.size(), 15u);
  EXPECT_NEAR(a.trials.back().travel_slope, 0.9, 0.026);
  EXPECT_NEAR(a.trials.back().travel_backlash_mm, 2.0, 0.26);
  EXPECT_DOUBLE_EQ(b.trials.back().travel_slope, on.controller.actuation.travel_slope);
  EXPECT_NEAR(b.trials.back().travel_backlash_mm, on.controller.actuation.travel_backlash_mm, 1e-9);
  EXPECT_EQ(a.summaries[0].successes, 15);
}
