// Writes the golden files of format-spec/golden/: valid files that every
// reader must decode (v1.0/) and invalid files that every reader must refuse
// (invalid/), each with a sidecar text file of what to expect. Not run by the
// test suite, which reads the committed files; see format-spec/golden/README.md.
//
//   lsvdag-make-golden <format-spec/golden>
#include <zstd.h>

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "lsvdag/format.h"
#include "support/raw_file.h"
#include "support/scenes.h"

namespace {

using namespace lsvdag;
using namespace lsvdag::test;

std::string g_root;
int g_failures = 0;

void writeFileOrDie(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::cerr << "cannot write " << path << "\n";
    std::exit(1);
  }
}

void writeBinary(const std::string& path, const std::vector<uint8_t>& bytes) {
  writeFileOrDie(path, std::string(bytes.begin(), bytes.end()));
}

std::string hex64(uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

std::vector<uint8_t> encodeOrDie(const Dag& dag, const Metadata& meta, const WriteOptions& opt) {
  Result<std::vector<uint8_t>> r = encodeFile(dag, meta, opt);
  if (!r) {
    std::cerr << "encode failed: " << r.status().toString() << "\n";
    std::exit(1);
  }
  return std::move(r).value();
}

// ---------------------------------------------------------------------------
// Valid files

void writeValid(const std::string& name, const std::string& description, int levels,
                const std::vector<Voxel>& voxels, const std::vector<uint8_t>& bytes,
                const char* compression, const std::string& folder = "v1.0") {
  const std::string base = g_root + "/" + folder + "/" + name;
  writeBinary(base + ".lsvdag", bytes);
  Result<FileContents> back = decodeFile(bytes.data(), bytes.size(), name);
  if (!back) {
    std::cerr << name << ": does not decode: " << back.status().toString() << "\n";
    ++g_failures;
    return;
  }
  std::ostringstream t;
  t << "# " << name << ".lsvdag: " << description << "\n";
  t << "# Expected contents; see ../README.md for the meaning of each line.\n";
  t << "levels " << levels << "\n";
  t << "voxels " << sortedVoxels(back->dag).size() << "\n";
  t << "coords_xxh64 " << hex64(coordinateHash(voxels)) << "\n";
  t << "compression " << compression << "\n";
  if (back->info.encoding != NodeEncoding::kSvdag) {
    t << "encoding " << encodingName(back->info.encoding) << "\n";
  }
  t << "file_bytes " << bytes.size() << "\n";
  if (std::string(compression) == "zstd") t << "zstd_version " << ZSTD_versionNumber() << "\n";
  for (int h = levels; h >= 2; --h) t << "nodes " << h << " " << back->info.nodeCount(h) << "\n";
  for (const auto& [k, v] : back->info.metadata) t << "metadata " << k << "=" << v << "\n";
  if (voxels.size() <= 16) {
    std::vector<Voxel> sorted = voxels;
    std::sort(sorted.begin(), sorted.end());
    for (const Voxel& v : sorted) t << "voxel " << v[0] << " " << v[1] << " " << v[2] << "\n";
  }
  writeFileOrDie(base + ".txt", t.str());
  std::cout << folder << "/" << name << ".lsvdag  " << bytes.size() << " bytes\n";
}

// The producer names the version of the file's features (1.0 for svdag files).
Metadata goldenMeta(const std::string& source, FormatVersion version = kFormatFeatureSvdagNodes) {
  return {
      {kMetaProducer, "lsvdag-make-golden (liblsvdag format " + formatVersionString(version) + ")"},
      {kMetaSource, source}};
}

// A valid file of `dag` (holding `voxels`) in a compact encoding, raw or
// with XNOD in zstd (level 19), in the folder of the encoding's version.
void writeCompact(const std::string& name, const std::string& description,
                  const std::vector<Voxel>& voxels, const Dag& dag, const std::string& source,
                  NodeEncoding encoding, bool zstd) {
  const bool cross =
      encoding == NodeEncoding::kCompactCross || encoding == NodeEncoding::kSymmetricCross;
  const FormatVersion version = cross ? kFormatFeatureCrossLevel : kFormatFeatureCompactNodes;
  WriteOptions opt;
  opt.encoding = encoding;
  if (zstd) {
    opt.nodeCompression = SectionCompression::kZstd;
    opt.zstdLevel = 19;
  }
  writeValid(name, description, dag.levels, voxels,
             encodeOrDie(dag, goldenMeta(source, version), opt), zstd ? "zstd" : "raw",
             "v" + formatVersionString(version));
}

// ---------------------------------------------------------------------------
// Invalid files

struct Invalid {
  std::string name;
  std::string why;
  std::string code;        // statusCodeName()
  std::string message;     // substring of the error message
  std::string rejectedBy;  // "header read full" or a subset ("full" always)
  std::vector<uint8_t> bytes;
};

void writeInvalid(const Invalid& inv) {
  const std::string base = g_root + "/invalid/" + inv.name;
  writeBinary(base + ".lsvdag", inv.bytes);
  // Check the expectation now so a committed file never lies.
  auto check = [&](const char* stage, const Status& st) {
    const bool expected = inv.rejectedBy.find(stage) != std::string::npos;
    if (st.isOk() == expected ||
        (!st.isOk() && (st.message().find(inv.message) == std::string::npos ||
                        inv.code != statusCodeName(st.code())))) {
      std::cerr << inv.name << ": stage " << stage << ": expected "
                << (expected ? inv.code + " \"" + inv.message + "\"" : std::string("success"))
                << ", got " << st.toString() << "\n";
      ++g_failures;
    }
  };
  const std::string fileName = inv.name + ".lsvdag";
  auto quick =
      validateEncodedFile(inv.bytes.data(), inv.bytes.size(), ValidationMode::kQuick, fileName);
  check("header", quick ? Status::ok() : quick.status());
  auto read = decodeFile(inv.bytes.data(), inv.bytes.size(), fileName);
  check("read", read ? Status::ok() : read.status());
  auto full =
      validateEncodedFile(inv.bytes.data(), inv.bytes.size(), ValidationMode::kFull, fileName);
  check("full", full ? Status::ok() : full.status());

  std::ostringstream t;
  t << "# " << inv.name << ".lsvdag: " << inv.why << "\n";
  t << "# Expected failure; see ../README.md for the meaning of each line.\n";
  t << "code " << inv.code << "\n";
  t << "message " << inv.message << "\n";
  t << "rejected_by " << inv.rejectedBy << "\n";
  writeFileOrDie(base + ".txt", t.str());
  std::cout << "invalid/" << inv.name << ".lsvdag  " << inv.bytes.size()
            << " bytes: " << (full ? std::string("VALID?!") : full.status().message()) << "\n";
}

std::vector<uint8_t> flippedBit(std::vector<uint8_t> b, size_t byte, int bit) {
  b.at(byte) = static_cast<uint8_t>(b.at(byte) ^ (1u << bit));
  return b;
}

void makeInvalid(const std::vector<uint8_t>& base, const std::vector<uint8_t>& zstdBase,
                 const Dag& baseDag) {
  const RawFile raw = parseRaw(base);
  const size_t iGrid = raw.indexOf("GRID"), iLevels = raw.indexOf("LVLS"),
               iNodes = raw.indexOf("NODE"), iMeta = raw.indexOf("META");
  auto variant = [&](const std::function<void(RawFile&)>& edit) {
    RawFile f = raw;
    edit(f);
    return assembleRaw(f);
  };
  auto patchNodes = [&](const std::function<void(std::vector<uint8_t>&)>& edit) {
    return variant([&](RawFile& f) {
      std::vector<uint8_t> p = payloadOf(f.sections[iNodes]);
      edit(p);
      setRawPayload(f.sections[iNodes], p);
    });
  };
  auto patchGrid = [&](const std::function<void(std::vector<uint8_t>&)>& edit) {
    return variant([&](RawFile& f) {
      std::vector<uint8_t> p = payloadOf(f.sections[iGrid]);
      edit(p);
      setRawPayload(f.sections[iGrid], p);
    });
  };
  // A file with hand-made GRID, LVLS and NODE for `dag` (not reduced).
  auto withDag = [&](const Dag& dag) {
    return variant([&](RawFile& f) {
      const SvdagPayloads p = svdagPayloads(dag);
      setRawPayload(f.sections[iGrid], gridPayload(dag.levels, dag.transform, voxelCount(dag)));
      setRawPayload(f.sections[iLevels], p.levels);
      setRawPayload(f.sections[iNodes], p.nodes);
    });
  };
  const size_t gridAt = static_cast<size_t>(getLE64(base, tocEntryAt(iGrid) + 8));

  std::vector<Invalid> all;
  all.push_back(
      {"empty_file", "zero bytes", "corrupt file", "file is empty", "header read full", {}});
  {
    std::vector<uint8_t> b = base;
    b[0] = 'X';
    all.push_back({"bad_magic", "first byte of the magic changed", "unsupported format",
                   "not an .lsvdag file: bad magic", "header read full", b});
  }
  {
    std::vector<uint8_t> b = base;
    b.erase(b.begin() + 6);  // "\r\n" -> "\n", as a text-mode transfer does
    all.push_back({"text_mode_magic", "CR LF of the magic turned into LF", "unsupported format",
                   "text mode", "header read full", b});
  }
  all.push_back({"major_version_2", "major version 2 (header resealed)", "unsupported format",
                 "unsupported major version 2 (this reader supports 1)", "header read full",
                 variant([](RawFile& f) { f.major = 2; })});
  all.push_back({"unknown_required_section", "an extra section 'ZZZZ' marked required",
                 "unsupported format", "unknown required section 'ZZZZ'", "header read full",
                 variant([](RawFile& f) {
                   RawSection s;
                   s.tag = "ZZZZ";
                   s.flags = 1;
                   setRawPayload(s, {1, 2, 3, 4, 5});
                   s.flags = 1;
                   f.sections.insert(f.sections.begin() + 1, s);
                 })});
  all.push_back({"unknown_compression", "NODE flags say compression method 7", "unsupported format",
                 "unknown compression method 7", "header read full", variant([&](RawFile& f) {
                   f.sections[iNodes].flags = (f.sections[iNodes].flags & ~0xF0u) | (7u << 4);
                 })});
  {
    // The first section's stored length, changed without resealing.
    all.push_back({"header_checksum", "one bit of GRID's table entry flipped, checksum not updated",
                   "corrupt file", "header checksum mismatch", "header read full",
                   flippedBit(base, tocEntryAt(iGrid) + 16, 3)});
  }
  all.push_back(
      {"section_checksum", "one bit of the NODE section flipped", "corrupt file",
       "NODE section: checksum mismatch", "read full",
       flippedBit(base, static_cast<size_t>(getLE64(base, tocEntryAt(iNodes) + 8)) + 5, 0)});
  all.push_back({"truncated", "the last 8 bytes cut off", "corrupt file", "file is truncated",
                 "header read full", std::vector<uint8_t>(base.begin(), base.end() - 8)});
  {
    std::vector<uint8_t> b = base;
    b.insert(b.end(), 8, 0);
    all.push_back({"trailing_data", "8 zero bytes appended after the end the header states",
                   "corrupt file", "trailing data", "header read full", b});
  }
  all.push_back({"reserved_flag_bit", "bit 31 of NODE's flags set (header resealed)",
                 "corrupt file", "reserved flag bits 0x80000000", "header read full",
                 variant([&](RawFile& f) { f.sections[iNodes].flags |= 0x80000000u; })});
  {
    std::vector<uint8_t> b = base;
    putLE64(b, tocEntryAt(iLevels) + 8, gridAt + 8);
    resealHeader(b);
    all.push_back({"overlapping_sections", "LVLS offset moved into GRID (header resealed)",
                   "corrupt file", "overlaps section 'GRID'", "header read full", b});
  }
  all.push_back({"missing_node_section", "no NODE section", "corrupt file",
                 "missing required section 'NODE'", "header read full",
                 variant([&](RawFile& f) { f.sections.erase(f.sections.begin() + iNodes); })});
  all.push_back({"levels_out_of_range", "GRID says 21 levels", "corrupt file",
                 "GRID section: levels 21", "read full",
                 patchGrid([](std::vector<uint8_t>& p) { putLE32(p, 0, 21); })});
  all.push_back(
      {"nan_voxel_size", "GRID voxel size is NaN", "corrupt file", "GRID section: voxel size nan",
       "read full",
       patchGrid([](std::vector<uint8_t>& p) { putLE64(p, 32, 0x7FF8000000000000ULL); })});
  all.push_back({"voxel_count_mismatch", "GRID voxel count one more than the nodes hold",
                 "corrupt file", "does not match the", "read full",
                 patchGrid([](std::vector<uint8_t>& p) { putLE64(p, 40, getLE64(p, 40) + 1); })});
  all.push_back({"level_word_count", "LVLS gives the leaves 2 words too many", "corrupt file",
                 "LVLS section: word count", "read full", variant([&](RawFile& f) {
                   std::vector<uint8_t> p = payloadOf(f.sections[iLevels]);
                   const size_t leafRow = p.size() - 24;
                   putLE64(p, leafRow + 16, getLE64(p, leafRow + 16) + 2);
                   setRawPayload(f.sections[iLevels], p);
                 })});
  all.push_back({"bad_child_pointer", "the root's first child pointer moved one word on",
                 "corrupt file", "child pointer", "read full",
                 patchNodes([](std::vector<uint8_t>& p) { putLE32(p, 4, getLE32(p, 4) + 1); })});
  all.push_back({"empty_child_mask", "the root's header word is zero", "corrupt file",
                 "has an empty child mask", "read full",
                 patchNodes([](std::vector<uint8_t>& p) { putLE32(p, 0, 0); })});
  all.push_back({"reserved_node_bits", "bit 8 of the root's header word set", "corrupt file",
                 "reserved header bits 0x100", "read full", patchNodes([](std::vector<uint8_t>& p) {
                   putLE32(p, 0, getLE32(p, 0) | 0x100);
                 })});
  all.push_back({"empty_leaf", "the last leaf is zero", "corrupt file", "is empty", "read full",
                 patchNodes([](std::vector<uint8_t>& p) { putLE64(p, p.size() - 8, 0); })});
  all.push_back({"bad_utf8_metadata", "a META value holds the byte 0xFF", "corrupt file",
                 "is not valid UTF-8", "read full", variant([&](RawFile& f) {
                   setRawPayload(f.sections[iMeta], metaPayload({{"producer", "bad \xFF byte"}}));
                 })});
  all.push_back(
      {"unsorted_metadata", "META keys out of order", "corrupt file", "keys are unique and sorted",
       "read full", variant([&](RawFile& f) {
         setRawPayload(f.sections[iMeta], metaPayload({{"source", "a"}, {"producer", "b"}}));
       })});
  {
    // Padding after the META section (its length is not a multiple of 8).
    std::vector<uint8_t> b = base;
    const uint64_t metaEnd = getLE64(b, tocEntryAt(iMeta) + 8) + getLE64(b, tocEntryAt(iMeta) + 16);
    if (metaEnd % 8 == 0) {
      std::cerr << "base file has no padding after META\n";
      std::exit(1);
    }
    b[static_cast<size_t>(metaEnd)] = 0x5A;
    all.push_back({"nonzero_padding", "a padding byte after META is 0x5A", "corrupt file",
                   "padding byte 0x5a", "read full", b});
  }
  {
    // zstd frame that declares 4 more bytes than the table of contents says.
    RawFile f = parseRaw(zstdBase);
    const size_t zi = f.indexOf("NODE");
    std::vector<uint8_t> p = payloadOf(f.sections[zi]);
    const uint64_t rawLength = p.size();
    p.insert(p.end(), 4, 0);
    setZstdPayload(f.sections[zi], p);
    f.sections[zi].rawLength = rawLength;
    all.push_back({"zstd_size_mismatch",
                   "NODE's zstd frame declares 4 bytes more than its raw length", "corrupt file",
                   "zstd frame declares", "read full", assembleRaw(f)});
  }
  {
    RawFile f = parseRaw(zstdBase);
    const size_t zi = f.indexOf("NODE");
    for (size_t k = 0; k < f.sections[zi].stored.size(); ++k) {
      f.sections[zi].stored[k] = static_cast<uint8_t>(0xA5 ^ (k * 7));
    }
    all.push_back({"zstd_garbage", "NODE's stored bytes are not a zstd frame (checksum resealed)",
                   "corrupt file", "not a zstd frame", "read full", assembleRaw(f)});
  }
  {
    // Two identical leaves, each referenced once: readable, not canonical.
    Dag d = svoFromVoxels(3, {{0, 0, 0}, {4, 0, 0}});
    all.push_back({"duplicate_leaves", "two identical leaves (an unreduced tree)", "corrupt file",
                   "are identical", "full", withDag(d)});
  }
  {
    // Two distinct leaves numbered against first-visit order.
    Dag d = dagFromVoxels(3, {{0, 0, 0}, {4, 0, 0}, {5, 0, 0}});
    std::swap(d.leaves[0], d.leaves[1]);
    std::swap(d.level(3).children[0], d.level(3).children[1]);
    all.push_back({"non_canonical_order", "leaves numbered against first-visit order",
                   "corrupt file", "not in canonical order", "full", withDag(d)});
  }
  {
    Dag d = baseDag;
    d.leaves.push_back(0x8000000000000000ULL);  // no pointer reaches it
    all.push_back({"unreachable_node", "an extra leaf that no pointer reaches", "corrupt file",
                   "is not reachable from the root", "full", withDag(d)});
  }
  for (const Invalid& inv : all) writeInvalid(inv);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: lsvdag-make-golden <format-spec/golden directory>\n";
    return 2;
  }
  g_root = argv[1];

  // v1.0: valid files.
  const GridTransform unit{};
  {
    const auto v = singleVoxelScene();
    writeValid("single_voxel_l3", "one voxel at (5, 2, 7) in an 8^3 grid", 3, v,
               encodeOrDie(dagFromVoxels(3, v, unit), goldenMeta("synthetic: single voxel"), {}),
               "raw");
  }
  std::vector<uint8_t> fewBytes;
  Dag fewDag;
  {
    const auto v = fewVoxelsScene();
    GridTransform t;
    t.origin[0] = -1.5;
    t.origin[1] = 2.0;
    t.origin[2] = 0.25;
    t.voxelSize = 0.125;
    fewDag = dagFromVoxels(5, v, t);
    fewBytes = encodeOrDie(fewDag,
                           goldenMeta("synthetic: seven hand-placed voxels \xE2\x80\x94 "
                                      "\xC3\xBC"
                                      "nicode"),
                           {});
    writeValid("few_voxels_l5", "seven voxels in a 32^3 grid with a non-trivial transform", 5, v,
               fewBytes, "raw");
  }
  {
    const auto v = sierpinskiScene(6);
    writeValid(
        "sierpinski_l6",
        "voxels with (x & y & z) == 0 in a 64^3 grid: one node per height, maximal sharing", 6, v,
        encodeOrDie(dagFromVoxels(6, v, unit), goldenMeta("synthetic: sierpinski"), {}), "raw");
  }
  std::vector<uint8_t> zstdBytes;
  {
    const auto v = sphereShellScene(5, 11.0, 12.5);
    WriteOptions opt;
    opt.nodeCompression = SectionCompression::kZstd;
    opt.zstdLevel = 19;
    zstdBytes = encodeOrDie(dagFromVoxels(5, v, unit), goldenMeta("synthetic: sphere shell"), opt);
    writeValid("sphere_shell_l5_zstd",
               "a sphere shell (radius 11 to 12.5) in a 32^3 grid, NODE compressed with zstd", 5, v,
               zstdBytes, "zstd");
  }
  {
    const auto v = randomScene(4, 40, 7);
    writeValid("no_metadata_l4", "40 random voxels in a 16^3 grid, no META section", 4, v,
               encodeOrDie(dagFromVoxels(4, v, unit), {}, {}), "raw");
  }
  {
    // Optional sections a 1.0 reader does not know: one raw, one in an
    // unknown compression method; both must be skipped.
    RawFile f = parseRaw(fewBytes);
    RawSection a;
    a.tag = "XTRA";
    setRawPayload(a, {'o', 'p', 't', 'i', 'o', 'n', 'a', 'l'});
    RawSection b;
    b.tag = "YYYY";
    b.stored = {9, 9, 9};
    b.rawLength = 100;
    b.flags = 9u << 4;
    f.sections.insert(f.sections.begin() + 2, a);
    f.sections.push_back(b);
    writeValid("unknown_optional_sections",
               "few_voxels_l5 plus optional sections 'XTRA' (raw) and 'YYYY' (compression 9), "
               "which a 1.0 reader skips",
               5, fewVoxelsScene(), assembleRaw(f), "raw");
  }

  // v1.1: the compact encodings (XNOD + XLVL).
  writeCompact("few_voxels_l5_compact",
               "few_voxels_l5 in the compact encoding (pointer compression, no transforms)",
               fewVoxelsScene(), fewDag, "synthetic: seven hand-placed voxels",
               NodeEncoding::kCompact, false);
  writeCompact(
      "sierpinski_l6_symmetric",
      "sierpinski_l6 in the symmetric encoding: pointers carry one of the 48 cube symmetries",
      sierpinskiScene(6), dagFromVoxels(6, sierpinskiScene(6), unit), "synthetic: sierpinski",
      NodeEncoding::kSymmetric, false);
  {
    const auto v = sphereShellScene(6, 20.0, 23.0);
    const Dag dag = dagFromVoxels(6, v, unit);
    writeCompact("sphere_shell_l6_symmetric",
                 "a sphere shell (radius 20 to 23) in a 64^3 grid in the symmetric encoding, "
                 "where one octant's subtrees serve all eight",
                 v, dag, "synthetic: sphere shell", NodeEncoding::kSymmetric, false);
    writeCompact("sphere_shell_l6_symmetric_zstd",
                 "sphere_shell_l6_symmetric with XNOD compressed with zstd", v, dag,
                 "synthetic: sphere shell", NodeEncoding::kSymmetric, true);
  }

  // v1.2: cross-level merging (XCRL beside XNOD + XLVL).
  writeCompact("sierpinski_l6_compact_cross",
               "sierpinski_l6 merged across levels: every node is the root truncated, so only "
               "the root is stored, the heights below are empty and its pointers reach itself",
               sierpinskiScene(6), dagFromVoxels(6, sierpinskiScene(6), unit),
               "synthetic: sierpinski", NodeEncoding::kCompactCross, false);
  {
    const auto v = selfCopyScene(6, 12, 21);
    const Dag dag = dagFromVoxels(6, v, unit);
    writeCompact("self_copy_l6_symmetric_cross",
                 "random shapes and, turned by a symmetry, their half-resolution copy, in the "
                 "symmetric-cross encoding: the copy's nodes are the shapes' truncated",
                 v, dag, "synthetic: self copy", NodeEncoding::kSymmetricCross, false);
    writeCompact("self_copy_l6_symmetric_cross_zstd",
                 "self_copy_l6_symmetric_cross with XNOD compressed with zstd", v, dag,
                 "synthetic: self copy", NodeEncoding::kSymmetricCross, true);
  }

  makeInvalid(fewBytes, zstdBytes, fewDag);
  if (g_failures > 0) {
    std::cerr << g_failures << " golden file(s) did not behave as expected\n";
    return 1;
  }
  return 0;
}
