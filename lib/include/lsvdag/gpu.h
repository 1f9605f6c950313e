// Ray casting on a GPU: the reference compute shaders (lib/shaders/, one
// per node encoding) run through Vulkan over a view's node section, uploaded
// unchanged. Headless: no window, no display. On a machine without a GPU it
// runs on Mesa's software driver (lavapipe). docs/gpu.md explains the
// shaders and how an engine binds them.
//
//   auto view = lsvdag::DagView::openFile("scene.lsvdag");
//   auto gpu = lsvdag::GpuRayCaster::create(*view);
//   if (!gpu) { ... gpu.status().message() ... }
//   lsvdag::Status s = gpu->castRays(rays.data(), rays.size(), hits.data(), options);
//
// The hits equal DagView::castRays()'s: hit, lod, cell, normal, node,
// shadowed and t (the walk runs in double precision with the same operations).
// Part of lsvdag::gpu, built when Vulkan's headers and glslangValidator are
// found (LSVDAG_BUILD_GPU).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lsvdag/api.h"
#include "lsvdag/status.h"
#include "lsvdag/view.h"

namespace lsvdag {

/// A Vulkan device that can run the shaders.
struct GpuDevice {
  /// Index in gpuDevices(), as GpuOptions::device takes it.
  int index = 0;
  std::string name;    // "NVIDIA H100", "llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string driver;  // "NVIDIA 550.54", "Mesa 22.3.6"
  /// A CPU implementation (lavapipe), not a GPU.
  bool software = false;
  /// Bytes one storage buffer may hold (maxStorageBufferRange): the largest
  /// node section the device takes.
  uint64_t maxBufferBytes = 0;
};

/// The devices with a compute queue, double-precision floats and 64-bit
/// integers in shaders. Fails with kUnsupportedFormat when there is no Vulkan
/// implementation (no driver installed) and kIoError when Vulkan fails.
LSVDAG_API Result<std::vector<GpuDevice>> gpuDevices();

struct GpuOptions {
  /// The device's index in gpuDevices(); -1: the first GPU, else the first
  /// software device.
  int device = -1;
  /// Rays per dispatch (each dispatch's rays and hits are staged in buffers
  /// of 112 bytes per ray); at most what the device's buffers allow.
  size_t raysPerDispatch = size_t{1} << 18;
};

/// A view's node section on a device, with the pipeline of its encoding.
/// Movable, not copyable; not for concurrent use (one per thread).
class LSVDAG_API GpuRayCaster {
 public:
  /// Uploads `view`'s node section (DagView::nodeSection()) and builds the
  /// pipeline of its encoding. The caster keeps its own copy of the section
  /// on the device: the view may go before the caster. Fails with kInvalidArgument for a view of
  /// a Dag or bad options, kOutOfRange when the section is larger than the
  /// device's buffers, kUnsupportedFormat without a usable device, kIoError
  /// when Vulkan fails.
  static Result<GpuRayCaster> create(const DagView& view, const GpuOptions& options = {});

  GpuRayCaster(GpuRayCaster&&) noexcept;
  GpuRayCaster& operator=(GpuRayCaster&&) noexcept;
  ~GpuRayCaster();

  const GpuDevice& device() const;
  /// The encoding whose shader runs.
  NodeEncoding encoding() const;

  /// DagView::castRays() on the device: hits[i] of rays[i], at options.lod
  /// (clamped to the view's lods as there), with options.nodeHeight and
  /// options.shadows; options.threads is not used. Fails with kIoError when
  /// the device fails (device lost, out of memory); count 0 does nothing.
  Status castRays(const Ray* rays, size_t count, RayHit* hits, const RayCastOptions& options = {});

  /// Seconds of the last castRays() call: the rays' copies into the
  /// device's buffers, the dispatches, and the hits read back.
  double lastSeconds() const;

 private:
  struct Impl;
  explicit GpuRayCaster(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace lsvdag
