// Writes tests/data/sample-knot.drc: a (2,3) torus knot swept by a circular
// tube, 384 x 24 quads = 18,432 triangles, positions quantized to 14 bits.
// The geometry is computed here, so the file carries no third-party licence.
//
//   lsvdag_make_sample_mesh [output.drc]
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "draco/compression/encode.h"
#include "draco/core/encoder_buffer.h"
#include "draco/mesh/mesh.h"

namespace {

constexpr int kAlong = 384;  // segments along the knot
constexpr int kAround = 24;  // segments around the tube
constexpr double kP = 2, kQ = 3;
constexpr double kTube = 0.4;
constexpr double kPi = 3.14159265358979323846;

struct Vec {
  double x, y, z;
};
Vec operator-(Vec a, Vec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec operator+(Vec a, Vec b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec operator*(double s, Vec a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(Vec a, Vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec cross(Vec a, Vec b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Vec normalize(Vec a) { return (1.0 / std::sqrt(dot(a, a))) * a; }

// The knot lies on a torus of radii 2 and 1.
Vec knot(double t) {
  const double r = 2 + std::cos(kQ * t);
  return {r * std::cos(kP * t), r * std::sin(kP * t), -std::sin(kQ * t)};
}

Vec tangent(double t) {
  const double r = 2 + std::cos(kQ * t);
  const double dr = -kQ * std::sin(kQ * t);
  return normalize({dr * std::cos(kP * t) - r * kP * std::sin(kP * t),
                    dr * std::sin(kP * t) + r * kP * std::cos(kP * t), -kQ * std::cos(kQ * t)});
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "sample-knot.drc";
  draco::Mesh mesh;
  const int vertices = kAlong * kAround;
  mesh.set_num_points(static_cast<uint32_t>(vertices));
  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
  const int att = mesh.AddAttribute(position, true, static_cast<uint32_t>(vertices));
  for (int i = 0; i < kAlong; ++i) {
    const double t = 2 * kPi * i / kAlong;
    const Vec c = knot(t);
    const Vec tan = tangent(t);
    // The direction from the torus' core circle to the knot is never along
    // the tangent, so it gives a frame without flips.
    const Vec core = {2 * std::cos(kP * t), 2 * std::sin(kP * t), 0};
    const Vec d = c - core;
    const Vec n = normalize(d - dot(d, tan) * tan);
    const Vec b = cross(tan, n);
    for (int j = 0; j < kAround; ++j) {
      const double a = 2 * kPi * j / kAround;
      const Vec p = c + kTube * (std::cos(a) * n + std::sin(a) * b);
      const float xyz[3] = {static_cast<float>(p.x), static_cast<float>(p.y),
                            static_cast<float>(p.z)};
      mesh.attribute(att)->SetAttributeValue(
          draco::AttributeValueIndex(static_cast<uint32_t>(i * kAround + j)), xyz);
    }
  }
  auto id = [](int i, int j) {
    return draco::PointIndex(static_cast<uint32_t>((i % kAlong) * kAround + (j % kAround)));
  };
  for (int i = 0; i < kAlong; ++i) {
    for (int j = 0; j < kAround; ++j) {
      mesh.AddFace({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.AddFace({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }

  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
  draco::EncoderBuffer buffer;
  const draco::Status s = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!s.ok()) {
    std::fprintf(stderr, "encoding failed: %s\n", s.error_msg());
    return 1;
  }
  std::ofstream file(out, std::ios::binary);
  file.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
  if (!file) {
    std::fprintf(stderr, "%s: write failed\n", out.c_str());
    return 1;
  }
  std::printf("%s: %u triangles, %d vertices, %zu bytes\n", out.c_str(), mesh.num_faces(), vertices,
              buffer.size());
  return 0;
}
