#include "uafusion/data/scene_renderer.h"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <thread>

#include "uafusion/data/image_texture.h"
#include "uafusion/data/procedural_texture.h"

namespace uafusion {

void RenderOptions::Check() const {
  if (supersample < 1 || supersample > 8)
    throw std::invalid_argument("RenderOptions: supersample in [1, 8]");
  if (!(exposure > 0.0)) throw std::invalid_argument("RenderOptions: exposure <= 0");
  if (!(noise_sigma >= 0.0)) throw std::invalid_argument("RenderOptions: noise_sigma < 0");
  if (!(blur_sigma >= 0.0)) throw std::invalid_argument("RenderOptions: blur_sigma < 0");
  if (num_threads < 1) throw std::invalid_argument("RenderOptions: num_threads < 1");
}

const SurfaceTexture& SceneRenderer::TextureOf(int surface) const {
  const int nb = 6 * static_cast<int>(boxes_.size());
  const int ns = nb + static_cast<int>(spheres_.size());
  if (surface < nb) return boxes_[surface / 6].texture;
  if (surface < ns) return spheres_[surface - nb].texture;
  return cylinders_[(surface - ns) / 3].texture;
}

bool SceneRenderer::IsFlat(int surface) const {
  const int nb = 6 * static_cast<int>(boxes_.size());
  const int ns = nb + static_cast<int>(spheres_.size());
  if (surface < 0) return false;
  return surface < nb || (surface >= ns && (surface - ns) % 3 != 0);
}

bool SceneRenderer::IsTextured(int surface) const {
  if (surface < 0) return false;
  const SurfaceTexture& t = TextureOf(surface);
  return t.pattern != TexturePattern::kFlat && t.richness > 0.2;
}

namespace {

// The nearest surface along a ray so far. Surfaces are numbered boxes (6 faces each), then spheres,
// then cylinders (side, bottom cap, top cap).
struct Nearest {
  double t = std::numeric_limits<double>::infinity();
  int surface = -1;
  int box_axis = 0;  // the slab axis of the face, when a box face is nearest

  bool Closer(double t_new) const { return t_new > 1e-6 && t_new < t; }
};

// Slab test per box; an "inside" box (a room) is hit from within, at its far face.
void IntersectBoxes(const std::vector<TexturedBox>& boxes, const Eigen::Vector3d& o,
                    const Eigen::Vector3d& d, Nearest* near) {
  for (size_t b = 0; b < boxes.size(); ++b) {
    const TexturedBox& box = boxes[b];
    double tn = -std::numeric_limits<double>::infinity(), tf = -tn;
    int an = 0, af = 0;
    bool miss = false;
    for (int k = 0; k < 3 && !miss; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        miss = o[k] < box.lo[k] || o[k] > box.hi[k];
        continue;
      }
      double t0 = (box.lo[k] - o[k]) / d[k], t1 = (box.hi[k] - o[k]) / d[k];
      if (t0 > t1) std::swap(t0, t1);
      if (t0 > tn) tn = t0, an = k;
      if (t1 < tf) tf = t1, af = k;
    }
    if (miss || tn > tf) continue;
    const double t = box.inside ? tf : tn;
    const int axis = box.inside ? af : an;
    if (near->Closer(t)) {
      near->t = t;
      near->box_axis = axis;
      // The face's side: which slab plane was hit.
      const double coord = o[axis] + t * d[axis];
      const int side = std::abs(coord - box.hi[axis]) < std::abs(coord - box.lo[axis]) ? 1 : 0;
      near->surface = 6 * static_cast<int>(b) + 2 * axis + side;
    }
  }
}

void IntersectSpheres(const std::vector<TexturedSphere>& spheres, int first_surface,
                      const Eigen::Vector3d& o, const Eigen::Vector3d& d, Nearest* near) {
  for (size_t s = 0; s < spheres.size(); ++s) {
    const Eigen::Vector3d oc = o - spheres[s].center;
    const double a = d.squaredNorm(), bq = oc.dot(d),
                 c = oc.squaredNorm() - spheres[s].radius * spheres[s].radius;
    const double disc = bq * bq - a * c;
    if (disc < 0) continue;
    const double t = (-bq - std::sqrt(disc)) / a;
    if (near->Closer(t)) {
      near->t = t;
      near->surface = first_surface + static_cast<int>(s);
    }
  }
}

// Vertical cylinders: the side |(o + t d)_xz - centre| = r within [y0, y1], and the caps y = y0,
// y1.
void IntersectCylinders(const std::vector<TexturedCylinder>& cylinders, int first_surface,
                        const Eigen::Vector3d& o, const Eigen::Vector3d& d, Nearest* near) {
  for (size_t c = 0; c < cylinders.size(); ++c) {
    const TexturedCylinder& cy = cylinders[c];
    const int surface = first_surface + 3 * static_cast<int>(c);
    const double ox = o.x() - cy.center.x(), oz = o.z() - cy.center.y();
    const double a = d.x() * d.x() + d.z() * d.z(), bq = ox * d.x() + oz * d.z(),
                 cq = ox * ox + oz * oz - cy.radius * cy.radius;
    const double disc = bq * bq - a * cq;
    if (a > 1e-12 && disc >= 0) {
      const double t = (-bq - std::sqrt(disc)) / a;
      const double y = o.y() + t * d.y();
      if (near->Closer(t) && y >= cy.y0 && y <= cy.y1) {
        near->t = t;
        near->surface = surface;
      }
    }
    if (std::abs(d.y()) > 1e-12)
      for (int k = 0; k < 2; ++k) {
        const double t = ((k ? cy.y1 : cy.y0) - o.y()) / d.y();
        const double px = ox + t * d.x(), pz = oz + t * d.z();
        if (near->Closer(t) && px * px + pz * pz <= cy.radius * cy.radius) {
          near->t = t;
          near->surface = surface + 1 + k;
        }
      }
  }
}

}  // namespace

bool SceneRenderer::Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit* hit) const {
  const int nb = 6 * static_cast<int>(boxes_.size());
  const int ns = nb + static_cast<int>(spheres_.size());
  Nearest near;
  IntersectBoxes(boxes_, o, d, &near);
  IntersectSpheres(spheres_, nb, o, d, &near);
  IntersectCylinders(cylinders_, ns, o, d, &near);
  hit->t = near.t;
  hit->surface = near.surface;
  if (hit->surface < 0) return false;
  hit->p = o + hit->t * d;
  if (hit->surface >= ns) {
    const TexturedCylinder& cy = cylinders_[(hit->surface - ns) / 3];
    const int k = (hit->surface - ns) % 3;
    if (k == 0)
      hit->n =
          Eigen::Vector3d(hit->p.x() - cy.center.x(), 0, hit->p.z() - cy.center.y()).normalized();
    else
      hit->n = Eigen::Vector3d(0, k == 1 ? -1.0 : 1.0, 0);
  } else if (hit->surface >= nb) {
    hit->n = (hit->p - spheres_[hit->surface - nb].center).normalized();
  } else {
    hit->n = Eigen::Vector3d::Zero();
    hit->n[near.box_axis] = d[near.box_axis] > 0 ? -1.0 : 1.0;  // faces the viewer
  }
  return true;
}

Eigen::Vector3d SceneRenderer::Shade(const Hit& hit) const {
  const SurfaceTexture& tex = TextureOf(hit.surface);
  double u, v;
  const int nb = 6 * static_cast<int>(boxes_.size());
  const int ns = nb + static_cast<int>(spheres_.size());
  if (hit.surface < nb) {
    const int axis = (hit.surface % 6) / 2;
    u = hit.p[(axis + 1) % 3];
    v = hit.p[(axis + 2) % 3];
  } else if (hit.surface < ns) {
    const TexturedSphere& s = spheres_[hit.surface - nb];
    const Eigen::Vector3d q = (hit.p - s.center) / s.radius;
    u = s.radius * std::atan2(q.z(), q.x());
    v = s.radius * std::acos(std::clamp(q.y(), -1.0, 1.0));
  } else {
    const TexturedCylinder& c = cylinders_[(hit.surface - ns) / 3];
    if ((hit.surface - ns) % 3 == 0) {  // arc length round the side, and height
      u = c.radius * std::atan2(hit.p.z() - c.center.y(), hit.p.x() - c.center.x());
      v = hit.p.y();
    } else {
      u = hit.p.x();
      v = hit.p.z();
    }
  }
  const uint64_t face = MixHash(tex.seed + 7 * static_cast<uint64_t>(hit.surface));
  const Eigen::Vector3d albedo = tex.pattern == TexturePattern::kImage
                                     ? SampleImageTexture(images_->at(tex.image), tex, u, v)
                                     : TextureColour(tex, face, u, v);
  const Eigen::Vector3d L = light_ - hit.p;
  const double lambert = std::max(0.0, hit.n.dot(L.normalized())) / (1.0 + 0.05 * L.squaredNorm());
  return albedo * (0.45 + 0.9 * lambert);
}

RenderedView SceneRenderer::Render(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                   const Camera& camera, int width, int height,
                                   const RenderOptions& options) const {
  options.Check();
  camera.Check();
  const int num_images = images_ ? static_cast<int>(images_->size()) : 0;
  auto check = [&](const SurfaceTexture& t) {
    if (t.pattern == TexturePattern::kImage && (t.image < 0 || t.image >= num_images))
      throw std::invalid_argument("SceneRenderer: an image texture index with no image set");
  };
  for (const auto& b : boxes_) check(b.texture);
  for (const auto& s : spheres_) check(s.texture);
  for (const auto& c : cylinders_) check(c.texture);
  RenderedView view;
  view.image.create(height, width, CV_8UC3);
  view.depth.create(height, width, CV_32F);
  view.surface.create(height, width, CV_32S);
  const Eigen::Matrix3d Rt = R.transpose();
  const Eigen::Vector3d origin = -Rt * t;  // camera centre in the world
  const int ss = options.supersample;
  auto rows = [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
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
        const Eigen::Vector3d rgb = sum / (ss * ss) * options.exposure;
        const uint64_t h = MixHash(options.noise_seed ^ MixHash(uint64_t(y) * 100003ULL + x));
        // Box-Muller from two hashed uniforms: deterministic whatever the threading.
        const double n = std::sqrt(-2.0 * std::log(std::max(1e-12, HashUnit(h)))) *
                         std::cos(2 * M_PI * HashUnit(MixHash(h)));
        cv::Vec3b& px = view.image.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k)
          px[2 - k] = cv::saturate_cast<uchar>(255.0 * rgb[k] + options.noise_sigma * n);
        const Eigen::Vector3d dir =
            Rt * Eigen::Vector3d((x - camera.cx) / camera.fx, (y - camera.cy) / camera.fy, 1.0);
        Hit hit;
        const bool any = Intersect(origin, dir, &hit);
        view.depth.at<float>(y, x) = any ? static_cast<float>(hit.t) : 0.0f;  // dir has z = 1
        view.surface.at<int>(y, x) = any ? hit.surface : -1;
      }
  };
  const int nt = std::min(options.num_threads, height);
  std::vector<std::thread> pool;
  for (int k = 1; k < nt; ++k) pool.emplace_back(rows, k * height / nt, (k + 1) * height / nt);
  rows(0, height / nt);
  for (auto& th : pool) th.join();
  if (options.blur_sigma > 0.0)
    cv::GaussianBlur(view.image, view.image, cv::Size(), options.blur_sigma);
  return view;
}

}  // namespace uafusion
