#pragma once
/// \file
/// Baseline: geometric tracking on SE(3) (T. Lee, M. Leok, N. H. McClamroch, "Geometric
/// tracking control of a quadrotor UAV on SE(3)", CDC 2010), with the attitude loop closed
/// to body rates instead of torques, as a PX4-class flight controller expects:
///   a_cmd = −k_p e_p − k_v e_v + a_ref − g − d,       (Lee Eq. 12, plus the disturbance)
///   T = m (a_cmd · R e_z) / (1 + η),                   (thrust projected on the body axis)
///   R_d from b_3d = a_cmd/‖a_cmd‖ and ψ,               (Lee Eq. 15)
///   e_R = ½ (R_dᵀR − RᵀR_d)^∨,                        (Lee Eq. 10)
///   ω_cmd = Rᵀ R_d ω_d − k_R e_R,
/// with ω_d the flatness feed-forward. It shares the disturbance estimator with the NMPC.

#include "earol/core/platform.hpp"
#include "earol/nmpc/controller.hpp"

namespace earol::nmpc {

class GeometricController final : public Controller {
 public:
  GeometricController(const Config& config, const PlatformParams& platform);

  SolveResult compute(const OdometryState& state, const ReferenceHorizon& reference) override;
  void reset() override { estimator_.reset(); }
  const char* name() const override { return "geometric"; }
  const DisturbanceEstimator& estimator() const override { return estimator_; }

 private:
  Config config_;
  PlatformParams platform_;
  DisturbanceEstimator estimator_;
};

}  // namespace earol::nmpc
