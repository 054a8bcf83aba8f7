#include "zip_reader.h"

#include <zlib.h>

#include "gtr/core/error.h"

namespace gtr::tabs::zip {

namespace {

constexpr std::uint32_t kLocalSig = 0x04034b50, kCentralSig = 0x02014b50, kEndSig = 0x06054b50;
constexpr std::size_t kEndSize = 22, kCentralSize = 46, kLocalSize = 30;

// Little-endian fields; callers check the range first.
std::uint16_t u16(std::string_view b, std::size_t at) {
  return static_cast<std::uint16_t>(static_cast<unsigned char>(b[at]) | static_cast<unsigned char>(b[at + 1]) << 8);
}
std::uint32_t u32(std::string_view b, std::size_t at) {
  return static_cast<std::uint32_t>(u16(b, at)) | static_cast<std::uint32_t>(u16(b, at + 2)) << 16;
}
bool fits(std::string_view b, std::size_t at, std::size_t n) { return at <= b.size() && n <= b.size() - at; }

}  // namespace

Archive::Archive(std::string_view bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {
  // The end-of-central-directory record: the last one within the final 64 KiB + 22 bytes (it may
  // be followed by a comment of up to 65535 bytes).
  if (bytes_.size() < kEndSize) throw InputError::at_byte(source_, 0, "not a zip archive (too short)");
  std::size_t end = std::string_view::npos;
  const std::size_t lowest = bytes_.size() > kEndSize + 0xFFFF ? bytes_.size() - kEndSize - 0xFFFF : 0;
  for (std::size_t at = bytes_.size() - kEndSize + 1; at-- > lowest;)
    if (u32(bytes_, at) == kEndSig) {
      end = at;
      break;
    }
  if (end == std::string_view::npos)
    throw InputError::at_byte(source_, 0, "not a zip archive (no end of central directory record)");
  if (u16(bytes_, end + 4) != 0 || u16(bytes_, end + 6) != 0)
    throw InputError::at_byte(source_, end, "multi-disk zip archives are not supported");
  const std::uint16_t count = u16(bytes_, end + 10);
  const std::uint32_t dir_size = u32(bytes_, end + 12), dir_at = u32(bytes_, end + 16);
  if (count == 0xFFFF || dir_size == 0xFFFFFFFFu || dir_at == 0xFFFFFFFFu)
    throw InputError::at_byte(source_, end, "ZIP64 archives are not supported");
  if (count > kMaxEntries)
    throw InputError::at_byte(source_, end + 10, "more than " + std::to_string(kMaxEntries) + " entries");
  if (!fits(bytes_, dir_at, dir_size) || dir_at + static_cast<std::size_t>(dir_size) > end)
    throw InputError::at_byte(source_, end + 16, "central directory lies outside the file");
  std::size_t at = dir_at;
  for (std::uint16_t i = 0; i < count; ++i) {
    if (!fits(bytes_, at, kCentralSize) || at + kCentralSize > end)
      throw InputError::at_byte(source_, at, "central directory entry " + std::to_string(i) + " is truncated");
    if (u32(bytes_, at) != kCentralSig)
      throw InputError::at_byte(source_, at, "bad central directory signature (entry " + std::to_string(i) + ")");
    Entry e;
    e.flags = u16(bytes_, at + 8);
    e.method = u16(bytes_, at + 10);
    e.crc32 = u32(bytes_, at + 16);
    e.packed_size = u32(bytes_, at + 20);
    e.unpacked_size = u32(bytes_, at + 24);
    const std::size_t name_len = u16(bytes_, at + 28), extra_len = u16(bytes_, at + 30),
                      comment_len = u16(bytes_, at + 32);
    e.local_header_offset = u32(bytes_, at + 42);
    e.directory_offset = at;
    const std::size_t record = kCentralSize + name_len + extra_len + comment_len;
    if (!fits(bytes_, at, record) || at + record > end)
      throw InputError::at_byte(source_, at,
                                "central directory entry " + std::to_string(i) + " runs past the directory");
    e.name.assign(bytes_.substr(at + kCentralSize, name_len));
    entries_.push_back(std::move(e));
    at += record;
  }
}

const Entry* Archive::find(std::string_view name) const {
  for (const Entry& e : entries_)
    if (e.name == name) return &e;
  return nullptr;
}

std::string Archive::extract(const Entry& e) const {
  const std::string where = source_ + ": " + e.name;
  const std::size_t lh = e.local_header_offset;
  if (!fits(bytes_, lh, kLocalSize) || u32(bytes_, lh) != kLocalSig)
    throw InputError::at_byte(where, lh, "no local header where the central directory says");
  if (e.flags & 1u) throw InputError::at_byte(where, lh, "encrypted entries are not supported");
  const std::size_t data_at = lh + kLocalSize + u16(bytes_, lh + 26) + u16(bytes_, lh + 28);
  if (!fits(bytes_, data_at, e.packed_size))
    throw InputError::at_byte(where, lh,
                              "data (" + std::to_string(e.packed_size) + " bytes) runs past the end of the file");
  if (e.unpacked_size > kMaxUnpackedBytes)
    throw InputError::at_byte(where, e.directory_offset,
                              "unpacked size " + std::to_string(e.unpacked_size) + " bytes is over the limit of " +
                                  std::to_string(kMaxUnpackedBytes));
  const std::string_view packed = bytes_.substr(data_at, e.packed_size);
  std::string out;
  if (e.method == 0) {
    if (e.packed_size != e.unpacked_size)
      throw InputError::at_byte(where, e.directory_offset, "stored entry with different packed and unpacked sizes");
    out.assign(packed);
  } else if (e.method == 8) {
    z_stream z{};
    if (inflateInit2(&z, -MAX_WBITS) != Z_OK) throw InputError::at_byte(where, data_at, "cannot start inflating");
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(packed.data()));
    z.avail_in = static_cast<uInt>(packed.size());
    // One spare byte: a stream that would write past the stated size shows itself.
    std::string room(static_cast<std::size_t>(e.unpacked_size) + 1, '\0');
    z.next_out = reinterpret_cast<Bytef*>(room.data());
    z.avail_out = static_cast<uInt>(room.size());
    const int rc = inflate(&z, Z_FINISH);
    const std::size_t produced = z.total_out, consumed = z.total_in;
    const std::string zmsg = z.msg ? std::string(" (") + z.msg + ")" : std::string();
    inflateEnd(&z);
    if (rc != Z_STREAM_END) {
      if (produced > e.unpacked_size)
        throw InputError::at_byte(where, data_at + consumed,
                                  "deflate data longer than the stated " + std::to_string(e.unpacked_size) + " bytes");
      throw InputError::at_byte(where, data_at + consumed, "corrupt or truncated deflate data" + zmsg);
    }
    if (produced != e.unpacked_size)
      throw InputError::at_byte(
          where, e.directory_offset,
          "inflated to " + std::to_string(produced) + " bytes, the directory says " + std::to_string(e.unpacked_size));
    out.assign(room, 0, produced);
  } else {
    throw InputError::at_byte(
        where, e.directory_offset,
        "compression method " + std::to_string(e.method) + " is not supported (only stored and deflate)");
  }
  const uLong crc =
      crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(out.data()), static_cast<uInt>(out.size()));
  if (crc != e.crc32) throw InputError::at_byte(where, data_at, "CRC-32 mismatch (corrupt data)");
  return out;
}

}  // namespace gtr::tabs::zip
