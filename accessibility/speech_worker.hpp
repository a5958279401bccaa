// The speech worker: the one thread that owns espeak-ng and the audio sink (DESIGN.md, "Run
// time"). The io_context thread hands it announcements with Say(), which never blocks; the
// worker asks the Announcer what to play next, plays its earcon, then speaks its text, in
// 20 ms pieces so that an urgent message interrupts within a piece. Earcon() mixes a sound into
// the stream at once (summed with the speech, clipped), for button feedback without waiting. With
// no sound device the worker says so once (on_error) and keeps taking announcements, so guiding
// goes on.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "accessibility/announcer.hpp"
#include "accessibility/earcons.hpp"
#include "accessibility/speech_synth.hpp"
#include "devices/audio/audio_sink.hpp"

namespace idog::access {

struct SpeechStats {
  long spoken = 0;
  long interrupted = 0;
  long dropped = 0;
  long device_errors = 0;
  // From Say() to the first sample handed to the sink, per announcement, ms.
  std::vector<double> latency_ms;
  // Time espeak-ng took per phrase, ms.
  std::vector<double> synthesis_ms;
};

class SpeechWorker {
 public:
  // `earcons` may be null (no earcons). `on_error` reports device errors after Start() (which
  // returns its own); it runs on the worker thread: post from it.
  SpeechWorker(std::unique_ptr<devices::audio::AudioSink> sink, VoiceOptions voice,
               const EarconBank* earcons, AnnouncerOptions policy = {},
               std::function<void(const std::string&)> on_error = {});
  ~SpeechWorker();
  SpeechWorker(const SpeechWorker&) = delete;
  SpeechWorker& operator=(const SpeechWorker&) = delete;

  // Starts the thread; returns once espeak-ng and the sink are set up: an error when speech or
  // the sound device cannot work (the worker runs on regardless, silently).
  Status Start();
  Announcer::Decision Say(Announcement a);
  // Plays an earcon now, mixed into whatever is being said (button feedback); never queued.
  void Earcon(const std::string& name);
  void SetMuted(bool muted);
  // The loudness of everything played from now on, speech and earcons, as a gain on the
  // samples (clipped): 1 as synthesised.
  void SetGain(double gain) { gain_ = gain; }
  double gain() const { return gain_; }
  // Waits until everything queued has been played (tests, shutdown announcements).
  void Flush(std::chrono::milliseconds timeout = std::chrono::milliseconds(10000));
  void Stop();
  SpeechStats stats() const;

 private:
  void Run();
  bool Play(const std::int16_t* samples, std::size_t n, const Announcement* a, bool* first);
  void MixOverlay(std::int16_t* piece, std::size_t n);

  std::unique_ptr<devices::audio::AudioSink> sink_;
  VoiceOptions voice_;
  const EarconBank* earcons_;
  std::function<void(const std::string&)> on_error_;
  mutable std::mutex mu_;
  std::condition_variable cv_, idle_cv_;
  Announcer announcer_;
  SpeechStats stats_;
  bool stop_ = false, started_ = false, busy_ = false, sink_ok_ = false;
  std::atomic<bool> interrupt_{false};
  std::atomic<double> gain_{1.0};
  std::vector<std::int16_t> overlay_;  // Earcon samples still to be mixed in (under mu_).
  std::size_t overlay_pos_ = 0;
  std::chrono::nanoseconds overlay_at_{0};
  Status start_status_ = Status::Ok();
  std::thread thread_;
};

}  // namespace idog::access
