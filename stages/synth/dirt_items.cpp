// The dirt catalogue: the nine database groups, each a handful of item kinds named after the
// reference material (paper snippets, leaves, fuzz, paper clips, pencil lead, pebbles, ...),
// drawn as polygons and polylines in the item's own frame, then painted into the floor
// albedo at texture resolution with anti-aliasing and sub-texel precision.
#include "synth/synth_internal.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <functional>

namespace dirtflow::stages::synth_detail {
namespace {

using Pts = std::vector<cv::Point2d>;
using Rng = std::mt19937_64;

cv::Vec3f jitter(cv::Vec3f c, Rng& rng, double amount = 0.08) {
  for (int i = 0; i < 3; ++i)
    c[i] = static_cast<float>(std::clamp(c[i] * (1.0 + uniform(rng, -amount, amount)), 0.0, 1.0));
  return c;
}

// Irregular closed blob: radius r(theta) = r * (1 + irregularity * random low harmonics).
Pts blob(cv::Point2d c, double rx, double ry, double irregularity, Rng& rng, int n = 20) {
  double a[4], ph[4];
  for (int k = 0; k < 4; ++k) {
    a[k] = uniform(rng, -1, 1) / (k + 1);
    ph[k] = uniform(rng, 0, 2 * CV_PI);
  }
  const double rot = uniform(rng, 0, CV_PI);
  Pts p;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * CV_PI * i / n;
    double f = 1.0;
    for (int k = 0; k < 4; ++k) f += irregularity * a[k] * std::sin((k + 2) * t + ph[k]);
    const double x = rx * f * std::cos(t), y = ry * f * std::sin(t);
    p.emplace_back(c.x + x * std::cos(rot) - y * std::sin(rot),
                   c.y + x * std::sin(rot) + y * std::cos(rot));
  }
  return p;
}

// Smooth random curve of the given length starting at c.
Pts curve(cv::Point2d c, double length, double wiggle, Rng& rng, int n = 16) {
  Pts p{c};
  double heading = uniform(rng, 0, 2 * CV_PI), turn = uniform(rng, -wiggle, wiggle);
  for (int i = 0; i < n; ++i) {
    turn = 0.7 * turn + 0.3 * uniform(rng, -wiggle, wiggle);
    heading += turn;
    c += cv::Point2d(std::cos(heading), std::sin(heading)) * (length / n);
    p.push_back(c);
  }
  return p;
}

// Torn paper: rectangle w x h with jittered corners and ragged edges.
Pts torn_quad(double w, double h, double rag, Rng& rng) {
  const cv::Point2d corners[4] = {
      {-w / 2, -h / 2}, {w / 2, -h / 2}, {w / 2, h / 2}, {-w / 2, h / 2}};
  Pts p;
  for (int e = 0; e < 4; ++e) {
    const cv::Point2d a = corners[e], b = corners[(e + 1) % 4];
    const int steps = 4;
    for (int s = 0; s < steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      const cv::Point2d d = b - a, n(-d.y, d.x);
      const double len = std::hypot(d.x, d.y);
      const double off = (s == 0 ? 0.5 : 1.0) * rag * uniform(rng, -1, 1);
      p.push_back(a + d * t + n * (off / std::max(len, 1e-12)));
    }
  }
  return p;
}

Pts leaf_outline(double length, double width) {
  Pts p;
  const int n = 14;
  for (int i = 0; i <= n; ++i) {  // upper edge tip to tip
    const double s = static_cast<double>(i) / n;
    p.emplace_back(-length / 2 + s * length,
                   width / 2 * std::pow(std::sin(CV_PI * s), 0.8) * (1.0 - 0.3 * s));
  }
  for (int i = n - 1; i > 0; --i) {
    const double s = static_cast<double>(i) / n;
    p.emplace_back(-length / 2 + s * length,
                   -width / 2 * std::pow(std::sin(CV_PI * s), 0.8) * (1.0 - 0.3 * s));
  }
  return p;
}

// Rounded "stadium" arc points: from angle a0 to a1 around centre with radius r.
void arc(Pts& p, cv::Point2d c, double r, double a0, double a1, int n = 6) {
  for (int i = 0; i <= n; ++i) {
    const double a = a0 + (a1 - a0) * i / n;
    p.emplace_back(c.x + r * std::cos(a), c.y + r * std::sin(a));
  }
}

Primitive filled(Pts pts, cv::Vec3f colour, float opacity = 1.0f, bool raised = false,
                 float grain = 0.08f) {
  Primitive p;
  p.points = std::move(pts);
  p.colour = colour;
  p.opacity = opacity;
  p.raised = raised;
  p.grain = grain;
  return p;
}
Primitive line(Pts pts, double thickness, cv::Vec3f colour, float opacity = 1.0f,
               bool raised = false) {
  Primitive p = filled(std::move(pts), colour, opacity, raised, 0.05f);
  p.filled = false;
  p.thickness_m = thickness;
  return p;
}

// --- per-group catalogues ------------------------------------------------------------------
using Maker = std::function<void(ItemShape&, Rng&)>;
struct Kind {
  const char* name;
  Maker make;
};

void cluster(ItemShape& it, Rng& rng, int n0, int n1, double spread, double r0, double r1,
             std::function<cv::Vec3f(Rng&)> colour, double irregular, bool raised,
             float opacity = 1.0f) {
  const int n = uniform_int(rng, n0, n1);
  for (int i = 0; i < n; ++i) {
    const double a = uniform(rng, 0, 2 * CV_PI), d = spread * std::sqrt(uniform(rng, 0, 1));
    const double r = uniform(rng, r0, r1);
    it.primitives.push_back(filled(
        blob({d * std::cos(a), d * std::sin(a)}, r, r * uniform(rng, 0.6, 1.0), irregular, rng, 12),
        colour(rng), opacity, raised));
  }
}

void pebble(ItemShape& it, Rng& rng, cv::Point2d c, double r, cv::Vec3f col) {
  it.primitives.push_back(
      filled(blob(c, r, r * uniform(rng, 0.65, 0.95), 0.25, rng), col, 1.0f, true, 0.12f));
  // a lighter top, a small highlight: the stone is round
  it.primitives.push_back(filled(
      blob(c + cv::Point2d(-0.2 * r, -0.2 * r), 0.45 * r, 0.35 * r, 0.2, rng, 12),
      cv::Vec3f(std::min(1.0f, col[0] * 1.35f + 0.05f), std::min(1.0f, col[1] * 1.35f + 0.05f),
                std::min(1.0f, col[2] * 1.35f + 0.05f)),
      0.6f));
}

void paper_snippet(ItemShape& it, Rng& rng, cv::Vec3f col, double l0, double l1) {
  const double w = uniform(rng, l0, l1), h = w * uniform(rng, 0.3, 1.0);
  it.primitives.push_back(
      filled(torn_quad(w, h, 0.08 * h, rng), jitter(col, rng, 0.05), 1.0f, false, 0.03f));
}

const std::vector<Kind>& catalogue(DirtGroup g) {
  static const cv::Vec3f kWhite{0.90f, 0.91f, 0.90f};
  static const std::vector<Kind> food = {
      {"bread crumbs",
       [](ItemShape& it, Rng& r) {
         cluster(
             it, r, 3, 9, uniform(r, 0.006, 0.016), 0.0015, 0.004,
             [](Rng& q) {
               return jitter({0.42f, 0.62f, 0.78f}, q, 0.15);
             },
             0.35, true);
       }},
      {"rice grains",
       [](ItemShape& it, Rng& r) {
         const int n = uniform_int(r, 3, 8);
         const double spread = uniform(r, 0.006, 0.015);
         for (int i = 0; i < n; ++i) {
           const cv::Point2d c(uniform(r, -spread, spread), uniform(r, -spread, spread));
           it.primitives.push_back(filled(blob(c, 0.0028, 0.0012, 0.05, r, 12),
                                          jitter({0.86f, 0.90f, 0.92f}, r, 0.04), 1.0f, true));
         }
       }},
      {"apple stick",
       [](ItemShape& it, Rng& r) {
         it.primitives.push_back(line(curve({0, 0}, uniform(r, 0.015, 0.03), 0.08, r, 8), 0.0028,
                                      jitter({0.14f, 0.28f, 0.42f}, r), 1.0f, true));
       }},
      {"cereal flake",
       [](ItemShape& it, Rng& r) {
         const double rad = uniform(r, 0.005, 0.011);
         it.primitives.push_back(filled(blob({0, 0}, rad, rad * 0.8, 0.3, r),
                                        jitter({0.28f, 0.58f, 0.84f}, r), 1.0f, true, 0.12f));
         it.primitives.push_back(filled(blob({0, 0}, rad * 0.6, rad * 0.45, 0.3, r),
                                        jitter({0.38f, 0.70f, 0.90f}, r), 0.7f));
       }},
      {"tomato piece",
       [](ItemShape& it, Rng& r) {
         const double rad = uniform(r, 0.005, 0.011);
         it.primitives.push_back(filled(blob({0, 0}, rad, rad * 0.7, 0.35, r),
                                        jitter({0.10f, 0.13f, 0.66f}, r), 0.95f, true));
         for (int i = 0; i < 3; ++i)
           it.primitives.push_back(
               filled(blob({uniform(r, -rad, rad) * 0.4, uniform(r, -rad, rad) * 0.3}, 0.0012,
                           0.0008, 0.1, r, 8),
                      {0.45f, 0.75f, 0.85f}, 0.8f));
       }},
      {"coffee grounds",
       [](ItemShape& it, Rng& r) {
         cluster(
             it, r, 6, 16, uniform(r, 0.002, 0.005), 0.0005, 0.001,
             [](Rng& q) {
               return jitter({0.07f, 0.10f, 0.14f}, q, 0.2);
             },
             0.2, false);
       }},
  };
  static const std::vector<Kind> fuzz = {
      {"fuzz",
       [](ItemShape& it, Rng& r) {
         const double spread = uniform(r, 0.006, 0.018);
         const cv::Vec3f col = jitter({0.62f, 0.62f, 0.64f}, r, 0.15);
         it.primitives.push_back(
             filled(blob({0, 0}, spread * 0.5, spread * 0.4, 0.4, r), col, 0.45f));
         const int n = uniform_int(r, 10, 24);
         for (int i = 0; i < n; ++i) {
           const cv::Point2d c(uniform(r, -spread, spread) * 0.6,
                               uniform(r, -spread, spread) * 0.6);
           it.primitives.push_back(line(curve(c, uniform(r, 0.004, spread), 0.5, r, 6), 0.0006,
                                        jitter(col, r, 0.1), 0.8f));
         }
       }},
      {"lace",
       [](ItemShape& it, Rng& r) {
         const float k = static_cast<float>(uniform(r, 0, 1));
         const cv::Vec3f col = k < 0.4f ? cv::Vec3f(0.85f, 0.86f, 0.86f)
                                        : (k < 0.7f ? cv::Vec3f(0.08f, 0.08f, 0.09f)
                                                    : cv::Vec3f(0.15f, 0.28f, 0.42f));
         it.primitives.push_back(
             line(curve({0, 0}, uniform(r, 0.03, 0.07), 0.25, r, 20), 0.002, col, 1.0f, true));
       }},
      {"hair",
       [](ItemShape& it, Rng& r) {
         it.primitives.push_back(line(curve({0, 0}, uniform(r, 0.03, 0.07), 0.12, r, 20), 0.0004,
                                      jitter({0.08f, 0.09f, 0.12f}, r), 0.9f));
       }},
      {"dust bunny",
       [](ItemShape& it, Rng& r) {
         const double rad = uniform(r, 0.006, 0.015);
         const cv::Vec3f col = jitter({0.52f, 0.53f, 0.55f}, r, 0.1);
         it.primitives.push_back(
             filled(blob({0, 0}, rad, rad * 0.8, 0.5, r), col, 0.55f, true, 0.2f));
         it.primitives.push_back(
             filled(blob({0, 0}, rad * 0.6, rad * 0.5, 0.5, r), col * 0.8f, 0.5f, false, 0.2f));
         for (int i = 0; i < 8; ++i)
           it.primitives.push_back(
               line(curve({0, 0}, rad * uniform(r, 0.9, 1.5), 0.4, r, 5), 0.0006, col, 0.6f));
       }},
  };
  static const std::vector<Kind> leaves = {
      {"brown flower leaf",
       [](ItemShape& it, Rng& r) {
         const double l = uniform(r, 0.02, 0.05), w = l * uniform(r, 0.35, 0.6);
         const cv::Vec3f col = jitter({0.12f, 0.26f, 0.40f}, r, 0.15);
         it.primitives.push_back(filled(leaf_outline(l, w), col, 1.0f, true, 0.1f));
         it.primitives.push_back(
             line({{-l / 2 - 0.004, 0}, {l / 2 * 0.9, 0}}, 0.0008, col * 0.7f, 0.8f));
       }},
      {"green flower leaf",
       [](ItemShape& it, Rng& r) {
         const double l = uniform(r, 0.02, 0.05), w = l * uniform(r, 0.35, 0.6);
         const cv::Vec3f col = jitter({0.16f, 0.44f, 0.24f}, r, 0.15);
         it.primitives.push_back(filled(leaf_outline(l, w), col, 1.0f, true, 0.08f));
         it.primitives.push_back(
             line({{-l / 2 - 0.004, 0}, {l / 2 * 0.9, 0}}, 0.0008, col * 1.3f, 0.8f));
       }},
      {"small black leaf",
       [](ItemShape& it, Rng& r) {
         const double l = uniform(r, 0.01, 0.02);
         it.primitives.push_back(filled(leaf_outline(l, l * uniform(r, 0.4, 0.6)),
                                        jitter({0.06f, 0.07f, 0.07f}, r), 1.0f, true));
       }},
      {"fir needle",
       [](ItemShape& it, Rng& r) {
         it.primitives.push_back(line(curve({0, 0}, uniform(r, 0.015, 0.028), 0.03, r, 6), 0.0012,
                                      jitter({0.09f, 0.22f, 0.12f}, r, 0.2), 1.0f, true));
       }},
  };
  static const std::vector<Kind> office = {
      {"paper clip",
       [](ItemShape& it, Rng& r) {
         const double l = uniform(r, 0.028, 0.034), w = 0.008;
         Pts p;
         const double ro = w / 2, ri = ro - 0.0022;
         p.emplace_back(-l / 2 + 0.010, ri);                  // inner leg start
         arc(p, {l / 2 - ro, 0}, ro, CV_PI / 2, -CV_PI / 2);  // around the right end (outer loop)
         arc(p, {-l / 2 + ro, 0}, ro, -CV_PI / 2, -3 * CV_PI / 2);    // around the left end
         arc(p, {l / 2 - 0.006 - ri, 0}, ri, CV_PI / 2, -CV_PI / 2);  // inner loop, right end
         p.emplace_back(-l / 2 + 0.006, -ri);
         it.primitives.push_back(line(p, 0.0009, jitter({0.74f, 0.74f, 0.76f}, r, 0.05), 0.95f));
       }},
      {"pencil lead",
       [](ItemShape& it, Rng& r) {
         const double l = uniform(r, 0.02, 0.058);
         it.primitives.push_back(
             line({{-l / 2, 0}, {l / 2, 0}}, 0.0006, {0.14f, 0.14f, 0.15f}, 1.0f));
       }},
      {"puncher dirt",
       [](ItemShape& it, Rng& r) {
         const bool coloured = uniform(r, 0, 1) < 0.3;
         cluster(
             it, r, 5, 14, uniform(r, 0.008, 0.02), 0.0029, 0.0031,
             [coloured](Rng& q) {
               return coloured ? jitter({0.75f, 0.55f, 0.30f}, q, 0.3)
                               : jitter({0.90f, 0.91f, 0.90f}, q, 0.04);
             },
             0.03, false);
       }},
      {"black magnet",
       [](ItemShape& it, Rng& r) {
         const double rad = uniform(r, 0.008, 0.014);
         it.primitives.push_back(
             filled(blob({0, 0}, rad, rad, 0.0, r, 24), {0.05f, 0.05f, 0.06f}, 1.0f, true, 0.03f));
         Pts ring = blob({0, 0}, rad * 0.85, rad * 0.85, 0.0, r, 24);
         ring.push_back(ring.front());
         it.primitives.push_back(line(ring, 0.001, {0.22f, 0.22f, 0.24f}, 0.8f));
       }},
      {"staple",
       [](ItemShape& it, Rng& r) {
         const double l = 0.0125, h = 0.004;
         it.primitives.push_back(line({{-l / 2, h}, {-l / 2, 0}, {l / 2, 0}, {l / 2, h}}, 0.0007,
                                      {0.70f, 0.70f, 0.72f}, 0.9f));
       }},
      {"eraser crumbs",
       [](ItemShape& it, Rng& r) {
         const int n = uniform_int(r, 4, 10);
         const double spread = uniform(r, 0.006, 0.014);
         for (int i = 0; i < n; ++i)
           it.primitives.push_back(
               line(curve({uniform(r, -spread, spread), uniform(r, -spread, spread)},
                          uniform(r, 0.002, 0.005), 0.3, r, 4),
                    0.0012, jitter({0.55f, 0.58f, 0.72f}, r, 0.1), 1.0f, true));
       }},
  };
  static const std::vector<Kind> paper1 = {
      {"white paper snippet",
       [](ItemShape& it, Rng& r) {
         paper_snippet(it, r, kWhite, 0.01, 0.058);
         if (uniform(r, 0, 1) < 0.4) {  // printed lines
           const double w = it.primitives[0].points[1].x - it.primitives[0].points[0].x;
           for (int k = -1; k <= 1; ++k)
             it.primitives.push_back(line({{-w * 0.35, k * 0.003}, {w * 0.3, k * 0.003}}, 0.0008,
                                          {0.3f, 0.3f, 0.3f}, 0.5f));
         }
       }},
      {"crumpled white paper",
       [](ItemShape& it, Rng& r) {
         const double rad = uniform(r, 0.008, 0.02);
         it.primitives.push_back(
             filled(blob({0, 0}, rad, rad * 0.85, 0.3, r), kWhite, 1.0f, true, 0.03f));
         for (int i = 0; i < 4; ++i)  // shaded facets
           it.primitives.push_back(
               filled(blob({uniform(r, -rad, rad) * 0.5, uniform(r, -rad, rad) * 0.5}, rad * 0.35,
                           rad * 0.2, 0.3, r, 8),
                      {0.62f, 0.63f, 0.64f}, 0.6f));
       }},
      {"receipt strip",
       [](ItemShape& it, Rng& r) {
         const double l = uniform(r, 0.04, 0.058), h = uniform(r, 0.008, 0.015);
         it.primitives.push_back(
             filled(torn_quad(l, h, 0.05 * h, r), {0.86f, 0.90f, 0.92f}, 1.0f, false, 0.02f));
         it.primitives.push_back(
             line({{-l * 0.4, 0}, {l * 0.35, 0}}, 0.001, {0.35f, 0.35f, 0.35f}, 0.6f));
       }},
  };
  static const std::vector<Kind> paper2 = {
      {"green paper snippet",
       [](ItemShape& it, Rng& r) {
         paper_snippet(it, r, {0.30f, 0.60f, 0.25f}, 0.01, 0.058);
       }},
      {"brown paper snippet",
       [](ItemShape& it, Rng& r) {
         paper_snippet(it, r, {0.22f, 0.38f, 0.55f}, 0.01, 0.058);
       }},
      {"black paper snippet",
       [](ItemShape& it, Rng& r) {
         paper_snippet(it, r, {0.07f, 0.07f, 0.08f}, 0.01, 0.058);
       }},
      {"blue paper snippet",
       [](ItemShape& it, Rng& r) {
         paper_snippet(it, r, {0.70f, 0.42f, 0.16f}, 0.01, 0.058);
       }},
      {"yellow sticky note",
       [](ItemShape& it, Rng& r) {
         const double s = uniform(r, 0.03, 0.05);
         it.primitives.push_back(
             filled(torn_quad(s, s, 0.0005, r), {0.32f, 0.86f, 0.93f}, 1.0f, false, 0.02f));
       }},
  };
  static const std::vector<Kind> paper3 = {
      {"paper confetti",
       [](ItemShape& it, Rng& r) {
         const int n = uniform_int(r, 5, 12);
         const double spread = uniform(r, 0.01, 0.022);
         for (int i = 0; i < n; ++i) {
           Pts q = torn_quad(uniform(r, 0.003, 0.006), uniform(r, 0.002, 0.005), 0.0003, r);
           const cv::Point2d c(uniform(r, -spread, spread), uniform(r, -spread, spread));
           for (auto& p : q) p += c;
           const cv::Vec3f cols[4] = {
               {0.9f, 0.9f, 0.9f}, {0.3f, 0.8f, 0.9f}, {0.3f, 0.6f, 0.25f}, {0.7f, 0.4f, 0.15f}};
           it.primitives.push_back(filled(q, cols[uniform_int(r, 0, 3)], 1.0f, false, 0.03f));
         }
       }},
      {"torn paper strip",
       [](ItemShape& it, Rng& r) {
         const double l = uniform(r, 0.03, 0.058), h = uniform(r, 0.004, 0.008);
         const cv::Vec3f cols[3] = {{0.9f, 0.9f, 0.9f}, {0.25f, 0.45f, 0.65f}, {0.6f, 0.6f, 0.3f}};
         it.primitives.push_back(filled(torn_quad(l, h, 0.15 * h, r),
                                        jitter(cols[uniform_int(r, 0, 2)], r), 1.0f, false, 0.03f));
       }},
      {"small paper ball",
       [](ItemShape& it, Rng& r) {
         const double rad = uniform(r, 0.004, 0.008);
         it.primitives.push_back(
             filled(blob({0, 0}, rad, rad * 0.9, 0.2, r), kWhite, 1.0f, true, 0.03f));
         it.primitives.push_back(
             filled(blob({rad * 0.3, rad * 0.3}, rad * 0.5, rad * 0.35, 0.2, r, 8),
                    {0.6f, 0.6f, 0.62f}, 0.6f));
       }},
  };
  static const std::vector<Kind> stones = {
      {"single black pebble",
       [](ItemShape& it, Rng& r) {
         pebble(it, r, {0, 0}, uniform(r, 0.004, 0.009), jitter({0.11f, 0.11f, 0.12f}, r));
       }},
      {"single bright pebble",
       [](ItemShape& it, Rng& r) {
         pebble(it, r, {0, 0}, uniform(r, 0.004, 0.01), jitter({0.66f, 0.70f, 0.73f}, r));
       }},
      {"pebble cluster",
       [](ItemShape& it, Rng& r) {
         const int n = uniform_int(r, 4, 9);
         const double spread = uniform(r, 0.01, 0.022);
         for (int i = 0; i < n; ++i) {
           const float g = static_cast<float>(uniform(r, 0.15, 0.7));
           pebble(it, r, {uniform(r, -spread, spread), uniform(r, -spread, spread)},
                  uniform(r, 0.002, 0.005), jitter({g * 0.95f, g, g * 1.05f}, r));
         }
       }},
      {"grit",
       [](ItemShape& it, Rng& r) {
         cluster(
             it, r, 8, 20, uniform(r, 0.003, 0.008), 0.0005, 0.0014,
             [](Rng& q) {
               const float g = static_cast<float>(uniform(q, 0.2, 0.6));
               return cv::Vec3f(g * 0.85f, g * 0.95f, g);
             },
             0.3, true);
       }},
  };
  static const std::vector<Kind> street = {
      {"street dirt",
       [](ItemShape& it, Rng& r) {
         const double rad = uniform(r, 0.008, 0.022);
         const cv::Vec3f col = jitter({0.20f, 0.26f, 0.31f}, r, 0.15);
         for (int i = 0; i < 4; ++i)
           it.primitives.push_back(
               filled(blob({uniform(r, -rad, rad) * 0.5, uniform(r, -rad, rad) * 0.5},
                           rad * uniform(r, 0.4, 0.8), rad * uniform(r, 0.3, 0.6), 0.5, r),
                      col, static_cast<float>(uniform(r, 0.35, 0.6)), false, 0.35f));
         cluster(
             it, r, 5, 12, rad, 0.0006, 0.0015,
             [col](Rng& q) { return jitter(col * 0.7f, q, 0.2); }, 0.3, true);
       }},
      {"sand",
       [](ItemShape& it, Rng& r) {
         cluster(
             it, r, 25, 60, uniform(r, 0.008, 0.022), 0.0004, 0.0009,
             [](Rng& q) {
               return jitter({0.50f, 0.64f, 0.72f}, q, 0.15);
             },
             0.2, false);
       }},
      {"mud crumb",
       [](ItemShape& it, Rng& r) {
         const double rad = uniform(r, 0.004, 0.01);
         it.primitives.push_back(filled(blob({0, 0}, rad, rad * 0.75, 0.45, r),
                                        jitter({0.10f, 0.15f, 0.20f}, r), 1.0f, true, 0.2f));
       }},
  };
  switch (g) {
    case DirtGroup::kFood:
      return food;
    case DirtGroup::kFuzz:
      return fuzz;
    case DirtGroup::kLeaves:
      return leaves;
    case DirtGroup::kOffice:
      return office;
    case DirtGroup::kPaper1:
      return paper1;
    case DirtGroup::kPaper2:
      return paper2;
    case DirtGroup::kPaper3:
      return paper3;
    case DirtGroup::kStones:
      return stones;
    case DirtGroup::kStreetdirt:
      return street;
    case DirtGroup::kClean:
      break;
  }
  static const std::vector<Kind> none;
  return none;
}

}  // namespace

ItemShape make_item(DirtGroup group, std::mt19937_64& rng) {
  const auto& kinds = catalogue(group);
  ItemShape it;
  if (kinds.empty()) return it;
  const Kind& k = kinds[uniform_int(rng, 0, static_cast<int>(kinds.size()) - 1)];
  it.name = k.name;
  k.make(it, rng);
  // bounding box (polylines grow by half their width), recentre, clamp to 3 mm .. 6 cm
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const auto& p : it.primitives)
    for (const auto& q : p.points) {
      const double h = p.filled ? 0.0 : p.thickness_m / 2;
      x0 = std::min(x0, q.x - h);
      x1 = std::max(x1, q.x + h);
      y0 = std::min(y0, q.y - h);
      y1 = std::max(y1, q.y + h);
    }
  const cv::Point2d mid((x0 + x1) / 2, (y0 + y1) / 2);
  double scale = 1.0;
  const double longest = std::max(x1 - x0, y1 - y0);
  if (longest > 0.06) scale = 0.06 / longest;
  if (longest < 0.003) scale = 0.003 / longest;
  for (auto& p : it.primitives) {
    for (auto& q : p.points) q = (q - mid) * scale;
    p.thickness_m *= scale;
  }
  it.half_extent = cv::Point2d((x1 - x0) / 2 * scale, (y1 - y0) / 2 * scale);
  return it;
}

void paint_item(const ItemShape& item, cv::Point2d centre, double yaw, cv::Point2d origin,
                double res, unsigned char id, cv::Mat& albedo, cv::Mat& ids, std::mt19937_64& rng) {
  constexpr int kShift = 4;  // sub-texel precision of the OpenCV drawing functions
  const double c = std::cos(yaw), s = std::sin(yaw);
  auto to_texel = [&](cv::Point2d p) {
    const cv::Point2d w(centre.x + c * p.x - s * p.y, centre.y + s * p.x + c * p.y);
    return cv::Point2d((w.x - origin.x) / res - 0.5, (w.y - origin.y) / res - 0.5);
  };
  const double reach = std::hypot(item.half_extent.x, item.half_extent.y) / res + 6;
  const cv::Point2d ct = to_texel({0, 0});
  cv::Rect roi(static_cast<int>(std::floor(ct.x - reach)),
               static_cast<int>(std::floor(ct.y - reach)), static_cast<int>(2 * reach + 2),
               static_cast<int>(2 * reach + 2));
  roi &= cv::Rect(0, 0, albedo.cols, albedo.rows);
  if (roi.empty()) return;
  cv::Mat a = albedo(roi), id_roi = ids(roi);
  cv::Mat mask(roi.size(), CV_8U), alpha, noise(roi.size(), CV_32F);
  cv::RNG cvrng(rng());
  for (const auto& prim : item.primitives) {
    mask.setTo(0);
    std::vector<cv::Point> pts;
    for (const auto& q : prim.points) {
      const cv::Point2d t = to_texel(q) - cv::Point2d(roi.x, roi.y);
      pts.emplace_back(cvRound(t.x * (1 << kShift)), cvRound(t.y * (1 << kShift)));
    }
    float opacity = prim.opacity;
    if (prim.filled) {
      cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{pts}, 255, cv::LINE_AA, kShift);
    } else {
      const double w = prim.thickness_m / res;
      // thinner than a texel: a 1-texel line with proportionally lower coverage
      if (w < 1.0) opacity *= static_cast<float>(std::max(w, 0.15));
      cv::polylines(mask, std::vector<std::vector<cv::Point>>{pts}, false, 255,
                    std::max(1, static_cast<int>(std::lround(w))), cv::LINE_AA, kShift);
    }
    mask.convertTo(alpha, CV_32F, opacity / 255.0);
    if (prim.raised) {  // soft contact shadow, offset away from the main lights
      cv::Mat sh;
      cv::GaussianBlur(alpha, sh, cv::Size(0, 0), std::max(0.8, 0.0015 / res));
      const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 0.6, 0, 1, 0.8);
      cv::warpAffine(sh, sh, shift, sh.size());
      for (int r = 0; r < a.rows; ++r) {
        auto* ap = a.ptr<cv::Vec3f>(r);
        const float* sp = sh.ptr<float>(r);
        for (int k = 0; k < a.cols; ++k) ap[k] *= 1.0f - 0.35f * std::min(1.0f, sp[k]);
      }
    }
    cvrng.fill(noise, cv::RNG::NORMAL, 0.0, prim.grain);
    for (int r = 0; r < a.rows; ++r) {
      auto* ap = a.ptr<cv::Vec3f>(r);
      const float* al = alpha.ptr<float>(r);
      const float* n = noise.ptr<float>(r);
      unsigned char* ip = id_roi.ptr<unsigned char>(r);
      for (int k = 0; k < a.cols; ++k) {
        if (al[k] <= 0.0f) continue;
        const cv::Vec3f col = prim.colour * std::max(0.0f, 1.0f + n[k]);
        ap[k] = ap[k] * (1.0f - al[k]) + col * al[k];
        if (al[k] > 0.3f * opacity) ip[k] = id;
      }
    }
  }
}

}  // namespace dirtflow::stages::synth_detail
