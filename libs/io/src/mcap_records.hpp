#pragma once
/// \file
/// Private to earol::io: the MCAP record opcodes and the CRC-32 shared by the MCAP reader and
/// writer (https://mcap.dev/spec).

#include <cstddef>
#include <cstdint>
#include <string>

namespace earol::io::detail {

inline constexpr char kMcapMagic[] = "\x89MCAP0\r\n";
inline constexpr std::size_t kMcapMagicSize = 8;

inline constexpr std::uint8_t kOpHeader = 0x01;
inline constexpr std::uint8_t kOpFooter = 0x02;
inline constexpr std::uint8_t kOpSchema = 0x03;
inline constexpr std::uint8_t kOpChannel = 0x04;
inline constexpr std::uint8_t kOpMessage = 0x05;
inline constexpr std::uint8_t kOpChunk = 0x06;
inline constexpr std::uint8_t kOpMessageIndex = 0x07;
inline constexpr std::uint8_t kOpChunkIndex = 0x08;
inline constexpr std::uint8_t kOpAttachment = 0x09;
inline constexpr std::uint8_t kOpAttachmentIndex = 0x0A;
inline constexpr std::uint8_t kOpStatistics = 0x0B;
inline constexpr std::uint8_t kOpMetadata = 0x0C;
inline constexpr std::uint8_t kOpMetadataIndex = 0x0D;
inline constexpr std::uint8_t kOpSummaryOffset = 0x0E;
inline constexpr std::uint8_t kOpDataEnd = 0x0F;

/// "Chunk", "Message", ... or "opcode 0x.." for messages.
std::string record_name(std::uint8_t op);

/// CRC-32 (ISO-HDLC, the zlib/PNG one) that MCAP uses; `crc` continues a running value.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace earol::io::detail
