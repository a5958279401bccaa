// ALSA playback. The PCM is opened when the sink opens; a machine without a sound card fails
// there with a message that says so, and the program goes on without sound (the handle still
// vibrates). Underruns are recovered; other errors reopen nothing and are reported.
#pragma once

#include <alsa/asoundlib.h>

#include "devices/audio/audio_sink.hpp"

namespace idog::devices::audio {

class AlsaSink : public AudioSink {
 public:
  explicit AlsaSink(std::string device) : device_(std::move(device)) {}
  ~AlsaSink() override { Close(); }

  Status Open(const AudioFormat& format) override;
  Status Write(const std::int16_t* samples, std::size_t frames) override;
  void Drop() override;
  void Drain() override;
  void Close() override;
  std::string Describe() const override { return "ALSA device " + device_; }

 private:
  std::string device_;
  snd_pcm_t* pcm_ = nullptr;
  AudioFormat format_;
};

}  // namespace idog::devices::audio
