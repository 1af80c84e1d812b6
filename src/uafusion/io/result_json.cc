#include "uafusion/io/result_json.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>

namespace uafusion {

nlohmann::json JsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

nlohmann::json PoseVectorToJson(const PoseVector& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(JsonNumber(v[i]));
  return a;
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

nlohmann::json Translation(const RelativePose& pose) {
  return {pose.t.x(), pose.t.y(), pose.t.z()};
}

// timings_ms and time_ms from the one list of stages, so that time_ms is always their sum.
void SetTimings(nlohmann::json& j, std::initializer_list<std::pair<const char*, double>> stages) {
  double total = 0.0;
  j["timings_ms"] = nlohmann::json::object();
  for (const auto& [name, ms] : stages) {
    j["timings_ms"][name] = ms;
    total += ms;
  }
  j["time_ms"] = total;
}

nlohmann::json EulerDegrees(const PoseVector& theta) {
  nlohmann::json j;
  for (const int p : {kYaw, kPitch, kRoll}) j[kPoseParamNames[p]] = theta[p] * 180 / M_PI;
  return j;
}

nlohmann::json UncertaintyToJson(const PoseUncertainty& u) {
  return {{"valid", u.valid},
          {"rank_deficient", u.rank_deficient},
          {"ill_conditioned", u.ill_conditioned},
          {"points_ill_conditioned", u.points_ill_conditioned},
          {"full_condition_estimate", JsonNumber(u.full_condition_estimate)},
          {"condition_number", JsonNumber(u.condition_number)},
          {"residual_variance_px2", JsonNumber(u.residual_variance)},
          {"dof", u.dof}};
}

nlohmann::json BundleAdjustmentToJson(const TwoViewBAReport& b) {
  return {{"solver", b.solver},
          {"converged", b.converged},
          {"termination", b.termination},
          {"iterations", b.iterations},
          {"initial_cost", JsonNumber(b.initial_cost)},
          {"final_cost", JsonNumber(b.final_cost)},
          {"initial_rms_px", JsonNumber(b.initial_rms_px)},
          {"final_rms_px", JsonNumber(b.final_rms_px)}};
}

// The plane model's minima where more than one is likely (the planar twin), the reported pose
// first: each pose, its own sigma, its share of the plane's likelihood (what the sigma spans) and
// its share once the points off the plane weigh in too (what chose the reported one).
nlohmann::json MinimaToJson(const std::vector<WeightedMinimum>& minima) {
  nlohmann::json out = nlohmann::json::array();
  for (const WeightedMinimum& m : minima) {
    const RelativePose pose = PoseFromTheta(m.theta);
    out.push_back({{"R", Rows(pose.R)},
                   {"t", Translation(pose)},
                   {"theta_g", PoseVectorToJson(m.theta)},
                   {"sigma", PoseVectorToJson(m.covariance.diagonal().cwiseSqrt())},
                   {"weight", JsonNumber(m.weight)},
                   {"selection_weight", JsonNumber(m.selection_weight)}});
  }
  return out;
}

// The geometric sigma correction in use (its file, or the source of one made in code; with the
// plane model its factors are ones); null for the first-order sigma.
nlohmann::json SigmaCorrectionName(const GeometricPoseResult& r) {
  return r.sigma_correction.empty() ? nlohmann::json() : nlohmann::json(r.sigma_correction);
}

// The pose, its uncertainty and the reports of a geometric result that succeeded.
void AddGeometricPose(const GeometricPoseResult& r, nlohmann::json& j) {
  j["R"] = Rows(r.pose.R);
  j["t"] = Translation(r.pose);
  j["theta_g"] = PoseVectorToJson(r.theta);
  j["theta_names"] = kPoseParamNames;
  j["euler_deg"] = EulerDegrees(r.theta);
  const PoseUncertainty& u = r.uncertainty;
  j["lambda_g"] = PoseVectorToJson(u.inverse_variances);
  // The sigma correction's factor on each first-order sigma (ones without one): lambda_g and the
  // covariance above include it.
  j["sigma_scale"] = PoseVectorToJson(r.sigma_scale);
  j["sigma_correction"] = SigmaCorrectionName(r);
  // The covariance of an unobservable direction is infinite: left out rather than made up.
  j["covariance_g"] = u.rank_deficient ? nlohmann::json() : Rows(u.covariance);
  j["uncertainty"] = UncertaintyToJson(u);
  j["configuration"] = ToString(r.configuration);
  j["h_ratio"] = JsonNumber(r.h_ratio);
  j["median_parallax_deg"] = JsonNumber(r.median_parallax_deg);
  j["parallax_snr"] = JsonNumber(r.parallax_snr);
  j["inlier_sigma_px"] = JsonNumber(r.inlier_sigma_px);
  j["reselect_rounds"] = r.reselect_rounds;
  j["planar_alternative_taken"] = r.planar_alternative_taken;
  // Which two-view model the pose, points and sigma are of: "plane" (2 degrees of freedom a
  // point, where GRIC preferred it) or "free_point" (the paper's BA); GRIC of both where compared.
  j["model"] = r.planar_model_taken ? "plane" : "free_point";
  if (r.gric_planar != 0.0) {
    j["gric"] = {{"free_point", JsonNumber(r.gric_general)}, {"plane", JsonNumber(r.gric_planar)}};
  }
  if (!r.minima.empty()) j["minima"] = MinimaToJson(r.minima);
  j["ba"] = BundleAdjustmentToJson(r.ba_report);
}

// The fusion is per parameter: the covariance is diagonal, 1 / lambda_f (0 where lambda_f is 0).
nlohmann::json FusedCovariance(const PoseVector& lambda_f) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < kNumPoseParams; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < kNumPoseParams; ++c)
      row.push_back(r == c && lambda_f[r] > 0 ? 1.0 / lambda_f[r] : 0.0);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

nlohmann::json RansacReportToJson(const EssentialRansacReport& r, int in_front) {
  nlohmann::json j = {{"method", ToString(r.method)},
                      {"threshold_px", JsonNumber(r.threshold_px)},
                      {"confidence", JsonNumber(r.confidence)},
                      {"inliers_in_front", in_front}};
  if (r.lo_ransac) {
    const LoRansacReport& lo = *r.lo_ransac;
    j["iterations"] = lo.iterations;
    j["models"] = lo.models;
    j["local_optimizations"] = lo.local_optimizations;
    j["inliers"] = lo.num_inliers;
    j["msac_cost_px2"] = JsonNumber(lo.cost);
    j["prosac"] = lo.prosac;
    j["ms"] = JsonNumber(lo.ms);
  }
  return j;
}

nlohmann::json GeometricRecordToJson(const ImagePairResult& solved) {
  const GeometricPoseResult& r = solved.geometric;
  nlohmann::json j;
  j["status"] = ToString(r.status);
  if (!r.ok()) j["message"] = r.message;
  j["matches"] = r.num_matches;
  j["ransac_inliers"] = r.num_ransac_inliers;
  j["inliers"] = r.num_inliers;
  // The final consensus' a-contrario significance (null where the pair failed before the test,
  // or where it is infinite: 5 matches or fewer, or no area to draw from).
  j["log10_nfa"] = JsonNumber(r.log10_nfa);
  j["ransac"] = RansacReportToJson(r.ransac_report, r.num_ransac_inliers);
  // Where the solver scaled its thresholds (imported matches in resized images).
  if (solved.threshold_scale != 1.0) j["threshold_scale"] = JsonNumber(solved.threshold_scale);
  SetTimings(j, {{"match", solved.match_ms},
                 {"ransac", r.timings.ransac_ms},
                 {"refine", r.timings.refine_ms},
                 {"uncertainty", r.timings.uncertainty_ms}});
  if (r.ok()) AddGeometricPose(r, j);
  return j;
}

nlohmann::json NetworkRecordToJson(const ImagePairResult& solved, const NetworkEstimate& e) {
  const GeometricPoseResult& g = solved.geometric;
  const bool ok = g.ok();
  nlohmann::json j;
  j["status"] = "success";
  j["geometric_status"] = ToString(g.status);
  j["inliers"] = g.num_inliers;
  j["matches"] = g.num_matches;
  j["theta_g"] = PoseVectorToJson(ok ? g.theta : PoseVector::Zero());
  j["lambda_g"] = PoseVectorToJson(ok ? e.lambda_g : PoseVector::Zero());
  j["theta_d"] = PoseVectorToJson(e.theta_d);
  j["lambda_d"] = PoseVectorToJson(e.lambda_d);
  j["theta_f"] = PoseVectorToJson(e.theta_f);
  j["lambda_f"] = PoseVectorToJson(e.lambda_f);
  j["weight_g"] = PoseVectorToJson(e.weight_g);
  const RelativePose fused = PoseFromTheta(e.theta_f);
  j["R"] = Rows(fused.R);
  j["t"] = Translation(fused);
  j["covariance_f"] = FusedCovariance(e.lambda_f);
  // Where the printed pose comes from, in one word: the network alone when geometry failed (its
  // lambda_g is 0, so Bayes' rule gives the network's estimate), geometry alone when the gate
  // rejected the network on every parameter, else the fusion.
  const bool all_rejected =
      std::all_of(e.gate_rejected.begin(), e.gate_rejected.end(), [](bool r) { return r; });
  j["pose_source"] = !ok ? "network_only" : all_rejected ? "geometry_only" : "fused";
  // The consistency gate: where the network was rejected, theta_f and lambda_f are geometry's.
  j["gate"] = {{"mode", e.gate},
               {"threshold", e.gate_threshold},
               {"nis", JsonNumber(e.gate_chi2.sum())},
               {"chi2", PoseVectorToJson(e.gate_chi2)},
               {"rejected", e.gate_rejected}};
  // Where geometry had more than one likely minimum (the planar twin): the one fused with (0: the
  // solver's pose, theta_g above; else its entry in the geometric record's "minima").
  if (e.geometric_minima > 0)
    j["geometric_minimum"] = {{"index", e.geometric_minimum},
                              {"of", e.geometric_minima},
                              {"probability", JsonNumber(e.geometric_minimum_share)},
                              {"sigma", e.geometric_minimum_own_sigma ? "own" : "mixture"}};
  // lambda_g, lambda_d and lambda_f above are the calibrated ones when a calibration is in use,
  // and lambda_g (with lambda_f) carries the geometric sigma correction named here.
  j["sigma_correction"] = SigmaCorrectionName(solved.geometric);
  j["sigma_calibration"] = e.calibrated ? nlohmann::json{{"source", e.calibration_source},
                                                         {"fit_pairs", e.calibration_pairs}}
                                        : nlohmann::json(nullptr);
  SetTimings(j,
             {{"match", solved.match_ms}, {"geometric", g.timings.total_ms()}, {"network", e.ms}});
  return j;
}

nlohmann::json OpenCvRecordToJson(const ImagePairResult& solved, const EssentialRansacResult& cv,
                                  double ransac_ms) {
  nlohmann::json j;
  j["status"] = cv.success ? "success" : "ransac_failed";
  if (!cv.success) j["message"] = cv.message;
  j["matches"] = solved.matches.size();
  j["inliers"] = cv.num_inliers;
  SetTimings(j, {{"match", solved.match_ms}, {"ransac", ransac_ms}});
  if (cv.success) j["theta"] = PoseVectorToJson(ThetaFromPose(cv.pose));
  return j;
}

nlohmann::json NetworkEvalRecordToJson(const ImagePairResult& solved, const NetworkEstimate& e,
                                       const NetworkErrors& errors) {
  nlohmann::json j = NetworkRecordToJson(solved, e);
  j["h_ratio"] = JsonNumber(solved.geometric.h_ratio);
  j["configuration"] = ToString(solved.geometric.configuration);
  j["theta_gt"] = PoseVectorToJson(errors.theta_gt);
  const std::pair<const char*, const PoseErrors*> methods[] = {
      {"g", &errors.geometric}, {"d", &errors.network}, {"f", &errors.fused}};
  for (const auto& [suffix, err] : methods) {
    j[std::string("err_R_") + suffix] = JsonNumber(err->rot_deg);
    j[std::string("err_t_") + suffix] = JsonNumber(err->trans_deg);
  }
  return j;
}

nlohmann::json ImageErrorRecordToJson(const std::string& message) {
  return {{"status", "image_error"}, {"message", message}};
}

nlohmann::json PairErrorRecordToJson(const std::string& message) {
  return {{"status", "pair_error"}, {"message", message}};
}

nlohmann::json LabeledRecordToJson(const RecordLabel& label, nlohmann::json record) {
  record["img0"] = label.image0;
  record["img1"] = label.image1;
  record["method"] = label.method;
  if (!label.note.empty()) record["note"] = label.note;
  return record;
}

nlohmann::json EvalLineToJson(const PairRecord& pair, const std::string& method,
                              const ImagePairResult* solved, nlohmann::json record,
                              const PoseErrors& errors) {
  nlohmann::json j = LabeledRecordToJson({pair.image0, pair.image1, method, ""}, std::move(record));
  j["line"] = pair.line;
  if (solved) j["keypoints"] = {solved->num_keypoints0, solved->num_keypoints1};
  j["err_R"] = JsonNumber(errors.rot_deg);
  j["err_t"] = JsonNumber(errors.trans_deg);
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

nlohmann::json EvalSummaryToJson(const std::string& source,
                                 const std::vector<std::pair<std::string, ErrorSummary>>& methods) {
  nlohmann::json per_method;
  for (const auto& [method, summary] : methods) per_method[method] = ErrorSummaryToJson(summary);
  nlohmann::json top = per_method[methods.front().first];
  top["method"] = methods.front().first;
  top["source"] = source;
  top["methods"] = per_method;
  return top;
}

}  // namespace uafusion
