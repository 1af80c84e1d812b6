#include "uafusion/data/scene_renderer.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace uafusion {

void RenderOptions::Check() const {
  if (supersample < 1 || supersample > 8)
    throw std::invalid_argument("RenderOptions: supersample in [1, 8]");
  if (!(exposure > 0.0)) throw std::invalid_argument("RenderOptions: exposure <= 0");
  if (!(noise_sigma >= 0.0)) throw std::invalid_argument("RenderOptions: noise_sigma < 0");
}

namespace {

uint64_t Mix(uint64_t x) {  // splitmix64 finalizer
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
double Unit(uint64_t h) { return (h >> 11) * (1.0 / 9007199254740992.0); }

double Lattice(int64_t i, int64_t j, uint64_t seed) {
  return Unit(Mix(seed ^ Mix(uint64_t(i) * 0x632be59bd9b4e019ULL + uint64_t(j))));
}

double ValueNoise(double u, double v, uint64_t seed) {
  const double fu = std::floor(u), fv = std::floor(v);
  const int64_t i = int64_t(fu), j = int64_t(fv);
  double a = u - fu, b = v - fv;
  a = a * a * (3 - 2 * a);
  b = b * b * (3 - 2 * b);
  const double v00 = Lattice(i, j, seed), v10 = Lattice(i + 1, j, seed);
  const double v01 = Lattice(i, j + 1, seed), v11 = Lattice(i + 1, j + 1, seed);
  return (v00 * (1 - a) + v10 * a) * (1 - b) + (v01 * (1 - a) + v11 * a) * b;
}

// Multi-scale noise in [0, 1] with sharpened contrast: blob-like structure at every scale.
double Texture(double u, double v, uint64_t seed) {
  double sum = 0, amp = 1, norm = 0, f = 1;
  for (int k = 0; k < 7; ++k) {
    sum += amp * ValueNoise(u * f, v * f, Mix(seed + k));
    norm += amp;
    amp *= 0.7;
    f *= 2.13;
  }
  const double x = sum / norm;
  return 1.0 / (1.0 + std::exp(-12.0 * (x - 0.5)));
}

}  // namespace

SceneRenderer SceneRenderer::Room(uint64_t seed) {
  SceneRenderer s;
  auto U = [&](int k) { return Unit(Mix(seed * 1315423911ULL + k)); };
  s.AddBox({{-3, -1.5, -3}, {3, 1.5, 3}, true, Mix(seed + 1), 3.0 + 3 * U(0)});
  for (int b = 0; b < 4; ++b) {
    const double cx = -2 + 4 * U(10 + b), cz = -0.5 + 2.5 * U(20 + b);
    const double sx = 0.3 + 0.5 * U(30 + b), sz = 0.3 + 0.5 * U(40 + b), sy = 0.4 + 1.0 * U(50 + b);
    s.AddBox({{cx - sx, 1.5 - sy, cz - sz},
              {cx + sx, 1.5, cz + sz},
              false,
              Mix(seed + 100 + b),
              2.0 + 4 * U(60 + b)});
  }
  s.light_ = Eigen::Vector3d(0.5 * U(70), -1.2, 0.5 * U(71));
  return s;
}

bool SceneRenderer::Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit* hit) const {
  hit->t = std::numeric_limits<double>::infinity();
  for (size_t b = 0; b < boxes_.size(); ++b) {
    const TexturedBox& box = boxes_[b];
    double tn = -std::numeric_limits<double>::infinity(), tf = -tn;
    int an = 0, af = 0;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        if (o[k] < box.lo[k] || o[k] > box.hi[k]) {
          tn = 1;
          tf = 0;
          break;
        }
        continue;
      }
      double t0 = (box.lo[k] - o[k]) / d[k], t1 = (box.hi[k] - o[k]) / d[k];
      if (t0 > t1) std::swap(t0, t1);
      if (t0 > tn) {
        tn = t0;
        an = k;
      }
      if (t1 < tf) {
        tf = t1;
        af = k;
      }
    }
    if (tn > tf) continue;
    const double t = box.inside ? tf : tn;
    const int axis = box.inside ? af : an;
    if (t > 1e-6 && t < hit->t) {
      hit->t = t;
      hit->box = static_cast<int>(b);
      hit->axis = axis;
    }
  }
  if (hit->box < 0) return false;
  hit->p = o + hit->t * d;
  hit->n = Eigen::Vector3d::Zero();
  hit->n[hit->axis] = d[hit->axis] > 0 ? -1.0 : 1.0;  // faces the viewer
  return true;
}

Eigen::Vector3d SceneRenderer::Shade(const Hit& hit) const {
  const TexturedBox& box = boxes_[hit.box];
  const int a = (hit.axis + 1) % 3, c = (hit.axis + 2) % 3;
  // One texture per face: its seed mixes in the face's axis and side.
  const uint64_t face = Mix(box.texture_seed + 7 * hit.axis + (hit.n[hit.axis] > 0 ? 3 : 0));
  const double s = box.texture_scale;
  const double v = Texture(hit.p[a] * s, hit.p[c] * s, face);
  const Eigen::Vector3d c0(0.15 + 0.3 * Unit(Mix(face + 1)), 0.15 + 0.3 * Unit(Mix(face + 2)),
                           0.15 + 0.3 * Unit(Mix(face + 3)));
  const Eigen::Vector3d c1(0.6 + 0.4 * Unit(Mix(face + 4)), 0.6 + 0.4 * Unit(Mix(face + 5)),
                           0.6 + 0.4 * Unit(Mix(face + 6)));
  const Eigen::Vector3d albedo = c0 + v * (c1 - c0);
  const Eigen::Vector3d L = light_ - hit.p;
  const double lambert = std::max(0.0, hit.n.dot(L.normalized())) / (1.0 + 0.05 * L.squaredNorm());
  return albedo * (0.45 + 0.9 * lambert);
}

RenderedView SceneRenderer::Render(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                   const Camera& camera, int width, int height,
                                   const RenderOptions& options) const {
  options.Check();
  camera.Check();
  RenderedView view;
  view.image.create(height, width, CV_8UC3);
  view.depth.create(height, width, CV_32F);
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Vector3d origin = -Rt * t;  // camera centre in the world
  const int ss = options.supersample;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int sy = 0; sy < ss; ++sy)
        for (int sx = 0; sx < ss; ++sx) {
          const double u = x - 0.5 + (sx + 0.5) / ss, v = y - 0.5 + (sy + 0.5) / ss;
          const Eigen::Vector3d dir =
              Rt * Eigen::Vector3d((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);
          Hit hit;
          if (Intersect(origin, dir, &hit)) sum += Shade(hit);
        }
      Eigen::Vector3d rgb = sum / (ss * ss) * options.exposure;
      const uint64_t h = Mix(options.noise_seed ^ Mix(uint64_t(y) * 100003ULL + x));
      // Box-Muller from two hashed uniforms: deterministic whatever the threading.
      const double n =
          std::sqrt(-2.0 * std::log(std::max(1e-12, Unit(h)))) * std::cos(2 * M_PI * Unit(Mix(h)));
      cv::Vec3b& px = view.image.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k)
        px[2 - k] = cv::saturate_cast<uchar>(255.0 * rgb[k] + options.noise_sigma * n);
      const Eigen::Vector3d dir =
          Rt * Eigen::Vector3d((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
      Hit hit;
      view.depth.at<float>(y, x) = Intersect(origin, dir, &hit) ? static_cast<float>(hit.t) : 0.0f;
    }
  }
  return view;
}

}  // namespace uafusion
