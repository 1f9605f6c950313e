// Builds a small scene, writes it to memory, reads it back, and checks it,
// also through a read-only view and one ray.
#include <cstdio>

#include "lsvdag/build.h"
#include "lsvdag/format.h"
#include "lsvdag/io/mesh_io.h"
#include "lsvdag/view.h"
#if CONSUMER_GPU
#include "lsvdag/gpu.h"
#endif
#if CONSUMER_MPI
#include "lsvdag/mpi.h"
#endif

int main() {
  std::vector<std::array<uint32_t, 3>> voxels{{0, 0, 0}, {5, 6, 7}, {31, 31, 31}};
  auto source = lsvdag::makeVoxelListSource(5, voxels);
  if (!source) return std::fprintf(stderr, "%s\n", source.status().toString().c_str()), 1;
  auto built = lsvdag::buildDag(**source);
  if (!built) return std::fprintf(stderr, "%s\n", built.status().toString().c_str()), 1;
  auto bytes = lsvdag::encodeFile(built->dag, {{"producer", "lsvdag-consumer"}});
  if (!bytes) return std::fprintf(stderr, "%s\n", bytes.status().toString().c_str()), 1;
  auto back = lsvdag::decodeFile(bytes->data(), bytes->size());
  if (!back) return std::fprintf(stderr, "%s\n", back.status().toString().c_str()), 1;
  auto view = lsvdag::DagView::fromEncoded(*bytes);
  if (!view) return std::fprintf(stderr, "%s\n", view.status().toString().c_str()), 1;
  lsvdag::Ray ray;
  ray.origin = {5.5, 6.5, -3.0};
  ray.direction = {0, 0, 1};
  const lsvdag::RayHit hit = view->castRay(ray);
  const bool ok = lsvdag::voxelCount(back->dag) == 3 && lsvdag::contains(back->dag, 5, 6, 7) &&
                  !lsvdag::contains(back->dag, 5, 6, 6) && lsvdag::io::isMeshPath("a.obj") &&
                  view->contains(5, 6, 7) && !view->contains(5, 6, 6) && hit.hit &&
                  hit.cell[2] == 7 && hit.normal[2] == -1;
  bool gpuOk = true;
#if CONSUMER_GPU
  auto gpu = lsvdag::GpuRayCaster::create(*view);
  if (!gpu) return std::fprintf(stderr, "%s\n", gpu.status().toString().c_str()), 1;
  lsvdag::RayHit onGpu;
  const lsvdag::Status cast = gpu->castRays(&ray, 1, &onGpu);
  gpuOk = cast.isOk() && onGpu.hit && onGpu.cell == hit.cell && onGpu.t == hit.t;
  std::printf("lsvdag consumer: GPU (%s) %s\n", gpu->device().name.c_str(),
              gpuOk ? "ok" : "FAILED");
#endif
  bool mpiOk = true;
#if CONSUMER_MPI
  // The build through an MPI communicator: here MPI's singleton, one rank.
  MPI_Init(nullptr, nullptr);
  {
    lsvdag::MpiCommunicator comm;
    lsvdag::BuildOptions options;
    options.communicator = &comm;
    auto again = lsvdag::makeVoxelListSource(5, voxels);
    auto ranked = again ? lsvdag::buildDag(**again, options) : again.status();
    auto same = ranked ? lsvdag::encodeFile(ranked->dag, {{"producer", "lsvdag-consumer"}})
                       : ranked.status();
    mpiOk = same && *same == *bytes && ranked->stats.ranks == comm.size();
    std::printf("lsvdag consumer: MPI (%d rank) %s\n", comm.size(), mpiOk ? "ok" : "FAILED");
  }
  MPI_Finalize();
#endif
  std::printf("lsvdag consumer: %s (%zu bytes)\n", ok ? "ok" : "FAILED", bytes->size());
  return ok && gpuOk && mpiOk ? 0 : 1;
}
