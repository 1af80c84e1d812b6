// The control of Layers.UpwardIncludeDoesNotCompile: the same kind of target, including the
// layers it links (geometry and, through it, util), compiles.
#include "uafusion/geometry/camera.h"
#include "uafusion/util/statistics.h"

double OwnLayerProbe() { return uafusion::Mean({uafusion::Camera{1, 1, 0, 0}.MeanFocal()}); }
