// Heart and breathing motion, determinism for a seed, and speed in virtual time.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <complex>
#include <string>
#include <thread>
#include <vector>

#include "cathnav/sim/plant.hpp"
#include "sim/plant_test_support.hpp"

namespace cathnav::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Power of the mean-removed series at frequency f (a single DFT bin), summed over axes.
double powerAt(const std::vector<Eigen::Vector3d>& x, double rate_hz, double f) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double p = 0.0;
  for (int axis = 0; axis < 3; ++axis) {
    std::complex<double> acc = 0.0;
    for (std::size_t n = 0; n < x.size(); ++n) {
      acc += (x[n][axis] - mean[axis]) * std::polar(1.0, -2.0 * kPi * f * static_cast<double>(n) / rate_hz);
    }
    p += std::norm(acc);
  }
  return p;
}

/// Frequency of the largest bin in [lo, hi] at resolution 1/T.
double peakFrequency(const std::vector<Eigen::Vector3d>& x, double rate_hz, double lo, double hi) {
  const double df = rate_hz / static_cast<double>(x.size());
  double best_f = lo, best_p = -1.0;
  for (double f = lo; f <= hi + 1e-9; f += df) {
    const double p = powerAt(x, rate_hz, f);
    if (p > best_p) best_p = p, best_f = f;
  }
  return best_f;
}

std::vector<Eigen::Vector3d> baseCoilTrack(CathLabPlant& plant, double rate_hz, double seconds, int slot = 0) {
  std::vector<Eigen::Vector3d> x;
  const int n = static_cast<int>(std::lround(rate_hz * seconds));
  for (int i = 0; i < n; ++i) {
    const double t = i / rate_hz;
    plant.advance(plant.startHandle(), t);
    x.push_back(plant.measure(t)[static_cast<std::size_t>(slot)].pose.position_mm);
  }
  return x;
}

TEST(PhysiologicalMotion, BaseCoilSpectrumPeaksAtTheBreathingAndHeartRates) {
  const PlantParams p = testing::defaultPlantParams();
  CathLabPlant plant(p);
  const auto x = baseCoilTrack(plant, 40.0, 40.0);  // 1600 frames, 0.025 Hz bins
  EXPECT_NEAR(peakFrequency(x, 40.0, 0.1, 0.6), p.breathing.frequency_hz, 0.025);
  EXPECT_NEAR(peakFrequency(x, 40.0, 0.8, 3.0), p.heart.rate_bpm / 60.0, 0.025);
}

TEST(PhysiologicalMotion, ChangingTheHeartRateMovesThePeakWithoutAJump) {
  CathLabPlant plant(testing::defaultPlantParams());
  plant.setHeartRate(120.0, 0.0);
  const auto x = baseCoilTrack(plant, 40.0, 40.0);
  EXPECT_NEAR(peakFrequency(x, 40.0, 0.8, 3.0), 2.0, 0.025);

  PhysiologicalMotion m(testing::defaultPlantParams().breathing, testing::defaultPlantParams().heart, 9);
  const double before = m.cardiacWave(12.3);
  m.setHeartRate(60.0, 12.3);
  EXPECT_NEAR(m.cardiacWave(12.3), before, 1e-9);
}

// Heart-rate variability: the beat-to-beat period swings with the breathing and drifts slowly,
// the mean rate stays the configured one, and the instantaneous rate is the phase's derivative.
TEST(PhysiologicalMotion, BeatToBeatPeriodsVaryWithTheBreathingAroundTheMeanRate) {
  PlantParams p = testing::defaultPlantParams();
  p.heart.rsa_fraction = 0.04;
  p.heart.slow_variation_fraction = 0.02;
  const PhysiologicalMotion m(p.breathing, p.heart, 21);
  // Beats are where the phase passes a multiple of 2π (bisection between 5 ms samples).
  std::vector<double> beats;
  const double dt = 0.005;
  for (double t = 0.0; t < 120.0; t += dt) {
    const double k0 = std::floor(m.cardiacPhase(t) / (2.0 * kPi)), k1 = std::floor(m.cardiacPhase(t + dt) / (2.0 * kPi));
    if (k1 > k0) {
      double lo = t, hi = t + dt;
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        (std::floor(m.cardiacPhase(mid) / (2.0 * kPi)) > k0 ? hi : lo) = mid;
      }
      beats.push_back(0.5 * (lo + hi));
    }
  }
  std::vector<double> rr;
  for (std::size_t i = 1; i < beats.size(); ++i) rr.push_back(beats[i] - beats[i - 1]);
  ASSERT_GT(rr.size(), 150u);
  double mean = 0.0;
  for (double r : rr) mean += r;
  mean /= static_cast<double>(rr.size());
  double var = 0.0, lo = 1e9, hi = 0.0;
  for (double r : rr) {
    var += (r - mean) * (r - mean);
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  const double sd = std::sqrt(var / static_cast<double>(rr.size() - 1));
  EXPECT_NEAR(60.0 / mean, p.heart.rate_bpm, 0.5);
  // ±4 % and ±2 % sinusoids: an SD of ≈ 3 % of the period, extremes within ±6 %.
  EXPECT_GT(sd / mean, 0.02);
  EXPECT_LT(sd / mean, 0.045);
  EXPECT_LT(hi / mean, 1.07);
  EXPECT_GT(lo / mean, 0.93);
  EXPECT_GT((hi - lo) / mean, 0.06);
  for (double t : {1.0, 17.3, 55.5}) {
    const double h = 1e-4;
    const double d_phase = (m.cardiacPhase(t + h) - m.cardiacPhase(t - h)) / (2.0 * h);
    EXPECT_NEAR(m.instantaneousHeartRate_bpm(t), d_phase * 60.0 / (2.0 * kPi), 1e-3) << t;
  }

  // Without variability every period is the same.
  p.heart.rsa_fraction = 0.0;
  p.heart.slow_variation_fraction = 0.0;
  const PhysiologicalMotion steady(p.breathing, p.heart, 21);
  EXPECT_NEAR(steady.instantaneousHeartRate_bpm(3.0), p.heart.rate_bpm, 1e-12);
  EXPECT_NEAR(steady.cardiacPhase(10.0) - steady.cardiacPhase(9.0), 2.0 * kPi * p.heart.rate_bpm / 60.0, 1e-9);
}

TEST(PhysiologicalMotion, SampleAtAnInstantAgreesWithTheWaveforms) {
  const PlantParams p = testing::defaultPlantParams();
  const PhysiologicalMotion m(p.breathing, p.heart, 4);
  for (double t : {0.0, 0.37, 5.1, 123.4}) {
    const MotionSample s = m.at(t);
    const double lag = p.heart.base_phase_lag_deg * kPi / 180.0;
    const Eigen::Vector3d breath = p.breathing.amplitude_mm * m.breathingWave(t) * p.breathing.direction.normalized();
    EXPECT_NEAR(s.cardiac_wave, m.cardiacWave(t), 1e-12);
    EXPECT_LT((s.base_displacement_mm -
               (breath + p.heart.base_amplitude_mm * m.cardiacWave(t, lag) * p.heart.base_direction.normalized()))
                  .norm(),
              1e-12);
    EXPECT_LT(
        (s.shaft_flex_mm - p.heart.shaft_flex_mm * m.cardiacWave(t, 0.5 * kPi) * p.heart.flex_direction.normalized())
            .norm(),
        1e-12);
    EXPECT_LE(std::abs(m.cardiacWave(t)), 1.0 + 1e-9);
  }
}

TEST(PhysiologicalMotion, BreathingMovesBaseAndWallTogether) {
  PlantParams p = testing::stillPlantParams();
  p.breathing.amplitude_mm = 6.0;
  CathLabPlant plant(p);
  double max_base_motion = 0.0;
  const Eigen::Vector3d gap0 = plant.truth().o1_mm - plant.landmarkWallPoint("high_ra", 0.0);
  for (int i = 1; i <= 80; ++i) {
    const double t = 0.05 * i;
    plant.advance(plant.startHandle(), t);
    const PlantTruth tr = plant.truth();
    max_base_motion = std::max(max_base_motion, (tr.T_tracker_base.translation() - p.base.position_mm).norm());
    EXPECT_LT((tr.o1_mm - plant.landmarkWallPoint("high_ra", t) - gap0).norm(), 1e-9);
  }
  EXPECT_GT(max_base_motion, 5.0);  // several mm (0.25 Hz, 6 mm amplitude)
}

TEST(PhysiologicalMotion, ReferenceCoilSwaysMoreThanTheShaftBase) {
  PlantParams p = testing::defaultPlantParams();
  p.breathing.amplitude_mm = 0.0;  // look at the cardiac part only
  CathLabPlant plant(p);
  double base_ss = 0.0, ref_ss = 0.0;
  Eigen::Vector3d base_mean = Eigen::Vector3d::Zero(), ref_mean = Eigen::Vector3d::Zero();
  std::vector<PlantTruth> track;
  for (int i = 0; i < 400; ++i) {
    plant.advance(plant.startHandle(), 0.01 * i);
    track.push_back(plant.truth());
    base_mean += track.back().o1_mm;
    ref_mean += track.back().sensors[2].position_mm;
  }
  base_mean /= 400.0;
  ref_mean /= 400.0;
  for (const auto& tr : track) {
    base_ss += (tr.o1_mm - base_mean).squaredNorm();
    ref_ss += (tr.sensors[2].position_mm - ref_mean).squaredNorm();
  }
  const double base_rms = std::sqrt(base_ss / 400.0), ref_rms = std::sqrt(ref_ss / 400.0);
  EXPECT_GT(base_rms, 0.5);            // a few mm peak at the shaft
  EXPECT_GT(ref_rms, 1.5 * base_rms);  // the flexible reference coil sways more (§5.1)
}

TEST(PlantDeterminism, SameSeedGivesIdenticalTrajectoriesAndReadings) {
  auto run = [](std::uint64_t seed) {
    CathLabPlant plant(testing::defaultPlantParams(), seed);
    std::vector<double> out;
    for (int i = 0; i < 400; ++i) {
      const double t = 0.025 * i;
      model::HandlePosition h = plant.startHandle();
      h.knob_deg += 8.0 * std::sin(0.7 * t);
      h.twist_deg = 40.0 * std::sin(0.3 * t);
      plant.advance(h, t);
      const TrackerSample s = plant.measure(t);
      for (const auto& r : s) {
        out.push_back(r.pose.position_mm.x());
        out.push_back(r.pose.orientation.w());
        out.push_back(r.missing ? 1.0 : 0.0);
      }
      out.push_back(plant.truth().o6_mm.z());
    }
    return out;
  };
  const auto a = run(42), b = run(42), c = run(43);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "at " << i;  // bit-identical
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differing += a[i] != c[i] ? 1 : 0;
  EXPECT_GT(differing, a.size() / 2);
}

TEST(PlantDeterminism, TruthDoesNotDependOnTheSteppingRate) {
  // Rate-independent hysteresis and motion as a function of time: stepping the same handle
  // path at 1 kHz or at 40 Hz ends in the same state.
  auto endState = [](double rate_hz) {
    CathLabPlant plant(testing::defaultPlantParams());
    const model::HandlePosition s = plant.startHandle();
    const int n = static_cast<int>(std::lround(2.0 * rate_hz));
    for (int i = 1; i <= n; ++i) {
      const double f = static_cast<double>(i) / n;  // one monotone move per axis
      plant.advance({s.travel_mm - 5.0 * f, s.twist_deg + 30.0 * f, s.knob_deg + 2.0 * f}, 2.0 * f);
    }
    return plant.truth();
  };
  const PlantTruth fast = endState(1000.0), slow = endState(40.0);
  EXPECT_FALSE(fast.in_contact);
  EXPECT_LT((fast.o6_mm - slow.o6_mm).norm(), 1e-9);
  EXPECT_NEAR(fast.joints.theta2_rad, slow.joints.theta2_rad, 1e-12);
}

TEST(PlantThreads, TheEmulatorThreadMaySampleWhileTheStagesAdvance) {
  // TrackerSource::sample is called from the Aurora emulator's thread (tracker_source.hpp).
  CathLabPlant plant(testing::defaultPlantParams());
  std::atomic<bool> done{false};
  std::atomic<bool> sampling{false};
  std::thread stages([&] {
    // Start advancing only once the sampler runs, so that the two really overlap.
    while (!sampling.load()) std::this_thread::yield();
    model::HandlePosition h = plant.startHandle();
    for (int i = 1; i <= 4000; ++i) {
      h.knob_deg = plant.startHandle().knob_deg + 3.0 * std::sin(1e-3 * i);
      plant.advance(h, 1e-3 * i);
    }
    done = true;
  });
  int frames = 0;
  double last_t = -1.0;
  do {
    plant.sample(0.0);  // earlier than the plant's time: reads the current state
    const double t = plant.truth().t_s;
    EXPECT_GE(t, last_t);  // time never runs backwards
    last_t = t;
    ++frames;
    sampling = true;
  } while (!done.load());
  stages.join();
  EXPECT_NEAR(plant.truth().t_s, 4.0, 1e-12);
  EXPECT_GT(frames, 0);
}

// The plant's speed is a benchmark figure, not a unit test (docs/performance.md: `bench navigation`
// runs 10 813 s of virtual time, plant and VXM pair included, in 5 s of wall time).

}  // namespace
}  // namespace cathnav::sim
