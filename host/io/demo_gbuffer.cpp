// The demo geometry behind `clshade render`, ray cast on the host: a checkered ground square,
// analytic spheres and two tessellated UV spheres, one with flat facet normals and one with
// smooth (interpolated vertex) normals, to show what the normals alone do to the shading.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "clshade/demo.hpp"
#include "clshade/errors.hpp"

namespace clshade {
namespace {

// Indices into the material table of scenes/default.json; the two files must agree.
enum DemoMaterial : std::uint32_t {
  kGroundLight = 0,
  kGroundDark = 1,
  kMatteClay = 2,
  kPolishedGold = 3,
  kGreenPlastic = 4,
  kGlow = 5,
  kFacetedFlat = 6,
  kFacetedSmooth = 7,
};

struct V3 {
  double x, y, z;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double length(V3 a) { return std::sqrt(dot(a, a)); }
V3 normalize(V3 a) { return (1.0 / length(a)) * a; }

constexpr double kPi = 3.14159265358979323846;
constexpr double kEpsilon = 1e-6;
const V3 kTarget{0.0, 0.8, 0.0};
constexpr double kVerticalFovDegrees = 45.0;
constexpr double kGroundHalfSize = 8.0;

struct Sphere {
  V3 center;
  double radius;
  std::uint32_t material;
};

const Sphere kSpheres[] = {
    {{0.0, 1.0, -1.5}, 1.0, kPolishedGold},
    {{-2.4, 0.8, -0.8}, 0.8, kMatteClay},
    {{2.4, 0.8, -0.8}, 0.8, kGreenPlastic},
    {{0.0, 0.3, 2.4}, 0.3, kGlow},
};

constexpr int kSlices = 12;  // around the vertical axis
constexpr int kStacks = 8;   // pole to pole
constexpr double kTessRadius = 0.6;
const V3 kFlatCenter{-1.1, 0.6, 1.0};
const V3 kSmoothCenter{1.1, 0.6, 1.0};

struct Triangle {
  V3 v[3];
  V3 n[3];  // unit vertex normals, for smooth shading
  V3 facet_normal;
};

struct Mesh {
  V3 center;
  double radius;  // bounds every facet: the vertices lie on this sphere
  bool smooth;
  std::uint32_t material;
  std::vector<Triangle> triangles;
};

Mesh uv_sphere(V3 center, double radius, bool smooth, std::uint32_t material) {
  Mesh mesh{center, radius, smooth, material, {}};
  auto vertex = [&](int stack, int slice) {
    const double theta = kPi * stack / kStacks;
    const double phi = 2.0 * kPi * slice / kSlices;
    const V3 unit{std::sin(theta) * std::cos(phi), std::cos(theta),
                  std::sin(theta) * std::sin(phi)};
    return unit;
  };
  for (int i = 0; i < kStacks; ++i) {
    for (int j = 0; j < kSlices; ++j) {
      const V3 a = vertex(i, j), b = vertex(i, j + 1), c = vertex(i + 1, j + 1),
               d = vertex(i + 1, j);
      // The quad's corners lie on two parallel circles, so it is planar; the diagonals'
      // cross product gives one normal for both of its triangles.
      V3 facet = normalize(cross(c - a, d - b));
      if (dot(facet, a + b + c + d) < 0.0) facet = -1.0 * facet;
      auto add = [&](V3 p, V3 q, V3 r) {
        mesh.triangles.push_back(Triangle{
            {center + radius * p, center + radius * q, center + radius * r}, {p, q, r}, facet});
      };
      if (i > 0) add(a, b, c);            // a == b at the north pole
      if (i < kStacks - 1) add(a, c, d);  // c == d at the south pole
    }
  }
  return mesh;
}

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  V3 normal{0.0, 0.0, 0.0};
  std::uint32_t material = 0;
};

bool hit_sphere(V3 origin, V3 dir, V3 center, double radius, double* t_out) {
  const V3 oc = origin - center;
  const double b = dot(oc, dir);
  const double c = dot(oc, oc) - radius * radius;
  const double disc = b * b - c;
  if (disc < 0.0) return false;
  const double root = std::sqrt(disc);
  double t = -b - root;
  if (t <= kEpsilon) t = -b + root;
  if (t <= kEpsilon) return false;
  *t_out = t;
  return true;
}

void trace_mesh(const Mesh& mesh, V3 origin, V3 dir, Hit* hit) {
  double t_bound;
  if (!hit_sphere(origin, dir, mesh.center, mesh.radius + kEpsilon, &t_bound)) return;
  for (const Triangle& tri : mesh.triangles) {
    // Moeller-Trumbore.
    const V3 e1 = tri.v[1] - tri.v[0];
    const V3 e2 = tri.v[2] - tri.v[0];
    const V3 p = cross(dir, e2);
    const double det = dot(e1, p);
    if (std::fabs(det) < 1e-12) continue;
    const double inv = 1.0 / det;
    const V3 s = origin - tri.v[0];
    const double u = dot(s, p) * inv;
    if (u < 0.0 || u > 1.0) continue;
    const V3 q = cross(s, e1);
    const double v = dot(dir, q) * inv;
    if (v < 0.0 || u + v > 1.0) continue;
    const double t = dot(e2, q) * inv;
    if (t <= kEpsilon || t >= hit->t) continue;
    hit->t = t;
    hit->material = mesh.material;
    hit->normal = mesh.smooth ? normalize((1.0 - u - v) * tri.n[0] + u * tri.n[1] + v * tri.n[2])
                              : tri.facet_normal;
  }
}

}  // namespace

GBuffer render_demo_gbuffer(int width, int height, const Vec3& eye_in) {
  if (width <= 0 || height <= 0) {
    throw InputError("demo G-buffer: size " + std::to_string(width) + "x" + std::to_string(height) +
                     " is empty");
  }
  const std::uint64_t pixels =
      static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  if (pixels > (std::uint64_t{1} << 31)) {
    throw InputError("demo G-buffer: size " + std::to_string(width) + "x" + std::to_string(height) +
                     " is more than 2^31 samples");
  }
  const V3 eye{eye_in[0], eye_in[1], eye_in[2]};
  if (!std::isfinite(eye.x) || !std::isfinite(eye.y) || !std::isfinite(eye.z)) {
    throw InputError("demo G-buffer: the eye is not finite");
  }
  const V3 to_target = kTarget - eye;
  if (length(to_target) < 1e-6) {
    throw InputError("demo G-buffer: the eye is at the camera target (0, 0.8, 0)");
  }
  const V3 forward = normalize(to_target);
  V3 right = cross(forward, V3{0.0, 1.0, 0.0});
  // Looking straight up or down: any horizontal right vector will do.
  right = length(right) < 1e-9 ? V3{1.0, 0.0, 0.0} : normalize(right);
  const V3 up = cross(right, forward);
  const double tan_half = std::tan(kVerticalFovDegrees * kPi / 360.0);
  const double aspect = static_cast<double>(width) / height;

  const Mesh meshes[] = {uv_sphere(kFlatCenter, kTessRadius, false, kFacetedFlat),
                         uv_sphere(kSmoothCenter, kTessRadius, true, kFacetedSmooth)};

  GBuffer g;
  g.width = width;
  g.height = height;
  SampleBuffer& s = g.samples;
  const std::size_t n = static_cast<std::size_t>(pixels);
  for (auto* plane : {&s.px, &s.py, &s.pz, &s.nx, &s.ny, &s.nz}) plane->assign(n, 0.0f);
  s.material.assign(n, 0);
  s.mask.assign(n, 0);

  for (int y = 0; y < height; ++y) {
    const double sy = (1.0 - 2.0 * (y + 0.5) / height) * tan_half;
    for (int x = 0; x < width; ++x) {
      const double sx = (2.0 * (x + 0.5) / width - 1.0) * tan_half * aspect;
      const V3 dir = normalize(forward + sx * right + sy * up);

      Hit hit;
      if (std::fabs(dir.y) > 1e-12) {
        const double t = -eye.y / dir.y;
        const V3 p = eye + t * dir;
        if (t > kEpsilon && std::fabs(p.x) <= kGroundHalfSize &&
            std::fabs(p.z) <= kGroundHalfSize) {
          hit.t = t;
          hit.normal = {0.0, 1.0, 0.0};
          const auto checker = static_cast<long>(std::floor(p.x) + std::floor(p.z));
          hit.material = (checker & 1) ? kGroundDark : kGroundLight;
        }
      }
      for (const Sphere& sphere : kSpheres) {
        double t;
        if (hit_sphere(eye, dir, sphere.center, sphere.radius, &t) && t < hit.t) {
          hit.t = t;
          hit.normal = normalize(eye + t * dir - sphere.center);
          hit.material = sphere.material;
        }
      }
      for (const Mesh& mesh : meshes) trace_mesh(mesh, eye, dir, &hit);
      if (!std::isfinite(hit.t)) continue;

      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      const V3 p = eye + hit.t * dir;
      s.px[i] = static_cast<float>(p.x);
      s.py[i] = static_cast<float>(p.y);
      s.pz[i] = static_cast<float>(p.z);
      s.nx[i] = static_cast<float>(hit.normal.x);
      s.ny[i] = static_cast<float>(hit.normal.y);
      s.nz[i] = static_cast<float>(hit.normal.z);
      s.material[i] = hit.material;
      s.mask[i] = 1;
    }
  }
  return g;
}

}  // namespace clshade
