// Every JSON record uafusion prints or writes, each built in one place from the result structs:
// `geometric --json`, `pose --json`, each line of `eval`'s JSONL and eval's summary. Other tools
// read them (analyze, scripts), so the names are fixed:
//   theta_g = (alpha, beta, yaw, pitch, roll) in radians (theta_names, from kPoseParamNames),
//   lambda_g = their five inverse variances (1/rad^2); theta_d, lambda_d (network), theta_f,
//   lambda_f (fused) alike; inliers; timings_ms = the time of each stage and time_ms = their sum;
// eval's lines add img0, img1, line, method, keypoints and err_R, err_t (degrees).
// A non-finite number is written as null.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "uafusion/estimators/essential_ransac.h"
#include "uafusion/eval/pose_metrics.h"
#include "uafusion/io/pairs_file.h"
#include "uafusion/pipeline/image_pair_solver.h"
#include "uafusion/pipeline/network_estimate.h"

namespace uafusion {

// A finite double, or null.
nlohmann::json JsonNumber(double v);
// The five numbers of theta (or of its inverse variances), in the order alpha beta yaw pitch roll.
nlohmann::json PoseVectorToJson(const PoseVector& v);

// Every field of the geometric result, timed from the images on: timings_ms (match, ransac,
// refine, uncertainty) and time_ms.
nlohmann::json GeometricRecordToJson(const ImagePairResult& solved);

// The RANSAC stage: method, threshold and confidence, the inliers in front of both cameras, and
// lo-ransac's own counts (iterations, models, local optimizations, MSAC inliers and cost, PROSAC,
// ms) where it ran. Part of every geometric record, as "ransac".
nlohmann::json RansacReportToJson(const EssentialRansacReport& report, int inliers_in_front);

// The network's and the fused estimate beside geometry's: theta_g, lambda_g (zeros when geometry
// failed), theta_d, lambda_d, theta_f, lambda_f, weight_g, R, t and covariance_f (diagonal: the
// fusion is per parameter) of the fused pose, and timings_ms (match, geometric, network).
nlohmann::json NetworkRecordToJson(const ImagePairResult& solved, const NetworkEstimate& estimate);

// OpenCV's findEssentialMat + recoverPose on the same matches (eval --method opencv): status,
// message on failure, matches, inliers, theta on success, timings_ms (match, ransac).
nlohmann::json OpenCvRecordToJson(const ImagePairResult& solved,
                                  const EssentialRansacResult& estimate, double ransac_ms);

// The three estimates of one pair against its ground truth (eval --method dnn|fused).
struct NetworkErrors {
  PoseVector theta_gt;        // the ground truth's theta
  PoseErrors geometric;       // 180/180 when geometry failed
  PoseErrors network, fused;  // theta_d's and theta_f's pose
};
// NetworkRecordToJson's fields with h_ratio, configuration, theta_gt and err_R_g, err_t_g,
// err_R_d, err_t_d, err_R_f, err_t_f (what `analyze` reads).
nlohmann::json NetworkEvalRecordToJson(const ImagePairResult& solved,
                                       const NetworkEstimate& estimate,
                                       const NetworkErrors& errors);

// A pair whose images could not be read: status image_error and the message.
nlohmann::json ImageErrorRecordToJson(const std::string& message);
// A pair that failed for any other reason (an exception while evaluating it): recorded, and the
// run goes on.
nlohmann::json PairErrorRecordToJson(const std::string& message);

// Which pair and method a record is about.
struct RecordLabel {
  std::string image0, image1;  // img0, img1: the paths as given
  std::string method;          // geometric, opencv, dnn or fused
  std::string note;            // why `pose` gave less than asked (written when not empty)
};
// The record's fields with img0, img1, method and note.
nlohmann::json LabeledRecordToJson(const RecordLabel& label, nlohmann::json record);

// One line of eval's JSONL: the record labelled with its pair, method and pairs-file line, the
// keypoint counts when the pair was solved (`solved` not null), and err_R, err_t.
nlohmann::json EvalLineToJson(const PairRecord& pair, const std::string& method,
                              const ImagePairResult* solved, nlohmann::json record,
                              const PoseErrors& errors);

nlohmann::json ErrorSummaryToJson(const ErrorSummary& summary);
// eval --summary: the first method's summary at the top level with its method and the source,
// and every method's under "methods". `methods` is not empty.
nlohmann::json EvalSummaryToJson(const std::string& source,
                                 const std::vector<std::pair<std::string, ErrorSummary>>& methods);

}  // namespace uafusion
