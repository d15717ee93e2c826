#include "cathnav/sim/plant_motion.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "cathnav/common/numbers.hpp"


namespace cathnav::sim {

namespace {

Eigen::Vector3d unitOrZero(const Eigen::Vector3d& v) {
  const double n = v.norm();
  return n > 0.0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::Zero();
}
}  // namespace

PhysiologicalMotion::PhysiologicalMotion(const BreathingParams& breathing, const HeartParams& heart, std::uint64_t seed)
    : breathing_(breathing), heart_(heart) {
  // A stream of its own, so that adding draws elsewhere never shifts these phases.
  std::mt19937_64 rng(seed ^ 0x6d6f74696f6e3031ULL);
  std::uniform_real_distribution<double> phase(0.0, kTwoPi);
  breathing_phase_rad_ = phase(rng);
  cardiac_phase0_rad_ = phase(rng);
  sway_phase_rad_ = phase(rng);
  harmonic_phase_rad_ = phase(rng);
  slow_variation_phase_rad_ = phase(rng);  // drawn last: the earlier phases are those of before
  // Peak of |sin φ + h sin(2φ + ψ)| over a period, so cardiacWave stays within [−1, 1].
  auto wave = [&](double ph) {
    return std::abs(std::sin(ph) + heart_.second_harmonic * std::sin(2.0 * ph + harmonic_phase_rad_));
  };
  constexpr int kSamples = 360;
  int best = 0;
  for (int i = 1; i < kSamples; ++i) {
    if (wave(kTwoPi * i / kSamples) > wave(kTwoPi * best / kSamples)) best = i;
  }
  // Refine the sampled peak by a golden-section search over the neighbouring samples.
  double lo = kTwoPi * (best - 1) / kSamples, hi = kTwoPi * (best + 1) / kSamples;
  constexpr double kGolden = 0.618033988749895;
  for (int it = 0; it < 40; ++it) {
    const double m1 = hi - kGolden * (hi - lo);
    const double m2 = lo + kGolden * (hi - lo);
    if (wave(m1) < wave(m2)) {
      lo = m1;
    } else {
      hi = m2;
    }
  }
  const double peak = wave(0.5 * (lo + hi));
  cardiac_norm_ = peak > 0.0 ? 1.0 / peak : 1.0;
  lag_none_ = lagged(0.0);
  lag_base_ = lagged(heart_.base_phase_lag_deg * kTwoPi / 360.0);
  lag_flex_ = lagged(0.25 * kTwoPi);
  lag_sway_ = lagged(sway_phase_rad_);
  breathing_.direction = unitOrZero(breathing_.direction);
  heart_.chamber_direction = unitOrZero(heart_.chamber_direction);
  heart_.base_direction = unitOrZero(heart_.base_direction);
  heart_.flex_direction = unitOrZero(heart_.flex_direction);
}

PhysiologicalMotion::Lagged PhysiologicalMotion::lagged(double lag_rad) const {
  // sin(φ − λ) = sφ cλ − cφ sλ and sin(2φ − (2λ − ψ)) likewise, so every lagged copy of the
  // waveform comes from one sin/cos of the phase.
  Lagged l;
  l.c1 = std::cos(lag_rad);
  l.s1 = std::sin(lag_rad);
  l.c2 = std::cos(2.0 * lag_rad - harmonic_phase_rad_);
  l.s2 = std::sin(2.0 * lag_rad - harmonic_phase_rad_);
  return l;
}

double PhysiologicalMotion::waveFrom(const Lagged& l, double s, double c) const {
  const double s2 = 2.0 * s * c, c2 = c * c - s * s;
  return cardiac_norm_ * ((s * l.c1 - c * l.s1) + heart_.second_harmonic * (s2 * l.c2 - c2 * l.s2));
}

MotionSample PhysiologicalMotion::at(double t_s) const {
  const double ph = cardiacPhase(t_s);
  const double s = std::sin(ph), c = std::cos(ph);
  const Eigen::Vector3d breath = breathing_.amplitude_mm * breathingWave(t_s) * breathing_.direction;
  MotionSample m;
  m.cardiac_wave = waveFrom(lag_none_, s, c);
  m.chamber_scale = 1.0 + heart_.wall_pulsation * m.cardiac_wave;
  m.chamber_displacement_mm = breath + heart_.chamber_amplitude_mm * m.cardiac_wave * heart_.chamber_direction;
  m.base_displacement_mm = breath + heart_.base_amplitude_mm * waveFrom(lag_base_, s, c) * heart_.base_direction;
  m.shaft_flex_mm = heart_.shaft_flex_mm * waveFrom(lag_flex_, s, c) * heart_.flex_direction;
  m.reference_sway_mm = heart_.reference_sway_mm * waveFrom(lag_sway_, s, c);
  return m;
}

double PhysiologicalMotion::breathingWave(double t_s) const {
  return std::sin(kTwoPi * breathing_.frequency_hz * t_s + breathing_phase_rad_);
}

namespace {
constexpr double kSlowVariationHz = 0.1;  // Mayer waves, ≈ 10 s
}  // namespace

double PhysiologicalMotion::phaseIntegral(double rate_bpm, double t_s) const {
  // f(t) = f0·(1 + r·sin(2π f_b t + φ_b) + s·sin(2π f_m t + φ_m)); its integral in closed form,
  // so the motion stays a function of time alone.
  const double f0 = rate_bpm / 60.0;
  double ph = kTwoPi * f0 * t_s;
  if (heart_.rsa_fraction > 0.0) {
    const double fb = breathing_.frequency_hz;
    ph -= f0 * heart_.rsa_fraction / fb * std::cos(kTwoPi * fb * t_s + breathing_phase_rad_);
  }
  if (heart_.slow_variation_fraction > 0.0) {
    ph -= f0 * heart_.slow_variation_fraction / kSlowVariationHz *
          std::cos(kTwoPi * kSlowVariationHz * t_s + slow_variation_phase_rad_);
  }
  return ph;
}

double PhysiologicalMotion::cardiacPhase(double t_s) const {
  return phaseIntegral(heart_.rate_bpm, t_s) + cardiac_phase0_rad_;
}

double PhysiologicalMotion::instantaneousHeartRate_bpm(double t_s) const {
  const double fb = breathing_.frequency_hz;
  return heart_.rate_bpm * (1.0 + heart_.rsa_fraction * std::sin(kTwoPi * fb * t_s + breathing_phase_rad_) +
                            heart_.slow_variation_fraction *
                                std::sin(kTwoPi * kSlowVariationHz * t_s + slow_variation_phase_rad_));
}

double PhysiologicalMotion::cardiacWave(double t_s, double lag_rad) const {
  const double ph = cardiacPhase(t_s) - lag_rad;
  return cardiac_norm_ * (std::sin(ph) + heart_.second_harmonic * std::sin(2.0 * ph + harmonic_phase_rad_));
}

Eigen::Vector3d PhysiologicalMotion::baseDisplacement_mm(double t_s) const { return at(t_s).base_displacement_mm; }
Eigen::Vector3d PhysiologicalMotion::chamberDisplacement_mm(double t_s) const {
  return at(t_s).chamber_displacement_mm;
}
double PhysiologicalMotion::chamberScale(double t_s) const { return at(t_s).chamber_scale; }
Eigen::Vector3d PhysiologicalMotion::shaftFlex_mm(double t_s) const { return at(t_s).shaft_flex_mm; }
double PhysiologicalMotion::referenceSway_mm(double t_s) const { return at(t_s).reference_sway_mm; }

void PhysiologicalMotion::setHeartRate(double rate_bpm, double t_s) {
  // Keep the phase continuous at t_s: φ0' = φ0 + Φ_old(t) − Φ_new(t).
  cardiac_phase0_rad_ += phaseIntegral(heart_.rate_bpm, t_s) - phaseIntegral(rate_bpm, t_s);
  heart_.rate_bpm = rate_bpm;
}

}  // namespace cathnav::sim
