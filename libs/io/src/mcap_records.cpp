#include "mcap_records.hpp"

#include <zlib.h>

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

std::uint32_t crc32(const std::uint8_t* p, std::size_t n, std::uint32_t crc) {
  // zlib's CRC-32 is the one MCAP specifies, and about twice as fast as a slicing-by-8 table
  // (it is the larger part of reading an uncompressed MCAP file).
  return static_cast<std::uint32_t>(::crc32_z(crc, p, n));
}

}  // namespace earol::io::detail
