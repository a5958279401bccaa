// Where sound goes: an ALSA playback device (the handle's speaker, a USB headset) or a WAV file
// (tests, machines without a sound card). 16-bit signed samples, mono, 22050 Hz by default,
// the rate espeak-ng speaks at.
//
// Threading: a sink is used by one thread, the speech worker; Write() blocks for as long as the
// device needs (never call it on the io_context thread). Errors are values with a message a
// caregiver can act on ("no sound card: ..."); they never throw.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "nav_core/common/status.hpp"

namespace idog::devices::audio {

struct AudioFormat {
  int rate_hz = 22050;
  int channels = 1;
};

class AudioSink {
 public:
  virtual ~AudioSink() = default;
  virtual Status Open(const AudioFormat& format) = 0;
  // Plays (or stores) `frames` frames of interleaved samples.
  virtual Status Write(const std::int16_t* samples, std::size_t frames) = 0;
  // Stops at once, dropping what is buffered (an urgent message interrupts).
  virtual void Drop() = 0;
  // Waits until what was written has been played.
  virtual void Drain() = 0;
  virtual void Close() = 0;
  virtual std::string Describe() const = 0;
};

// "default" or any ALSA device name ("plughw:1,0", "handle"): ALSA; "wav:PATH": a WAV file.
std::unique_ptr<AudioSink> MakeSink(const std::string& spec);

}  // namespace idog::devices::audio
