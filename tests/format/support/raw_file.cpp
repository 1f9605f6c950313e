#include "raw_file.h"

#include <zstd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "core/checksum.h"

namespace lsvdag::test {

namespace {

[[noreturn]] void bad(const std::string& why) { throw std::runtime_error("parseRaw: " + why); }

uint16_t getLE16(const std::vector<uint8_t>& b, size_t at) {
  return static_cast<uint16_t>(b.at(at) | (b.at(at + 1) << 8));
}

}  // namespace

uint32_t getLE32(const std::vector<uint8_t>& b, size_t at) {
  uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | b.at(at + static_cast<size_t>(k));
  return v;
}

uint64_t getLE64(const std::vector<uint8_t>& b, size_t at) {
  return uint64_t{getLE32(b, at)} | (uint64_t{getLE32(b, at + 4)} << 32);
}

void putLE16(std::vector<uint8_t>& b, size_t at, uint16_t v) {
  for (size_t k = 0; k < 2; ++k) b.at(at + k) = static_cast<uint8_t>(v >> (8 * k));
}

void putLE32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (size_t k = 0; k < 4; ++k) b.at(at + k) = static_cast<uint8_t>(v >> (8 * k));
}

void putLE64(std::vector<uint8_t>& b, size_t at, uint64_t v) {
  for (size_t k = 0; k < 8; ++k) b.at(at + k) = static_cast<uint8_t>(v >> (8 * k));
}

RawSection* RawFile::find(const std::string& tag) {
  for (RawSection& s : sections) {
    if (s.tag == tag) return &s;
  }
  return nullptr;
}

size_t RawFile::indexOf(const std::string& tag) const {
  for (size_t i = 0; i < sections.size(); ++i) {
    if (sections[i].tag == tag) return i;
  }
  throw std::runtime_error("no section " + tag);
}

RawFile parseRaw(const std::vector<uint8_t>& bytes) {
  if (bytes.size() < 32) bad("too short");
  RawFile f;
  f.major = getLE16(bytes, 8);
  f.minor = getLE16(bytes, 10);
  const uint32_t headerSize = getLE32(bytes, 12);
  const uint32_t count = getLE32(bytes, 16);
  f.tocEntrySize = getLE16(bytes, 20);
  f.headerFlags = getLE16(bytes, 22);
  f.fixedHeaderSize = headerSize - 8 - count * f.tocEntrySize;
  for (uint32_t i = 0; i < count; ++i) {
    const size_t e = f.fixedHeaderSize + size_t{i} * f.tocEntrySize;
    RawSection s;
    s.tag.assign(reinterpret_cast<const char*>(bytes.data() + e), 4);
    s.flags = getLE32(bytes, e + 4);
    const uint64_t offset = getLE64(bytes, e + 8);
    const uint64_t stored = getLE64(bytes, e + 16);
    s.rawLength = getLE64(bytes, e + 24);
    if (offset + stored > bytes.size()) bad("section past the end");
    s.stored.assign(bytes.begin() + static_cast<ptrdiff_t>(offset),
                    bytes.begin() + static_cast<ptrdiff_t>(offset + stored));
    f.sections.push_back(std::move(s));
  }
  return f;
}

std::vector<uint8_t> assembleRaw(const RawFile& file, uint64_t extraPadding) {
  const size_t n = file.sections.size();
  const size_t tocAt = file.fixedHeaderSize;
  const size_t headerSize = tocAt + n * file.tocEntrySize + 8;
  std::vector<uint64_t> offsets(n);
  uint64_t end = headerSize;
  for (size_t i = 0; i < n; ++i) {
    offsets[i] = (end + extraPadding + 7) / 8 * 8;
    end = offsets[i] + file.sections[i].stored.size();
  }
  const uint64_t fileSize = (end + 7) / 8 * 8;
  std::vector<uint8_t> b(fileSize, 0);
  const char magic[] = "LSVDAG\r\n";
  for (size_t k = 0; k < 8; ++k) b[k] = static_cast<uint8_t>(magic[k]);
  putLE16(b, 8, file.major);
  putLE16(b, 10, file.minor);
  putLE32(b, 12, static_cast<uint32_t>(headerSize));
  putLE32(b, 16, static_cast<uint32_t>(n));
  putLE16(b, 20, file.tocEntrySize);
  putLE16(b, 22, file.headerFlags);
  putLE64(b, 24, fileSize);
  for (size_t i = 0; i < n; ++i) {
    const RawSection& s = file.sections[i];
    const size_t e = tocAt + i * file.tocEntrySize;
    for (size_t k = 0; k < 4; ++k)
      b[e + k] = static_cast<uint8_t>(k < s.tag.size() ? s.tag[k] : ' ');
    putLE32(b, e + 4, s.flags);
    putLE64(b, e + 8, offsets[i]);
    putLE64(b, e + 16, s.stored.size());
    putLE64(b, e + 24, s.rawLength);
    putLE64(b, e + 32, xxh64(s.stored.data(), s.stored.size()));
    std::copy(s.stored.begin(), s.stored.end(), b.begin() + static_cast<ptrdiff_t>(offsets[i]));
  }
  putLE64(b, headerSize - 8, xxh64(b.data(), headerSize - 8));
  return b;
}

std::vector<uint8_t> payloadOf(const RawSection& s) {
  const uint32_t compression = (s.flags >> 4) & 0xF;
  if (compression == 0) return s.stored;
  std::vector<uint8_t> out(s.rawLength);
  const size_t r = ZSTD_decompress(out.data(), out.size(), s.stored.data(), s.stored.size());
  if (ZSTD_isError(r) || r != out.size()) throw std::runtime_error("payloadOf: bad zstd");
  return out;
}

void setRawPayload(RawSection& s, std::vector<uint8_t> payload) {
  s.flags &= ~0xF0u;
  s.rawLength = payload.size();
  s.stored = std::move(payload);
}

void setZstdPayload(RawSection& s, const std::vector<uint8_t>& payload, int level) {
  std::vector<uint8_t> out(ZSTD_compressBound(payload.size()));
  const size_t n = ZSTD_compress(out.data(), out.size(), payload.data(), payload.size(), level);
  if (ZSTD_isError(n)) throw std::runtime_error("setZstdPayload: zstd failed");
  out.resize(n);
  s.flags = (s.flags & ~0xF0u) | (1u << 4);
  s.rawLength = payload.size();
  s.stored = std::move(out);
}

void resealHeader(std::vector<uint8_t>& bytes) {
  const uint32_t headerSize = getLE32(bytes, 12);
  putLE64(bytes, headerSize - 8, xxh64(bytes.data(), headerSize - 8));
}

std::vector<uint8_t> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace lsvdag::test

namespace lsvdag::test {

namespace {
void appendLE(std::vector<uint8_t>& b, uint64_t v, int bytes) {
  for (int k = 0; k < bytes; ++k) b.push_back(static_cast<uint8_t>(v >> (8 * k)));
}
}  // namespace

SvdagPayloads svdagPayloads(const Dag& dag) {
  const int L = dag.levels;
  std::vector<uint64_t> offset(static_cast<size_t>(L) + 1), words(static_cast<size_t>(L) + 1);
  uint64_t total = 0;
  for (int h = L; h >= 2; --h) {
    words[h] =
        h == 2 ? 2 * dag.leaves.size() : dag.level(h).masks.size() + dag.level(h).children.size();
    offset[h] = total;
    total += words[h];
  }
  SvdagPayloads p;
  appendLE(p.levels, static_cast<uint64_t>(L - 1), 4);
  appendLE(p.levels, 0, 4);
  for (int h = L; h >= 2; --h) {
    appendLE(p.levels, static_cast<uint64_t>(h), 4);
    appendLE(p.levels, h == 2 ? dag.leaves.size() : dag.level(h).masks.size(), 4);
    appendLE(p.levels, offset[h], 8);
    appendLE(p.levels, words[h], 8);
  }
  for (int h = L; h >= 3; --h) {
    const InteriorLevel& lvl = dag.level(h);
    for (size_t i = 0; i < lvl.masks.size(); ++i) {
      appendLE(p.nodes, lvl.masks[i], 4);
      for (uint32_t k = lvl.firstChild[i]; k < lvl.firstChild[i + 1]; ++k) {
        const uint32_t c = lvl.children[k];
        const uint64_t at = h - 1 == 2 ? offset[2] + 2 * uint64_t{c}
                                       : offset[h - 1] + c + dag.level(h - 1).firstChild[c];
        appendLE(p.nodes, at, 4);
      }
    }
  }
  for (uint64_t leaf : dag.leaves) appendLE(p.nodes, leaf, 8);
  return p;
}

std::vector<uint8_t> gridPayload(int levels, const GridTransform& t, uint64_t voxels) {
  std::vector<uint8_t> b;
  appendLE(b, static_cast<uint64_t>(levels), 4);
  appendLE(b, 0, 4);
  auto putDouble = [&b](double d) {
    uint64_t bits;
    std::memcpy(&bits, &d, 8);
    appendLE(b, bits, 8);
  };
  for (double o : t.origin) putDouble(o);
  putDouble(t.voxelSize);
  appendLE(b, voxels, 8);
  return b;
}

std::vector<uint8_t> metaPayload(const std::vector<std::pair<std::string, std::string>>& entries) {
  std::vector<uint8_t> b;
  appendLE(b, entries.size(), 4);
  appendLE(b, 0, 4);
  for (const auto& [k, v] : entries) {
    appendLE(b, k.size(), 4);
    b.insert(b.end(), k.begin(), k.end());
    appendLE(b, v.size(), 4);
    b.insert(b.end(), v.begin(), v.end());
  }
  return b;
}

}  // namespace lsvdag::test
