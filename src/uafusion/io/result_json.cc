#include "uafusion/io/result_json.h"

#include <cmath>

namespace uafusion {

nlohmann::json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

namespace {

template <typename M>
nlohmann::json Rows(const M& m) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(JsonNumber(m(i, j)));
    a.push_back(row);
  }
  return a;
}

}  // namespace

nlohmann::json PoseVectorToJson(const PoseVector& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(JsonNumber(v[i]));
  return a;
}

nlohmann::json GeometricResultToJson(const GeometricPoseResult& r) {
  nlohmann::json j;
  j["status"] = ToString(r.status);
  if (!r.ok()) j["message"] = r.message;
  j["matches"] = r.num_matches;
  j["ransac_inliers"] = r.num_ransac_inliers;
  j["inliers"] = r.num_inliers;
  const double total = r.timings.ransac_ms + r.timings.refine_ms + r.timings.uncertainty_ms;
  j["time_ms"] = total;
  j["timings_ms"] = {{"ransac", r.timings.ransac_ms},
                     {"refine", r.timings.refine_ms},
                     {"uncertainty", r.timings.uncertainty_ms}};
  if (!r.ok()) return j;
  const EulerAngles e{r.theta[kYaw], r.theta[kPitch], r.theta[kRoll]};
  j["R"] = Rows(r.pose.R);
  j["t"] = {r.pose.t.x(), r.pose.t.y(), r.pose.t.z()};
  j["theta_g"] = PoseVectorToJson(r.theta);
  j["theta_names"] = {"alpha", "beta", "yaw", "pitch", "roll"};
  j["euler_deg"] = {
      {"yaw", e.yaw * 180 / M_PI}, {"pitch", e.pitch * 180 / M_PI}, {"roll", e.roll * 180 / M_PI}};
  const auto& u = r.uncertainty;
  j["lambda_g"] = PoseVectorToJson(u.inverse_variances);
  // The covariance of an unobservable direction is infinite: left out rather than made up.
  j["covariance_g"] = u.rank_deficient ? nlohmann::json() : Rows(u.covariance);
  j["uncertainty"] = {{"valid", u.valid},
                      {"rank_deficient", u.rank_deficient},
                      {"ill_conditioned", u.ill_conditioned},
                      {"points_ill_conditioned", u.points_ill_conditioned},
                      {"full_condition_estimate", JsonNumber(u.full_condition_estimate)},
                      {"condition_number", JsonNumber(u.condition_number)},
                      {"residual_variance_px2", JsonNumber(u.residual_variance)},
                      {"dof", u.dof}};
  j["configuration"] = ToString(r.configuration);
  j["h_ratio"] = JsonNumber(r.h_ratio);
  j["median_parallax_deg"] = JsonNumber(r.median_parallax_deg);
  j["inlier_sigma_px"] = JsonNumber(r.inlier_sigma_px);
  j["reselect_rounds"] = r.reselect_rounds;
  j["planar_alternative_taken"] = r.planar_alternative_taken;
  const auto& b = r.ba_report;
  j["ba"] = {{"converged", b.converged},
             {"termination", b.termination},
             {"iterations", b.iterations},
             {"initial_cost", JsonNumber(b.initial_cost)},
             {"final_cost", JsonNumber(b.final_cost)},
             {"initial_rms_px", JsonNumber(b.initial_rms_px)},
             {"final_rms_px", JsonNumber(b.final_rms_px)}};
  return j;
}

nlohmann::json ErrorSummaryToJson(const ErrorSummary& s) {
  return {{"pairs", s.pairs},
          {"failures", s.failures},
          {"rot_err_mean", JsonNumber(s.rot_err_mean)},
          {"rot_err_median", JsonNumber(s.rot_err_median)},
          {"trans_err_mean", JsonNumber(s.trans_err_mean)},
          {"trans_err_median", JsonNumber(s.trans_err_median)},
          {"auc5", JsonNumber(s.auc5)},
          {"auc10", JsonNumber(s.auc10)},
          {"auc20", JsonNumber(s.auc20)}};
}

}  // namespace uafusion
