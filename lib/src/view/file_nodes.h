// The svdag node words a view serves from a file: mapped (a raw NODE
// section), decoded (zstd) or in an owned copy of the file, with the word
// range of each height from the file's level table.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "format/compact/cursor.h"
#include "format/svdag/cursor.h"
#include "format/svdag/layout.h"
#include "lsvdag/dag.h"
#include "lsvdag/status.h"

namespace lsvdag::detail {

struct FileNodes {
  FileNodes() = default;
  FileNodes(const FileNodes&) = delete;
  FileNodes& operator=(const FileNodes&) = delete;
  ~FileNodes();

  /// Checks the file's header, table of contents, GRID, LVLS and META
  /// (decodeFileInfo()) and sets up the words of the heights levels down to
  /// max(lod + 1, 2): in place for a raw NODE section, decoded for zstd.
  /// `data` must stay valid (the mapping or `file`).
  Status init(const uint8_t* data, size_t size, const std::string& name, int lod);

  svdag::Cursor cursor() const { return svdag::Cursor(&nodes, levels); }
  compact::Cursor compactCursor() const { return compact::Cursor(&compactNodes, levels); }

  void* map = nullptr;  // the whole file, for openFile()
  size_t mapSize = 0;
  std::vector<uint8_t> file;          // an owned encoded file (fromEncoded)
  std::vector<uint8_t> decoded;       // node words decoded from a zstd NODE section
  std::vector<uint8_t> crossDecoded;  // XCRL decoded from zstd
  uint64_t wordCount = 0;             // words served: heights levels down to max(finestLod + 1, 2)
  bool rawNodes = false;              // words point into the encoded file (raw NODE section)
  int levels = 0;
  int finestLod = 0;
  uint64_t voxels = 0;
  GridTransform transform;
  // The words served and the range of each height; empty for the heights not
  // served, so no pointer into them is accepted.
  svdag::NodeWords nodes;
  // The same for a compact encoding (XNOD), with each height's parameters.
  NodeEncoding encoding = NodeEncoding::kSvdag;
  compact::NodeBytes compactNodes;
  // The level table's rows of the heights served, top-down, and the XCRL
  // bytes (null without): what DagView::nodeSection() hands out.
  std::vector<LevelInfo> rows;
  const uint8_t* crossBytes = nullptr;
  uint64_t crossSize = 0;
};

}  // namespace lsvdag::detail
