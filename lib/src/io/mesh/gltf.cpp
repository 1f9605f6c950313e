// glTF scenes through Draco's scene io (gltf.h): the sanitized copy that
// planGltf() writes is decoded by draco::ReadSceneFromFile() and each mesh
// instance placed with its node's global transform.
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "draco/compression/decode.h"
#include "draco/core/decoder_buffer.h"
#include "draco/io/scene_io.h"
#include "draco/mesh/mesh.h"
#include "draco/scene/scene.h"
#include "draco/scene/scene_utils.h"
#include "io/mesh/gltf.h"
#include "io/mesh/mesh_formats.h"

namespace lsvdag::detail {
namespace {

// A temporary .glb file, removed when this goes.
class TempGlb {
 public:
  ~TempGlb() {
    if (!path_.empty()) ::unlink(path_.c_str());
  }

  Status write(const std::vector<char>& bytes, const std::string& name) {
    std::error_code ec;
    std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
    if (ec) dir = "/tmp";
    std::string pattern = (dir / "lsvdag-gltf-XXXXXX.glb").string();
    const int fd = ::mkstemps(pattern.data(), 4);
    if (fd < 0) {
      return ioError(name + ": cannot create a temporary file in " + dir.string() +
                     " for the glTF decoder: " + std::strerror(errno));
    }
    path_ = pattern;
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int err = n < 0 ? errno : ENOSPC;
        ::close(fd);
        return ioError(name + ": cannot write the temporary file " + path_ +
                       " for the glTF decoder: " + std::strerror(err));
      }
      done += size_t(n);
    }
    if (::close(fd) != 0) {
      return ioError(name + ": cannot write the temporary file " + path_ +
                     " for the glTF decoder: " + std::strerror(errno));
    }
    return Status::ok();
  }

  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Decodes a compressed primitive's bitstream alone and checks it against its
// accessors, before Draco's glTF decoder copies that many values out of it.
Status checkDracoPrimitive(const std::vector<char>& glb, const GltfDracoPrimitive& d,
                           const std::string& name) {
  draco::DecoderBuffer buffer;
  buffer.Init(glb.data() + d.offset, d.size);
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  const std::string where = name + ": " + d.where;
  if (!decoded.ok()) {
    return invalidInput(where +
                        ": cannot decode its Draco data: " + decoded.status().error_msg_string());
  }
  const std::unique_ptr<draco::Mesh> mesh = std::move(decoded).value();
  if (!mesh) return invalidInput(where + ": cannot decode its Draco data");
  const draco::PointAttribute* pos = mesh->GetAttributeByUniqueId(d.positionId);
  if (pos == nullptr || pos->num_components() != 3) {
    return invalidInput(where + ": its Draco data has no 3D attribute of id " +
                        std::to_string(d.positionId) + " for POSITION");
  }
  if (mesh->num_points() != d.vertices) {
    return invalidInput(where + ": its Draco data has " + std::to_string(mesh->num_points()) +
                        " points but its POSITION accessor counts " + std::to_string(d.vertices));
  }
  if (uint64_t(mesh->num_faces()) * 3 != d.indexCount) {
    return invalidInput(where + ": its Draco data has " + std::to_string(mesh->num_faces()) +
                        " triangles but its indices accessor counts " +
                        std::to_string(d.indexCount) + " indices");
  }
  return Status::ok();
}

}  // namespace

Result<GltfMesh> decodeGltf(const char* data, size_t size, bool glb, const std::string& name,
                            const GltfUriLoader& load) {
  LSVDAG_ASSIGN_OR_RETURN(GltfPlan plan, planGltf(data, size, glb, name, load));
  for (const GltfDracoPrimitive& d : plan.draco) {
    LSVDAG_RETURN_IF_ERROR(checkDracoPrimitive(plan.glb, d, name));
  }
  std::unique_ptr<draco::Scene> scene;
  {
    TempGlb file;
    LSVDAG_RETURN_IF_ERROR(file.write(plan.glb, name));
    auto read = draco::ReadSceneFromFile(file.path());
    if (!read.ok()) {
      return invalidInput(name +
                          ": Draco's glTF decoder failed: " + read.status().error_msg_string());
    }
    scene = std::move(read).value();
  }
  if (!scene) return invalidInput(name + ": Draco's glTF decoder gave no scene");

  const auto instances = draco::SceneUtils::ComputeAllInstances(*scene);
  if (instances.size() != plan.placedPrimitives) {
    return invalidInput(name + ": Draco's glTF decoder placed " + std::to_string(instances.size()) +
                        " primitives where the file places " +
                        std::to_string(plan.placedPrimitives));
  }
  GltfMesh out;
  TriangleMesh& mesh = out.mesh;
  mesh.positions.reserve(3 * plan.vertices);
  mesh.indices.reserve(3 * plan.triangles);
  // Each base mesh once; its placed copies transformed.
  std::vector<std::unique_ptr<TriangleMesh>> base(size_t(scene->NumMeshes()));
  for (draco::MeshInstanceIndex i(0); i.value() < instances.size(); ++i) {
    const draco::SceneUtils::MeshInstance& inst = instances[i];
    const size_t m = inst.mesh_index.value();
    if (m >= base.size()) return invalidInput(name + ": Draco's glTF decoder lost a mesh");
    if (!base[m]) {
      LSVDAG_ASSIGN_OR_RETURN(TriangleMesh part,
                              meshFromDraco(name, scene->GetMesh(inst.mesh_index)));
      base[m] = std::make_unique<TriangleMesh>(std::move(part));
    }
    const TriangleMesh& part = *base[m];
    const auto& t = inst.transform;
    const size_t first = mesh.vertexCount();
    if (first + part.vertexCount() >= UINT32_MAX) {
      return outOfRange(name + ": more vertices than the mesh reader supports");
    }
    for (size_t v = 0; v < part.vertexCount(); ++v) {
      const double p[3] = {part.positions[3 * v], part.positions[3 * v + 1],
                           part.positions[3 * v + 2]};
      for (int r = 0; r < 3; ++r) {
        mesh.positions.push_back(
            static_cast<float>(t(r, 0) * p[0] + t(r, 1) * p[1] + t(r, 2) * p[2] + t(r, 3)));
      }
    }
    for (const uint32_t k : part.indices) mesh.indices.push_back(uint32_t(first + k));
  }
  if (mesh.triangleCount() != plan.triangles) {
    return invalidInput(name + ": Draco's glTF decoder gave " +
                        std::to_string(mesh.triangleCount()) + " triangles where the file holds " +
                        std::to_string(plan.triangles));
  }
  out.meshes = plan.meshes;
  out.instances = plan.instances;
  out.triangles = plan.triangles;
  out.notes = std::move(plan.notes);
  return out;
}

}  // namespace lsvdag::detail
