// Built only by the test Layers.UpwardIncludeDoesNotCompile, which expects this to FAIL to
// compile: it belongs to a target that links uafusion::geometry alone, and includes a header of
// the pipeline layer above it.
#include "uafusion/pipeline/geometric_pose.h"

int UpwardIncludeProbe() { return static_cast<int>(uafusion::GeometricStatus::kSuccess); }
