#include "caster.h"

#include <iostream>
#include <utility>
#include <vector>

#include "app_support.h"

namespace lsvdag::render {

Result<Caster> Caster::make(const DagView& view, bool gpu, int device, const std::string& path) {
  Caster c;
  c.view_ = &view;
  c.path_ = path;
#if LSVDAG_RENDER_GPU
  if (gpu) {
    GpuOptions g;
    g.device = device;
    Result<GpuRayCaster> caster = GpuRayCaster::create(view, g);
    if (!caster) return Status(caster.status().code(), path + ": " + caster.status().message());
    c.gpu_.emplace(std::move(caster).value());
  }
#else
  static_cast<void>(gpu);
  static_cast<void>(device);
#endif
  return c;
}

Status Caster::cast(const Ray* rays, size_t count, RayHit* hits, const RayCastOptions& options) {
#if LSVDAG_RENDER_GPU
  if (gpu_) {
    const Status s = gpu_->castRays(rays, count, hits, options);
    return s.isOk() ? s : Status(s.code(), path_ + ": " + s.message());
  }
#endif
  view_->castRays(rays, count, hits, options);
  return Status::ok();
}

std::string Caster::deviceName() const {
#if LSVDAG_RENDER_GPU
  if (gpu_) return gpu_->device().name;
#endif
  return "cpu";
}

int listGpus(const std::string& program) {
#if LSVDAG_RENDER_GPU
  Result<std::vector<GpuDevice>> devices = gpuDevices();
  if (!devices) return app::fail(program, devices.status());
  if (devices->empty()) {
    std::cerr << program << ": no Vulkan device with double-precision floats and 64-bit integers "
              << "in shaders\n";
    return app::kExitFailure;
  }
  for (const GpuDevice& d : *devices) {
    std::cout << d.index << ": " << d.name << (d.software ? " (software)" : "") << ", Vulkan "
              << d.driver << ", buffers up to " << d.maxBufferBytes << " bytes\n";
  }
  return app::kExitOk;
#else
  std::cerr << program << ": built without lsvdag::gpu (libvulkan-dev and glslang-tools)\n";
  return app::kExitFailure;
#endif
}

std::string gpuUsageError(bool gpu, int device) {
  if (!gpu) return "";
#if LSVDAG_RENDER_GPU
  if (device >= 0) {
    // An index past the devices is a value out of range: a usage error.
    Result<std::vector<GpuDevice>> devices = gpuDevices();
    if (devices && device >= static_cast<int>(devices->size())) {
      return "--gpu-device " + std::to_string(device) + ": there are " +
             std::to_string(devices->size()) + " usable devices (lsvdag-render --gpu-list)";
    }
  }
  return "";
#else
  static_cast<void>(device);
  return "--gpu: this lsvdag-render was built without lsvdag::gpu (it needs Vulkan's headers, "
         "libvulkan-dev, and glslangValidator, glslang-tools)";
#endif
}

}  // namespace lsvdag::render
