#include "mcap_records.hpp"

#include <array>
#include <cstdio>

namespace earol::io::detail {

std::string record_name(std::uint8_t op) {
  switch (op) {
    case kOpHeader:
      return "Header";
    case kOpFooter:
      return "Footer";
    case kOpSchema:
      return "Schema";
    case kOpChannel:
      return "Channel";
    case kOpMessage:
      return "Message";
    case kOpChunk:
      return "Chunk";
    case kOpMessageIndex:
      return "MessageIndex";
    case kOpChunkIndex:
      return "ChunkIndex";
    case kOpAttachment:
      return "Attachment";
    case kOpAttachmentIndex:
      return "AttachmentIndex";
    case kOpStatistics:
      return "Statistics";
    case kOpMetadata:
      return "Metadata";
    case kOpMetadataIndex:
      return "MetadataIndex";
    case kOpSummaryOffset:
      return "SummaryOffset";
    case kOpDataEnd:
      return "DataEnd";
    default: {
      char name[16];
      std::snprintf(name, sizeof name, "opcode 0x%02x", op);
      return name;
    }
  }
}

namespace {

// Slicing-by-4 tables of the reflected polynomial 0xEDB88320, built at compile time.
using Tables = std::array<std::array<std::uint32_t, 256>, 4>;

constexpr Tables make_tables() {
  Tables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (std::uint32_t i = 0; i < 256; ++i) {
    for (int s = 1; s < 4; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFFu];
  }
  return t;
}

constexpr Tables kTables = make_tables();

}  // namespace

std::uint32_t crc32(const std::uint8_t* p, std::size_t n, std::uint32_t crc) {
  std::uint32_t c = ~crc;
  while (n >= 4) {
    c ^= static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
    c = kTables[3][c & 0xFFu] ^ kTables[2][(c >> 8) & 0xFFu] ^ kTables[1][(c >> 16) & 0xFFu] ^
        kTables[0][c >> 24];
    p += 4;
    n -= 4;
  }
  while (n-- > 0) c = kTables[0][(c ^ *p++) & 0xFFu] ^ (c >> 8);
  return ~c;
}

}  // namespace earol::io::detail
