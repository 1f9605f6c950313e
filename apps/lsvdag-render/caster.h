// lsvdag-render's ray casting: on the CPU (DagView::castRays) or, with
// --gpu, through lsvdag::gpu. The tool's GPU conditionals are all here.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

#include "lsvdag/status.h"
#include "lsvdag/view.h"
#if LSVDAG_RENDER_GPU
#include "lsvdag/gpu.h"
#endif

namespace lsvdag::render {

class Caster {
 public:
  /// Casts in `view` (which must outlive the caster), on the GPU when `gpu`
  /// (device `device`, -1 for the default one). Errors name `path`.
  static Result<Caster> make(const DagView& view, bool gpu, int device, const std::string& path);

  /// DagView::castRays(), or the GPU's; errors name the scene's path.
  Status cast(const Ray* rays, size_t count, RayHit* hits, const RayCastOptions& options);
  /// "cpu", or the GPU's name.
  std::string deviceName() const;

 private:
  const DagView* view_ = nullptr;
  std::string path_;
#if LSVDAG_RENDER_GPU
  std::optional<GpuRayCaster> gpu_;
#endif
};

/// --gpu-list: prints the devices lsvdag::gpu can use, one per line; the
/// exit status.
int listGpus(const std::string& program);

/// The usage error of --gpu with --gpu-device `device` (-1: not given), or ""
/// when there is none: --gpu in a tool built without lsvdag::gpu, or a device
/// index past the devices.
std::string gpuUsageError(bool gpu, int device);

}  // namespace lsvdag::render
