// A WAV file sink (libsndfile): what would have been played, sample for sample, in a file that
// sox or a person can listen to. Paced (the default for "wav:PATH"), it takes as long as a
// sound card would: Write() returns once the audio is at most 100 ms ahead of the wall clock,
// Drain() waits for the end, and Drop() forgets what is "buffered", so interruptions and
// latencies behave as on a device. Unpaced, it writes at once (for tools and tests).
#pragma once

#include <sndfile.h>

#include <chrono>

#include "devices/audio/audio_sink.hpp"

namespace idog::devices::audio {

class WavSink : public AudioSink {
 public:
  explicit WavSink(std::string path, bool paced = false) : path_(std::move(path)), paced_(paced) {}
  ~WavSink() override { Close(); }

  Status Open(const AudioFormat& format) override;
  Status Write(const std::int16_t* samples, std::size_t frames) override;
  void Drop() override;
  void Drain() override;
  void Close() override;
  std::string Describe() const override { return "WAV file " + path_; }
  long frames_written() const { return frames_; }

 private:
  std::string path_;
  SNDFILE* file_ = nullptr;
  AudioFormat format_;
  long frames_ = 0;
  bool paced_ = false;
  std::chrono::steady_clock::time_point play_until_{};
};

}  // namespace idog::devices::audio
