// Builds AVI files byte by byte for the reader's tests and the fuzzer's seeds: the layout that
// FFmpeg and OpenCV write (RIFF 'AVI ', hdrl with avih and one strl, a movi list of 00dc
// frames, idx1), and the pieces to build the unusual ones (OpenDML's RIFF 'AVIX', 'rec ' lists,
// dropped frames, sizes never filled in).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace idog::test {

using Bytes = std::vector<std::uint8_t>;

inline void PutU32(Bytes& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
inline void PutU16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
inline void PutId(Bytes& b, const char* four) { b.insert(b.end(), four, four + 4); }

// A chunk: id, size, payload, padded to even.
inline Bytes Chunk(const char* id, const Bytes& payload) {
  Bytes b;
  PutId(b, id);
  PutU32(b, static_cast<std::uint32_t>(payload.size()));
  b.insert(b.end(), payload.begin(), payload.end());
  if (payload.size() & 1) b.push_back(0);
  return b;
}

// A list ("LIST" or "RIFF"): id, size, type, the chunks inside.
inline Bytes List(const char* id, const char* type, const std::vector<Bytes>& children) {
  Bytes payload;
  PutId(payload, type);
  for (const Bytes& c : children) payload.insert(payload.end(), c.begin(), c.end());
  Bytes b;
  PutId(b, id);
  PutU32(b, static_cast<std::uint32_t>(payload.size()));
  b.insert(b.end(), payload.begin(), payload.end());
  return b;
}

// The header list of one video stream: `fourcc` its compression, `frames` its length.
inline Bytes VideoHeader(int width, int height, std::uint32_t fps, std::uint32_t frames,
                         const char* fourcc = "MJPG") {
  Bytes avih;
  PutU32(avih, 1'000'000 / fps);                // Microseconds a frame.
  for (int i = 0; i < 3; ++i) PutU32(avih, 0);  // Max bytes a second, padding, flags.
  PutU32(avih, frames);
  PutU32(avih, 0);  // Initial frames.
  PutU32(avih, 1);  // Streams.
  PutU32(avih, 0);  // Suggested buffer.
  PutU32(avih, static_cast<std::uint32_t>(width));
  PutU32(avih, static_cast<std::uint32_t>(height));
  for (int i = 0; i < 4; ++i) PutU32(avih, 0);
  Bytes strh;
  PutId(strh, "vids");
  PutId(strh, fourcc);
  for (int i = 0; i < 3; ++i) PutU32(strh, 0);  // Flags, priority and language, initial.
  PutU32(strh, 1);                              // Scale.
  PutU32(strh, fps);                            // Rate.
  PutU32(strh, 0);                              // Start.
  PutU32(strh, frames);                         // Length.
  for (int i = 0; i < 5; ++i) PutU32(strh, 0);  // Buffer, quality, sample size, frame (x2).
  Bytes strf;
  PutU32(strf, 40);
  PutU32(strf, static_cast<std::uint32_t>(width));
  PutU32(strf, static_cast<std::uint32_t>(height));
  PutU16(strf, 1);
  PutU16(strf, 24);
  PutId(strf, fourcc);
  PutU32(strf, static_cast<std::uint32_t>(width * height * 3));
  for (int i = 0; i < 4; ++i) PutU32(strf, 0);
  return List(
      "LIST", "hdrl",
      {Chunk("avih", avih), List("LIST", "strl", {Chunk("strh", strh), Chunk("strf", strf)})});
}

// The usual file: the header, the frames as 00dc chunks in one movi list, and an idx1.
inline Bytes MjpegAvi(int width, int height, std::uint32_t fps, const std::vector<Bytes>& frames,
                      const char* fourcc = "MJPG") {
  std::vector<Bytes> chunks;
  Bytes idx1;
  std::uint32_t offset = 4;
  for (const Bytes& f : frames) {
    chunks.push_back(Chunk("00dc", f));
    PutId(idx1, "00dc");
    PutU32(idx1, 0x10);  // Key frame.
    PutU32(idx1, offset);
    PutU32(idx1, static_cast<std::uint32_t>(f.size()));
    offset += static_cast<std::uint32_t>(chunks.back().size());
  }
  return List("RIFF", "AVI ",
              {VideoHeader(width, height, fps, static_cast<std::uint32_t>(frames.size()), fourcc),
               Chunk("JUNK", Bytes(20, 0)), List("LIST", "movi", chunks), Chunk("idx1", idx1)});
}

}  // namespace idog::test
