// io::readMesh(): maps the file and hands its bytes to the reader of its
// format (mesh_formats.h).
#include <algorithm>
#include <cctype>
#include <deque>
#include <exception>
#include <new>
#include <string>
#include <utility>

#include "core/mapped_file.h"
#include "core/text.h"
#include "io/mesh/gltf.h"
#include "io/mesh/mesh_formats.h"
#include "lsvdag/io/mesh_io.h"

namespace lsvdag::io {
namespace {

std::string lowerExtension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// A URI reference's percent-escapes decoded (RFC 3986); false on a bad one.
bool percentDecode(const std::string& uri, std::string* out) {
  out->clear();
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] != '%') {
      out->push_back(uri[i]);
      continue;
    }
    if (i + 2 >= uri.size() || !std::isxdigit(static_cast<unsigned char>(uri[i + 1])) ||
        !std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      return false;
    }
    out->push_back(static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16)));
    i += 2;
  }
  return true;
}

// A glTF file's external buffers, as files relative to its folder, mapped
// for as long as this lives.
class GltfFiles {
 public:
  explicit GltfFiles(const std::string& path) : path_(path) {
    const size_t slash = path.find_last_of('/');
    folder_ = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  }

  Result<detail::ByteSpan> load(const std::string& uri) {
    const std::string shown = detail::quoted(uri, 200);
    std::string file;
    if (uri.find("://") != std::string::npos || uri.rfind("file:", 0) == 0) {
      return unsupportedFormat(path_ + ": the buffer URI " + shown +
                               " is not a relative file name; the glTF reader reads files beside "
                               "the .gltf");
    }
    if (!percentDecode(uri, &file) || file.empty() || file.find('\0') != std::string::npos) {
      return invalidInput(path_ + ": the buffer URI " + shown + " is not a valid file name");
    }
    const std::string full = file[0] == '/' ? file : folder_ + file;
    Result<detail::MappedFile> mapped = detail::MappedFile::open(full);
    if (!mapped) {
      return Status(mapped.status().code(), path_ + ": cannot read its buffer file " + shown +
                                                " (" + mapped.status().message() + ")");
    }
    files_.push_back(std::move(*mapped));
    return detail::ByteSpan{files_.back().chars(), files_.back().size()};
  }

 private:
  std::string path_, folder_;
  std::deque<detail::MappedFile> files_;
};

}  // namespace

bool isMeshPath(const std::string& path) {
  const std::string ext = lowerExtension(path);
  return ext == "obj" || ext == "ply" || ext == "stl" || ext == "drc" || ext == "gltf" ||
         ext == "glb";
}

Result<TriangleMesh> readMesh(const std::string& path) {
  LSVDAG_ASSIGN_OR_RETURN(MeshFile file, readMeshFile(path));
  return std::move(file.mesh);
}

Result<MeshFile> readMeshFile(const std::string& path) {
  if (!isMeshPath(path)) {
    return invalidArgument(path +
                           ": unknown mesh extension (expected .obj, .ply, .stl, .drc, .gltf or "
                           ".glb)");
  }
  const std::string ext = lowerExtension(path);
  LSVDAG_ASSIGN_OR_RETURN(const detail::MappedFile file, detail::MappedFile::open(path));
  if (file.empty()) return invalidInput(path + ": the file is empty");
  const char* data = file.chars();
  const size_t size = file.size();
  Result<TriangleMesh> mesh = invalidInput(path + ": not read");
  MeshFile out;
  try {
    if (ext == "stl") {
      mesh = detail::readStl(data, size, path);
    } else if (ext == "obj") {
      mesh = detail::decodeObj(data, size, path);
    } else if (ext == "ply") {
      mesh = detail::decodePly(data, size, path);
    } else if (ext == "gltf" || ext == "glb") {
      GltfFiles files(path);
      Result<detail::GltfMesh> gltf =
          detail::decodeGltf(data, size, ext == "glb", path,
                             [&files](const std::string& uri) { return files.load(uri); });
      if (!gltf) return gltf.status();
      out.metadata[kMetaSourceMeshes] = std::to_string(gltf->meshes);
      out.metadata[kMetaSourceInstances] = std::to_string(gltf->instances);
      out.metadata[kMetaSourceTriangles] = std::to_string(gltf->triangles);
      out.notes = std::move(gltf->notes);
      mesh = std::move(gltf->mesh);
    } else {
      mesh = detail::decodeDrc(data, size, path);
    }
  } catch (const std::bad_alloc&) {
    return outOfRange(path + ": out of memory while reading the mesh");
  } catch (const std::exception& e) {
    return invalidInput(path + ": the mesh reader failed: " + e.what());
  }
  if (!mesh.isOk()) return mesh.status();
  const Status s = checkMesh(*mesh);
  if (!s.isOk()) return Status(s.code(), path + ": " + s.message());
  out.mesh = std::move(*mesh);
  return out;
}

}  // namespace lsvdag::io
