// RingTracker on scripted detection streams: M-of-N confirmation against sporadic static
// phantoms, recovery from a wrong lock, replacement with hysteresis, coasting and expiry,
// out-of-view frames, the score against its formula and the Kalman filter against the batch
// least-squares solution of the same linear-Gaussian model.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "earol/core/error.hpp"
#include "earol/tracking/ring_tracker.hpp"

namespace et = earol::tracking;
using Eigen::Vector3d;

namespace {

et::RingDetectionResult frame(const std::vector<Vector3d>& centers) {
  et::RingDetectionResult r;
  for (const Vector3d& c : centers) {
    et::RingDetection d;
    d.center_world = c;
    r.rings.push_back(d);
  }
  r.status = centers.empty() ? et::RingDetectionResult::Status::kNoRing
                             : et::RingDetectionResult::Status::kDetected;
  return r;
}

const et::Track* find_track(const et::RingTracker& tracker, int id) {
  for (const et::Track& t : tracker.tracks())
    if (t.id == id) return &t;
  return nullptr;
}

/// The track nearest to p within max_m, nullptr if none.
const et::Track* track_near(const et::RingTracker& tracker, const Vector3d& p, double max_m) {
  const et::Track* best = nullptr;
  for (const et::Track& t : tracker.tracks()) {
    const double d = (t.x.head<3>() - p).norm();
    if (d < max_m && (best == nullptr || d < (best->x.head<3>() - p).norm())) best = &t;
  }
  return best;
}

double t_of(int k) { return 0.1 * k; }

}  // namespace

// --- Kept from the single-track tracker, adapted: a track is now reported only after
// M-of-N (3 of 5) detections instead of 2, so the first two frames report nothing.

TEST(RingTracker, ConvergesOnAConstantVelocityTarget) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.03);
  et::RingTracker tracker;
  const Vector3d p0(2.0, -1.0, 1.3), v(1.0, 0.4, 0.0);
  for (int k = 0; k <= 20; ++k) {
    const double t = t_of(k);
    const Vector3d z = p0 + v * t + Vector3d(noise(rng), noise(rng), noise(rng));
    const et::TrackerUpdate u = tracker.update(t, std::optional<Vector3d>(z));
    if (k < 2)
      EXPECT_EQ(u.status, et::TrackerUpdate::Status::kNoTrack) << k;
    else if (k == 2)
      EXPECT_EQ(u.status, et::TrackerUpdate::Status::kAcquired);
    else
      EXPECT_EQ(u.status, et::TrackerUpdate::Status::kUpdated) << k;
    EXPECT_EQ(u.tracks_alive, 1) << k;
  }
  const earol::TargetEstimate& e = tracker.estimate();
  EXPECT_TRUE(e.tracked);
  EXPECT_EQ(e.detections, 21);
  EXPECT_GT(e.confidence, 0.9);
  EXPECT_LE(e.confidence, 1.0);
  EXPECT_LT((e.v_world - v).norm(), 0.2);  // 2 s after birth (10 Hz detections)
  EXPECT_LT((e.p_world - (p0 + 2.0 * v)).norm(), 0.05);
  EXPECT_NEAR(tracker.predict(2.5).p_world.x(), e.p_world.x() + 0.5 * e.v_world.x(), 1e-12);
}

TEST(RingTracker, OneStepMatchesTheKalmanClosedForm) {
  et::RingTrackerConfig cfg;
  et::RingTracker tracker(cfg);
  tracker.update(0.0, std::optional<Vector3d>(Vector3d(1, 2, 3)));
  tracker.update(0.1, std::optional<Vector3d>(Vector3d(1.1, 2, 3)));
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const et::Track& tr = tracker.tracks().front();
  EXPECT_FALSE(tr.confirmed);  // 2 of 5: still tentative
  EXPECT_FALSE(tracker.estimate().tracked);
  EXPECT_EQ(tracker.estimate().confidence, 0.0);
  // Per axis (x): prior P0 = diag(σm², σv²); predict over dt then update with H = [1 0].
  const double dt = 0.1, q = cfg.accel_noise_psd, sm2 = std::pow(cfg.measurement_sigma_m, 2);
  const double sv2 = std::pow(cfg.initial_velocity_sigma_mps, 2);
  const double Ppp = sm2 + dt * dt * sv2 + q * dt * dt * dt / 3.0;
  const double Ppv = dt * sv2 + q * dt * dt / 2.0;
  const double Pvv = sv2 + q * dt;
  const double S = Ppp + sm2;
  const double kp = Ppp / S, kv = Ppv / S;
  const double y = 1.1 - 1.0;
  EXPECT_NEAR(tr.x(0), 1.0 + kp * y, 1e-12);
  EXPECT_NEAR(tr.x(3), kv * y, 1e-12);
  EXPECT_NEAR(tr.P(0, 0), (1 - kp) * Ppp, 1e-12);
  EXPECT_NEAR(tr.P(3, 3), Pvv - kv * Ppv, 1e-12);
  EXPECT_NEAR(tr.P(0, 3), (1 - kp) * Ppv, 1e-12);
  // The score of that one associated detection, from Blackman's formula written out per axis:
  // ΔL = ln P_D + ln N(z; ẑ, S) − ln λ, S = diag(S, S, S_z), ẑ = (1, 2, 3); the vertical axis
  // has its own velocity prior and process noise.
  const double svz2 = std::pow(cfg.initial_vertical_velocity_sigma_mps, 2),
               qz = cfg.vertical_accel_noise_psd;
  const double S_z = sm2 + dt * dt * svz2 + qz * dt * dt * dt / 3.0 + sm2;
  const double log_n =
      -0.5 * (y * y / S + 2.0 * std::log(2.0 * M_PI * S) + std::log(2.0 * M_PI * S_z));
  EXPECT_NEAR(tr.score,
              cfg.score_forgetting * cfg.birth_score + std::log(cfg.p_detect) + log_n -
                  std::log(cfg.clutter_density_per_m3),
              1e-9);
}

TEST(RingTracker, GatesOutliersLosesAndReacquires) {
  et::RingTrackerConfig cfg;
  et::RingTracker tracker(cfg);
  const Vector3d v(0.5, 0.0, 0.0);
  int k = 0;
  for (; k < 15; ++k)
    tracker.update(t_of(k), std::optional<Vector3d>(Vector3d(0, 0, 1) + v * t_of(k)));
  ASSERT_TRUE(tracker.estimate().tracked);
  const int id = tracker.reported_id();
  // A far outlier (another object) is gated out of the reported track and starts a tentative one.
  et::TrackerUpdate u = tracker.update(t_of(k), std::optional<Vector3d>(Vector3d(5, 5, 1)));
  EXPECT_EQ(u.status, et::TrackerUpdate::Status::kGated);
  EXPECT_EQ(u.births, 1);
  EXPECT_EQ(u.tracks_alive, 2);
  EXPECT_EQ(u.confirmed_id, id);
  ++k;
  // The closest of several detections is fused.
  const Vector3d near = Vector3d(0, 0, 1) + v * t_of(k);
  u = tracker.update(t_of(k), frame({Vector3d(-4, 2, 1), near}));
  EXPECT_EQ(u.status, et::TrackerUpdate::Status::kUpdated);
  EXPECT_LT((tracker.estimate().p_world - near).norm(), 0.05);
  // No detections: coasting, then lost after lost_after_s.
  int coasting = 0;
  do {
    ++k;
    u = tracker.update(t_of(k), std::optional<Vector3d>());
    coasting += u.status == et::TrackerUpdate::Status::kCoasting;
  } while (u.status == et::TrackerUpdate::Status::kCoasting && coasting < 100);
  EXPECT_EQ(u.status, et::TrackerUpdate::Status::kLost);
  EXPECT_EQ(coasting, static_cast<int>(std::lround(cfg.lost_after_s / 0.1)));
  EXPECT_FALSE(tracker.estimate().tracked);
  EXPECT_FALSE(tracker.has_track());
  EXPECT_FALSE(tracker.region_of_interest(t_of(k)).has_value());
  // Re-acquisition elsewhere: tentative until 3 of 5.
  for (int i = 0; i < 3; ++i) {
    ++k;
    u = tracker.update(t_of(k), std::optional<Vector3d>(Vector3d(3 + 0.01 * i, 3, 1)));
    EXPECT_EQ(u.status,
              i < 2 ? et::TrackerUpdate::Status::kNoTrack : et::TrackerUpdate::Status::kAcquired)
        << i;
  }
  EXPECT_TRUE(tracker.estimate().tracked);
  EXPECT_NE(tracker.reported_id(), id);
  ASSERT_TRUE(tracker.region_of_interest(t_of(k)).has_value());
  EXPECT_LT((tracker.region_of_interest(t_of(k))->center_world - Vector3d(3.02, 3, 1)).norm(),
            0.05);
}

TEST(RingTracker, SingleClutterDetectionIsNeverReported) {
  // Was "TentativeFalseStartIsReplaced": one clutter detection no longer owns the tracker, it
  // becomes a tentative track of its own that dies after three misses while the target confirms.
  et::RingTracker tracker;
  tracker.update(0.0, std::optional<Vector3d>(Vector3d(10, 0, 1)));
  for (int k = 1; k <= 3; ++k) tracker.update(t_of(k), std::optional<Vector3d>(Vector3d(0, 0, 1)));
  EXPECT_TRUE(tracker.estimate().tracked);
  EXPECT_LT((tracker.estimate().p_world - Vector3d(0, 0, 1)).norm(), 1e-9);
  EXPECT_EQ(tracker.tracks().size(), 1u);  // the clutter track was deleted (score < delete_score)
}

TEST(RingTracker, BadInput) {
  et::RingTracker tracker;
  tracker.update(1.0, std::optional<Vector3d>(Vector3d(0, 0, 1)));
  try {
    tracker.update(0.5, std::optional<Vector3d>());
    ADD_FAILURE() << "a decreasing stamp was accepted";
  } catch (const earol::Error& e) {
    EXPECT_NE(std::string(e.what()).find("must not decrease"), std::string::npos) << e.what();
  }
  EXPECT_THROW(tracker.update(std::nan(""), std::optional<Vector3d>()), earol::Error);
  // Non-finite detections are ignored and counted, the finite ones of the frame still used.
  const et::TrackerUpdate u = tracker.update(
      2.0, frame({Vector3d(std::nan(""), 0, 0), Vector3d(0, 0, INFINITY), Vector3d(40, 40, 1)}));
  EXPECT_EQ(u.non_finite_detections, 2);
  EXPECT_EQ(u.births, 1);
  for (const et::Track& t : tracker.tracks()) EXPECT_TRUE(t.x.allFinite());
  EXPECT_THROW(tracker.update(2.1, frame({}), 1.5), earol::Error);
  et::FrameContext bad_p;
  bad_p.p_detect = [](const Vector3d&) { return -0.1; };
  EXPECT_THROW(tracker.update(2.2, frame({}), bad_p), earol::Error);
  et::FrameContext bad_flags;
  bad_flags.on_mapped_surface = {true, false};
  EXPECT_THROW(tracker.update(2.3, frame({Vector3d(4, 4, 1)}), bad_flags), earol::Error);
  const auto bad_config = [](auto edit) {
    et::RingTrackerConfig c;
    edit(c);
    return c;
  };
  EXPECT_THROW(et::RingTracker{bad_config([](auto& c) { c.gate_chi2 = -1.0; })}, earol::Error);
  EXPECT_THROW(et::RingTracker{bad_config([](auto& c) { c.confirm_hits = 6; })}, earol::Error);
  EXPECT_THROW(et::RingTracker{bad_config([](auto& c) { c.p_detect = 1.0; })}, earol::Error);
  EXPECT_THROW(et::RingTracker{bad_config([](auto& c) { c.score_forgetting = 0.0; })},
               earol::Error);
  EXPECT_THROW(et::RingTracker{bad_config([](auto& c) { c.delete_score = 1.0; })}, earol::Error);
  EXPECT_THROW(et::RingTracker{bad_config([](auto& c) { c.max_coast_s = 0.5; })}, earol::Error);
  EXPECT_THROW(et::RingTracker{bad_config([](auto& c) { c.max_tracks = 0; })}, earol::Error);
}

// --- 1. A sporadic static phantom never confirms; the moving target does within 3–5 frames.

TEST(RingTracker, SporadicStaticPhantomNeverConfirms) {
  const Vector3d phantom(4.0, 3.0, 1.0);
  const Vector3d p0(0.0, 0.0, 1.0), v(0.9, 0.0, 0.0);
  for (const bool with_target : {false, true}) {
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.03);
    std::bernoulli_distribution target_seen(0.9);
    std::uniform_int_distribution<int> phantom_period(3, 4);
    et::RingTracker tracker;
    int next_phantom = 0, phantom_frames = 0, phantom_tentatives = 0, confirmed_frame = -1;
    for (int k = 0; k < 100; ++k) {
      std::vector<Vector3d> dets;
      if (k == next_phantom) {
        dets.push_back(phantom + Vector3d(noise(rng), noise(rng), noise(rng)));
        next_phantom += phantom_period(rng);
        ++phantom_frames;
      }
      const Vector3d target = p0 + v * t_of(k);
      if (with_target && target_seen(rng))
        dets.push_back(target + Vector3d(noise(rng), noise(rng), noise(rng)));
      tracker.update(t_of(k), frame(dets));
      const et::Track* at_phantom = track_near(tracker, phantom, 1.0);
      if (at_phantom != nullptr) {
        ++phantom_tentatives;
        ASSERT_FALSE(at_phantom->confirmed) << "phantom confirmed at frame " << k;
      }
      if (with_target && confirmed_frame < 0 && tracker.has_track()) {
        confirmed_frame = k;
        EXPECT_LT((tracker.estimate().p_world - target).norm(), 0.1);
      }
      if (!with_target) {
        ASSERT_FALSE(tracker.has_track()) << k;
      }
    }
    EXPECT_GE(phantom_frames, 25);
    EXPECT_GT(phantom_tentatives, 25);  // the phantom did start tracks: the test exercised M-of-N
    if (with_target) {
      EXPECT_GE(confirmed_frame, 2);  // three detections needed
      EXPECT_LE(confirmed_frame, 4);  // within 5 frames at P_D = 0.9
      EXPECT_TRUE(tracker.has_track());
      EXPECT_LT((tracker.estimate().p_world - (p0 + v * t_of(99))).norm(), 0.1);
    }
  }
}

// --- 2. Recovery from a wrong lock.

TEST(RingTracker, RecoversFromAWrongLock) {
  et::RingTrackerConfig cfg;
  et::RingTracker tracker(cfg);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.03);
  std::bernoulli_distribution target_seen(0.9);
  const Vector3d phantom(5.0, 5.0, 1.0);
  // 1 s of a consistently detected phantom: it is confirmed and reported.
  int k = 0;
  for (; k < 10; ++k)
    tracker.update(t_of(k), frame({phantom + Vector3d(noise(rng), noise(rng), noise(rng))}));
  ASSERT_TRUE(tracker.has_track());
  ASSERT_LT((tracker.estimate().p_world - phantom).norm(), 0.1);
  const int phantom_id = tracker.reported_id();
  // Then it disappears and the true target, 15 m away, appears.
  const double t_appear = t_of(k);
  const Vector3d p0(-10.0, 0.0, 1.0), v(0.8, 0.3, 0.0);
  double t_switch = -1.0, t_phantom_gone = -1.0, last_phantom_confidence = 2.0;
  for (; k < 40; ++k) {
    const double t = t_of(k);
    const Vector3d target = p0 + v * (t - t_appear);
    std::vector<Vector3d> dets;
    if (target_seen(rng)) dets.push_back(target + Vector3d(noise(rng), noise(rng), noise(rng)));
    tracker.update(t, frame(dets));
    if (tracker.reported_id() == phantom_id) {
      EXPECT_LT(tracker.estimate().confidence, last_phantom_confidence) << t;
      last_phantom_confidence = tracker.estimate().confidence;
    }
    if (t_switch < 0.0 && tracker.has_track() && (tracker.estimate().p_world - target).norm() < 0.2)
      t_switch = t;
    if (t_phantom_gone < 0.0 && find_track(tracker, phantom_id) == nullptr) t_phantom_gone = t;
  }
  ASSERT_GE(t_switch, 0.0);
  EXPECT_LE(t_switch - t_appear, 1.0 + 1e-6);
  ASSERT_GE(t_phantom_gone, 0.0);
  // Last phantom detection at t_appear − 0.1: it expires at most lost_after_s + one frame later.
  EXPECT_LE(t_phantom_gone - (t_appear - 0.1), cfg.lost_after_s + 0.1 + 1e-6);
  EXPECT_LT((tracker.estimate().p_world - (p0 + v * (t_of(39) - t_appear))).norm(), 0.1);
}

// --- 3. Replacement with hysteresis, and no flip-flopping.

namespace {
struct ReplacementRun {
  int switch_frame = -1;
  int replacements = 0;
  std::vector<double> lead;  ///< L_A − L_B per frame of phase 2 (NaN while A is tentative)
};

/// B alone for 2 s (confirmed, reported); then A detected every frame and B every other frame.
ReplacementRun run_replacement(double margin) {
  et::RingTrackerConfig cfg;
  cfg.replace_margin = margin;
  et::RingTracker tracker(cfg);
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 0.03);
  const auto n = [&] { return Vector3d(noise(rng), noise(rng), noise(rng)); };
  const Vector3d b0(0, 0, 1), vb(0.0, 0.8, 0.0), a0(6, 0, 1), va(-0.5, 0.6, 0.0);
  ReplacementRun run;
  int id_b = -1;
  for (int k = 0; k < 100; ++k) {
    const double t = t_of(k);
    std::vector<Vector3d> dets;
    if (k < 20 || k % 2 == 0) dets.push_back(b0 + vb * t + n());
    if (k >= 20) dets.push_back(a0 + va * (t - 2.0) + n());
    const et::TrackerUpdate u = tracker.update(t, frame(dets));
    if (k == 19) id_b = tracker.reported_id();
    if (k < 20) continue;
    run.replacements += u.replacements;
    const et::Track* a = track_near(tracker, a0 + va * (t - 2.0), 0.2);
    const et::Track* b = find_track(tracker, id_b);
    run.lead.push_back(a && b && a->confirmed ? a->score - b->score : std::nan(""));
    if (run.switch_frame < 0 && a && tracker.reported_id() == a->id) run.switch_frame = k - 20;
    if (run.switch_frame >= 0) {
      EXPECT_EQ(tracker.reported_id(), a ? a->id : -2) << "switched back at " << k;
    }
  }
  return run;
}
}  // namespace

TEST(RingTracker, StrongerTrackReplacesAfterTheHysteresisNotBefore) {
  const double margin = 20.0;
  const ReplacementRun with = run_replacement(margin);
  const ReplacementRun without = run_replacement(0.0);
  ASSERT_GE(with.switch_frame, 0) << "the better-detected track never took over";
  ASSERT_GE(without.switch_frame, 0);
  EXPECT_EQ(with.replacements, 1);
  // Exactly when the lead first exceeds the margin.
  EXPECT_GT(with.lead[static_cast<std::size_t>(with.switch_frame)], margin);
  for (int i = 0; i < with.switch_frame; ++i) {
    const double lead = with.lead[static_cast<std::size_t>(i)];
    if (!std::isnan(lead)) {
      EXPECT_LE(lead, margin) << i;
    }
  }
  // The hysteresis delayed it: without a margin the switch came at the first positive lead.
  EXPECT_LT(without.switch_frame, with.switch_frame);
  EXPECT_EQ(without.replacements, 1);
  EXPECT_GT(without.lead[static_cast<std::size_t>(without.switch_frame)], 0.0);
  for (int i = 0; i < without.switch_frame; ++i) {
    const double lead = without.lead[static_cast<std::size_t>(i)];
    if (!std::isnan(lead)) {
      EXPECT_LE(lead, 0.0) << i;
    }
  }
}

TEST(RingTracker, NoFlipFloppingOnAlternatingEvidence) {
  const auto run = [](double margin) {
    et::RingTrackerConfig cfg;
    cfg.replace_margin = margin;
    et::RingTracker tracker(cfg);
    std::mt19937 rng(23);
    std::normal_distribution<double> noise(0.0, 0.03);
    const auto n = [&] { return Vector3d(noise(rng), noise(rng), noise(rng)); };
    const Vector3d a0(0, 0, 1), va(0.8, 0, 0), b0(0, 5, 1), vb(0, -0.2, 0.0);
    int replacements = 0, reported_frames = 0;
    for (int k = 0; k < 120; ++k) {
      const double t = t_of(k);
      std::vector<Vector3d> dets;
      // Both for 1 s, then A on even frames and B on odd frames: equal evidence, out of phase.
      if (k < 10 || k % 2 == 0) dets.push_back(a0 + va * t + n());
      if (k < 10 || k % 2 == 1) dets.push_back(b0 + vb * t + n());
      const et::TrackerUpdate u = tracker.update(t, frame(dets));
      if (k >= 10) {
        replacements += u.replacements;
        reported_frames += tracker.has_track();
        EXPECT_EQ(u.tracks_confirmed, 2) << k;
      }
    }
    EXPECT_EQ(reported_frames, 110);
    return replacements;
  };
  EXPECT_EQ(run(et::RingTrackerConfig().replace_margin), 0);
  EXPECT_GT(run(0.0), 20);  // without hysteresis the same stream flip-flops: the test can fail
}

// --- 4. Coasting: tracked until lost_after_s, confidence falling every frame.

TEST(RingTracker, CoastingExpiresWithFallingConfidence) {
  et::RingTrackerConfig cfg;
  et::RingTracker tracker(cfg);
  const Vector3d p0(1, 1, 1), v(0.9, 0.0, 0.0);
  int k = 0;
  for (; k < 10; ++k) tracker.update(t_of(k), std::optional<Vector3d>(p0 + v * t_of(k)));
  ASSERT_TRUE(tracker.has_track());
  const double t_last = t_of(k - 1);
  double confidence = tracker.estimate().confidence;
  EXPECT_GT(confidence, 0.5);
  int coasting = 0;
  for (; k < 40; ++k) {
    const double t = t_of(k);
    const et::TrackerUpdate u = tracker.update(t, frame({}));
    if (t - t_last <= cfg.lost_after_s + 1e-9) {
      ++coasting;
      EXPECT_EQ(u.status, et::TrackerUpdate::Status::kCoasting) << t;
      EXPECT_TRUE(tracker.estimate().tracked) << t;
      EXPECT_LT(tracker.estimate().confidence, confidence) << t;
      EXPECT_GT(tracker.estimate().confidence, 0.0) << t;
      confidence = tracker.estimate().confidence;
      // Coasting follows the constant-velocity prediction.
      EXPECT_LT((tracker.estimate().p_world - (p0 + v * t)).norm(), 0.05) << t;
    } else {
      EXPECT_EQ(u.status, t - t_last < cfg.lost_after_s + 0.15
                              ? et::TrackerUpdate::Status::kLost
                              : et::TrackerUpdate::Status::kNoTrack)
          << t;
      EXPECT_FALSE(tracker.estimate().tracked) << t;
      EXPECT_EQ(tracker.estimate().confidence, 0.0) << t;
      EXPECT_EQ(u.tracks_alive, 0) << t;
    }
  }
  EXPECT_EQ(coasting, 10);
}

// --- 5. p_detect = 0 (out of view) neither rewards nor penalises.

TEST(RingTracker, OutOfViewKeepsTheScore) {
  et::RingTrackerConfig cfg;
  et::RingTracker tracker(cfg);
  const Vector3d p(2, 0, 1);
  int k = 0;
  for (; k < 6; ++k) tracker.update(t_of(k), std::optional<Vector3d>(p));
  ASSERT_TRUE(tracker.has_track());
  const et::Track before = tracker.tracks().front();
  const double confidence = tracker.estimate().confidence;
  // 1.5 s out of view: longer than lost_after_s, shorter than max_coast_s.
  for (int i = 0; i < 15; ++i, ++k) {
    const et::TrackerUpdate u = tracker.update(t_of(k), frame({}), 0.0);
    EXPECT_EQ(u.status, et::TrackerUpdate::Status::kCoasting);
  }
  ASSERT_TRUE(tracker.has_track());
  const et::Track& after = tracker.tracks().front();
  EXPECT_EQ(after.score, before.score);
  EXPECT_EQ(after.hit_history, before.hit_history);
  EXPECT_EQ(after.in_view_miss_s, before.in_view_miss_s);
  EXPECT_EQ(tracker.estimate().confidence, confidence);
  // The same frames in view cost score.
  et::RingTracker in_view(cfg);
  for (int j = 0; j < 6; ++j) in_view.update(t_of(j), std::optional<Vector3d>(p));
  in_view.update(t_of(6), frame({}));
  EXPECT_LT(in_view.tracks().front().score, before.score - 1.0);
  // Out of view beyond max_coast_s since the last detection, the track is dropped all the same.
  for (; k < 60 && tracker.has_track(); ++k) tracker.update(t_of(k), frame({}), 0.0);
  EXPECT_NEAR(t_of(k - 1) - t_of(5), cfg.max_coast_s + 0.1, 1e-6);
}

TEST(RingTracker, PerTrackDetectionProbability) {
  // Two confirmed tracks; the sensor's view covers x > 0 only.
  et::RingTracker tracker;
  const Vector3d seen(3, 0, 1), hidden(-3, 0, 1);
  int k = 0;
  for (; k < 5; ++k) tracker.update(t_of(k), frame({seen, hidden}));
  ASSERT_EQ(tracker.tracks().size(), 2u);
  const double score_seen = track_near(tracker, seen, 0.1)->score;
  const double score_hidden = track_near(tracker, hidden, 0.1)->score;
  et::FrameContext view;
  view.p_detect = [](const Vector3d& p_world) { return p_world.x() > 0.0 ? 0.9 : 0.0; };
  for (int i = 0; i < 3; ++i, ++k) tracker.update(t_of(k), frame({}), view);
  EXPECT_EQ(track_near(tracker, hidden, 0.1)->score, score_hidden);
  EXPECT_LT(track_near(tracker, seen, 0.1)->score, score_seen - 3.0);
  // A tentative track keeps its M-of-N window while out of view: 2 hits, 5 hidden frames, 1 hit.
  et::RingTracker fresh;
  const Vector3d q(-2, 2, 1);
  fresh.update(0.0, std::optional<Vector3d>(q));
  fresh.update(0.1, std::optional<Vector3d>(q));
  for (int i = 2; i < 7; ++i) fresh.update(t_of(i), frame({}), view);
  EXPECT_FALSE(fresh.has_track());
  fresh.update(t_of(7), frame({q}), view);  // seen although "out of view": scored with nominal P_D
  EXPECT_TRUE(fresh.has_track());
}

// --- 6. The Kalman filter against the batch solution of the same model.

TEST(RingTracker, NoiseFreeConstantVelocityMatchesBatchLeastSquares) {
  // With (almost) no process noise the filter's posterior at t_N is the minimiser of
  //   Σ_k (z_k − p0 − v t_k)² / σm² + v² / σv²
  // (birth = the first measurement with σm, prior v ~ N(0, σv²)), per axis; its covariance in
  // (p_N, v) is J A⁻¹ Jᵀ with A the normal matrix and J = [1 t_N; 0 1].
  et::RingTrackerConfig cfg;
  cfg.accel_noise_psd = 1e-12;
  cfg.vertical_accel_noise_psd = 1e-12;
  cfg.initial_vertical_velocity_sigma_mps = 0.5;  // a prior wide enough for v_z = 0.1
  et::RingTracker tracker(cfg);
  const Vector3d p0(1.0, -2.0, 1.2), v(0.8, -0.5, 0.1);
  const int frames = 25;
  for (int k = 0; k < frames; ++k)
    tracker.update(t_of(k), std::optional<Vector3d>(p0 + v * t_of(k)));
  ASSERT_TRUE(tracker.has_track());
  const earol::TargetEstimate& e = tracker.estimate();
  const double sm2 = std::pow(cfg.measurement_sigma_m, 2);
  const double tN = t_of(frames - 1);
  for (int axis = 0; axis < 3; ++axis) {
    const double sv2 = std::pow(
        axis == 2 ? cfg.initial_vertical_velocity_sigma_mps : cfg.initial_velocity_sigma_mps, 2);
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (int k = 0; k < frames; ++k) {
      const Eigen::Vector2d h(1.0, t_of(k));
      const double z = p0(axis) + v(axis) * t_of(k);
      A += h * h.transpose() / sm2;
      b += h * z / sm2;
    }
    A(1, 1) += 1.0 / sv2;
    const Eigen::Vector2d sol = A.ldlt().solve(b);
    Eigen::Matrix2d J;
    J << 1.0, tN, 0.0, 1.0;
    const Eigen::Matrix2d cov = J * A.inverse() * J.transpose();
    EXPECT_NEAR(e.p_world(axis), sol(0) + sol(1) * tN, 1e-7) << axis;
    EXPECT_NEAR(e.v_world(axis), sol(1), 1e-6) << axis;
    EXPECT_NEAR(e.covariance(axis, axis), cov(0, 0), 1e-8) << axis;
    EXPECT_NEAR(e.covariance(axis + 3, axis + 3), cov(1, 1), 1e-7) << axis;
    EXPECT_NEAR(e.covariance(axis, axis + 3), cov(0, 1), 1e-8) << axis;
    // And both are close to the truth (the v prior biases them by a little).
    EXPECT_NEAR(e.v_world(axis), v(axis), 5e-3) << axis;
    EXPECT_NEAR(e.p_world(axis), p0(axis) + v(axis) * tN, 1e-3) << axis;
  }
}

TEST(RingTracker, HeightNoiseIsNotReadAsVerticalMotion) {
  // A ground vehicle at 1 m/s with its ring at 1.3 m, detections with 5 cm height noise
  // (fits of a sparse ring): the default vertical model keeps v_z near zero (worst 0.11 m/s,
  // height within 6.5 cm), where the horizontal one (q = 1) followed the noise (0.8 m/s, 10 cm).
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);
  const auto run = [&](double q_z, double sv_z) {
    et::RingTrackerConfig cfg;
    cfg.vertical_accel_noise_psd = q_z;
    cfg.initial_vertical_velocity_sigma_mps = sv_z;
    et::RingTracker tracker(cfg);
    rng.seed(7);
    double worst_z = 0.0, worst_vz = 0.0;
    for (int k = 0; k < 100; ++k) {
      const Vector3d z(1.0 * t_of(k), 0.5, 1.3 + noise(rng));
      tracker.update(t_of(k), frame({z}));
      if (!tracker.has_track() || k < 10) continue;
      worst_z = std::max(worst_z, std::abs(tracker.estimate().p_world.z() - 1.3));
      worst_vz = std::max(worst_vz, std::abs(tracker.estimate().v_world.z()));
    }
    EXPECT_TRUE(tracker.has_track());
    return std::make_pair(worst_z, worst_vz);
  };
  const et::RingTrackerConfig defaults;
  const auto [z_def, vz_def] = run(defaults.vertical_accel_noise_psd,
                                   defaults.initial_vertical_velocity_sigma_mps);
  const auto [z_iso, vz_iso] = run(defaults.accel_noise_psd, defaults.initial_velocity_sigma_mps);
  EXPECT_LT(z_def, 0.08);
  EXPECT_LT(vz_def, 0.15);
  EXPECT_GT(vz_iso, 4.0 * vz_def);
  EXPECT_GT(z_iso, 1.3 * z_def);
}

// --- Static-clutter prior, bounded track set.

TEST(RingTracker, TrackSeenOnlyOnMappedSurfacesIsNotConfirmed) {
  const Vector3d wall_spot(4, -2, 1);
  et::FrameContext flagged;
  flagged.on_mapped_surface = {true};
  et::RingTracker tracker;
  for (int k = 0; k < 30; ++k) {
    tracker.update(t_of(k), frame({wall_spot}), flagged);
    ASSERT_FALSE(tracker.has_track()) << k;
  }
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks().front().detections, 30);
  // One detection off the map (the target parked there, seen from another side) confirms it.
  tracker.update(t_of(30), frame({wall_spot}));
  EXPECT_TRUE(tracker.has_track());
  // Flagged detections score lower by ln(mapped_clutter_factor).
  et::RingTracker plain, mapped;
  for (int k = 0; k < 2; ++k) {
    plain.update(t_of(k), frame({wall_spot}));
    mapped.update(t_of(k), frame({wall_spot}), flagged);
  }
  EXPECT_NEAR(plain.tracks().front().score - mapped.tracks().front().score,
              std::log(et::RingTrackerConfig().mapped_clutter_factor), 1e-9);
  EXPECT_TRUE(plain.tracks().front().confirmed == false);
}

TEST(RingTracker, TrackSetStaysBounded) {
  et::RingTrackerConfig cfg;
  et::RingTracker tracker(cfg);
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> uni(-20.0, 20.0);
  const Vector3d p0(0, 0, 1), v(0.9, 0.2, 0);
  int births = 0, deletions = 0;
  for (int k = 0; k < 50; ++k) {
    std::vector<Vector3d> dets;
    // Six clutter rings a frame and the target somewhere among them (the detector's order).
    for (int i = 0; i < 6; ++i) dets.push_back(Vector3d(uni(rng), uni(rng), 1.0));
    dets.insert(dets.begin() + k % 7, p0 + v * t_of(k));
    const et::TrackerUpdate u = tracker.update(t_of(k), frame(dets));
    ASSERT_LE(u.tracks_alive, cfg.max_tracks) << k;
    EXPECT_EQ(u.tracks_alive, static_cast<int>(tracker.tracks().size()));
    births += u.births;
    deletions += u.deletions;
  }
  EXPECT_GT(births, 100);
  EXPECT_EQ(births - deletions, static_cast<int>(tracker.tracks().size()));
  // Among the uniform clutter the one consistent target is confirmed and reported.
  ASSERT_TRUE(tracker.has_track());
  EXPECT_LT((tracker.estimate().p_world - (p0 + v * t_of(49))).norm(), 0.05);
}

// The detector's priors (track-before-detect): none from tentative tracks (clutter must not
// lower its own bar), one per confirmed track at its prediction, with the χ² gate of the
// predicted innovation covariance (computed here from the track's own P, the closed form),
// widening while the track coasts, and the track's speed.
TEST(RingTracker, DetectionPriorsComeFromConfirmedTracksOnly) {
  et::RingTrackerConfig cfg;
  cfg.prior_max_radius_m = 5.0;  // unclamped above, to compare with the closed form
  et::RingTracker tracker(cfg);
  const Vector3d p0(2.0, -1.0, 1.3), v(0.8, 0.0, 0.0);
  EXPECT_TRUE(tracker.detection_priors(0.0).empty());
  tracker.update(t_of(0), std::optional<Vector3d>(p0));
  tracker.update(t_of(1), std::optional<Vector3d>(p0 + v * t_of(1)));
  EXPECT_TRUE(tracker.detection_priors(t_of(2)).empty()) << "a tentative track gave a prior";
  for (int k = 2; k <= 15; ++k) tracker.update(t_of(k), std::optional<Vector3d>(p0 + v * t_of(k)));
  ASSERT_TRUE(tracker.has_track());
  const std::vector<et::DetectionPrior> priors = tracker.detection_priors(t_of(16));
  ASSERT_EQ(priors.size(), 1u);
  EXPECT_LT((priors[0].center_world - (p0 + v * t_of(16))).norm(), 0.03);
  EXPECT_NEAR(priors[0].speed_mps, v.norm(), 0.05);
  // Closed form: F P Fᵀ + Q at dt = 0.1 s, plus R, largest eigenvalue, at the χ² gate.
  const et::Track& t = tracker.tracks().front();
  const double dt = 0.1, q = cfg.accel_noise_psd;
  Eigen::Matrix<double, 6, 6> F = Eigen::Matrix<double, 6, 6>::Identity(), Q = Eigen::Matrix<double, 6, 6>::Zero();
  F.block<3, 3>(0, 3) = dt * Eigen::Matrix3d::Identity();
  const Vector3d qd(q, q, cfg.vertical_accel_noise_psd);
  Q.block<3, 3>(0, 0) = (qd * dt * dt * dt / 3.0).asDiagonal();
  Q.block<3, 3>(0, 3) = (qd * dt * dt / 2.0).asDiagonal();
  Q.block<3, 3>(3, 0) = Q.block<3, 3>(0, 3);
  Q.block<3, 3>(3, 3) = (qd * dt).asDiagonal();
  const Eigen::Matrix3d S = (F * t.P * F.transpose() + Q).topLeftCorner<3, 3>() +
                            cfg.measurement_sigma_m * cfg.measurement_sigma_m * Eigen::Matrix3d::Identity();
  const double expected = std::max(cfg.prior_min_radius_m,
                                   std::sqrt(cfg.gate_chi2 * Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvalues()(2)));
  EXPECT_NEAR(priors[0].radius_m, expected, 1e-9);
  // Coasting 0.8 s: the gate widens and stays within the configured band.
  const std::vector<et::DetectionPrior> later = tracker.detection_priors(t_of(23));
  ASSERT_EQ(later.size(), 1u);
  EXPECT_GT(later[0].radius_m, priors[0].radius_m);
  et::RingTrackerConfig clamped;
  clamped.prior_max_radius_m = 0.3;
  et::RingTracker small(clamped);
  for (int k = 0; k <= 5; ++k) small.update(t_of(k), std::optional<Vector3d>(p0 + v * t_of(k)));
  ASSERT_EQ(small.detection_priors(t_of(30)).size(), 1u);
  EXPECT_DOUBLE_EQ(small.detection_priors(t_of(30))[0].radius_m, 0.3);
  et::RingTrackerConfig bad;
  bad.prior_min_radius_m = 1.0;
  bad.prior_max_radius_m = 0.5;
  EXPECT_THROW(bad.validate(), earol::Error);
}
