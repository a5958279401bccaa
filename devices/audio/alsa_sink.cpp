#include "devices/audio/alsa_sink.hpp"

#include "devices/audio/wav_sink.hpp"

namespace idog::devices::audio {

namespace {
// ALSA prints its own errors to stderr; ours say the same in words a caregiver can act on.
void Quiet(const char*, int, const char*, int, const char*, ...) {}
}  // namespace

Status AlsaSink::Open(const AudioFormat& format) {
  Close();
  snd_lib_error_set_handler(Quiet);
  int err = snd_pcm_open(&pcm_, device_.c_str(), SND_PCM_STREAM_PLAYBACK, 0);
  if (err < 0) {
    pcm_ = nullptr;
    return Status::Error("no sound output: ALSA cannot open '" + device_ + "' (" +
                         snd_strerror(err) + "); is a sound card or speaker connected?");
  }
  // 100 ms of latency: short enough that an interruption is heard at once.
  err = snd_pcm_set_params(pcm_, SND_PCM_FORMAT_S16_LE, SND_PCM_ACCESS_RW_INTERLEAVED,
                           static_cast<unsigned>(format.channels),
                           static_cast<unsigned>(format.rate_hz), 1, 100000);
  if (err < 0) {
    Close();
    return Status::Error("the sound device '" + device_ + "' refuses 16-bit " +
                         std::to_string(format.rate_hz) + " Hz: " + snd_strerror(err));
  }
  format_ = format;
  return Status::Ok();
}

Status AlsaSink::Write(const std::int16_t* samples, std::size_t frames) {
  if (!pcm_) return Status::Error("the sound device '" + device_ + "' is not open");
  while (frames > 0) {
    snd_pcm_sframes_t n = snd_pcm_writei(pcm_, samples, frames);
    if (n < 0) n = snd_pcm_recover(pcm_, static_cast<int>(n), 1);  // Underrun or suspend.
    if (n < 0)
      return Status::Error("sound output on '" + device_ +
                           "' failed: " + snd_strerror(static_cast<int>(n)));
    samples += n * format_.channels;
    frames -= static_cast<std::size_t>(n);
  }
  return Status::Ok();
}

void AlsaSink::Drop() {
  if (!pcm_) return;
  snd_pcm_drop(pcm_);
  snd_pcm_prepare(pcm_);
}

void AlsaSink::Drain() {
  if (pcm_) snd_pcm_drain(pcm_);
}

void AlsaSink::Close() {
  if (pcm_) snd_pcm_close(pcm_);
  pcm_ = nullptr;
}

std::unique_ptr<AudioSink> MakeSink(const std::string& spec) {
  if (spec.rfind("wav:", 0) == 0) return std::make_unique<WavSink>(spec.substr(4), /*paced=*/true);
  return std::make_unique<AlsaSink>(spec.empty() ? "default" : spec);
}

}  // namespace idog::devices::audio
